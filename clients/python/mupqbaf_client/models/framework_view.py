from __future__ import annotations

import datetime
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.semantics_kind import SemanticsKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.argument_dto import ArgumentDto
    from ..models.case_file import CaseFile
    from ..models.relation_dto import RelationDto
    from ..models.user_dto import UserDto


T = TypeVar("T", bound="FrameworkView")


@_attrs_define
class FrameworkView:
    """A stored framework: its specification, as created, plus where it came from. Every list is
    sent (empty when the framework has none); optional settings only when they were given.

        Attributes:
            arguments (list[ArgumentDto]): Every non-option argument that may occur in a session.
            builtin (bool): Shipped with the server (e.g. `frailty-repeat`).
            created_at (datetime.datetime): When this revision was made, RFC 3339, UTC.
            id (str):  Example: frailty-repeat.
            name (str):
            options (list[ArgumentDto]): Option arguments, in option order.
            relations (list[RelationDto]):
            revision (int): This revision's number (1, 2, …); also the `ETag` of `GET /v1/frameworks/{id}`. Example: 1.
            users (list[UserDto]):
            actor (str | Unset): Who made this revision (the API key's name), when known.
            description (str | Unset):
            note (str | Unset): The one-line note given with this revision.
            semantics (SemanticsKind | Unset): The semantics a request can name.
            tests (list[CaseFile] | Unset): Test cases the framework carries (run on every revision that carries them).
            tie_policy (str | Unset): What to do when options tie: `report` (status tie, selected null), `first` (first tied
                option in framework order), `prefer:<option_id>` (that option when tied, else first).
    """

    arguments: list[ArgumentDto]
    builtin: bool
    created_at: datetime.datetime
    id: str
    name: str
    options: list[ArgumentDto]
    relations: list[RelationDto]
    revision: int
    users: list[UserDto]
    actor: str | Unset = UNSET
    description: str | Unset = UNSET
    note: str | Unset = UNSET
    semantics: SemanticsKind | Unset = UNSET
    tests: list[CaseFile] | Unset = UNSET
    tie_policy: str | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        arguments = []
        for arguments_item_data in self.arguments:
            arguments_item = arguments_item_data.to_dict()
            arguments.append(arguments_item)

        builtin = self.builtin

        created_at = self.created_at.isoformat()

        id = self.id

        name = self.name

        options = []
        for options_item_data in self.options:
            options_item = options_item_data.to_dict()
            options.append(options_item)

        relations = []
        for relations_item_data in self.relations:
            relations_item = relations_item_data.to_dict()
            relations.append(relations_item)

        revision = self.revision

        users = []
        for users_item_data in self.users:
            users_item = users_item_data.to_dict()
            users.append(users_item)

        actor = self.actor

        description = self.description

        note = self.note

        semantics: str | Unset = UNSET
        if not isinstance(self.semantics, Unset):
            semantics = self.semantics.value

        tests: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.tests, Unset):
            tests = []
            for tests_item_data in self.tests:
                tests_item = tests_item_data.to_dict()
                tests.append(tests_item)

        tie_policy = self.tie_policy

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "arguments": arguments,
                "builtin": builtin,
                "created_at": created_at,
                "id": id,
                "name": name,
                "options": options,
                "relations": relations,
                "revision": revision,
                "users": users,
            }
        )
        if actor is not UNSET:
            field_dict["actor"] = actor
        if description is not UNSET:
            field_dict["description"] = description
        if note is not UNSET:
            field_dict["note"] = note
        if semantics is not UNSET:
            field_dict["semantics"] = semantics
        if tests is not UNSET:
            field_dict["tests"] = tests
        if tie_policy is not UNSET:
            field_dict["tie_policy"] = tie_policy

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.argument_dto import ArgumentDto  # noqa: PLC0415
        from ..models.case_file import CaseFile  # noqa: PLC0415
        from ..models.relation_dto import RelationDto  # noqa: PLC0415
        from ..models.user_dto import UserDto  # noqa: PLC0415

        d = dict(src_dict)
        arguments = []
        _arguments = d.pop("arguments")
        for arguments_item_data in _arguments:
            arguments_item = ArgumentDto.from_dict(arguments_item_data)

            arguments.append(arguments_item)

        builtin = d.pop("builtin")

        created_at = datetime.datetime.fromisoformat(d.pop("created_at"))

        id = d.pop("id")

        name = d.pop("name")

        options = []
        _options = d.pop("options")
        for options_item_data in _options:
            options_item = ArgumentDto.from_dict(options_item_data)

            options.append(options_item)

        relations = []
        _relations = d.pop("relations")
        for relations_item_data in _relations:
            relations_item = RelationDto.from_dict(relations_item_data)

            relations.append(relations_item)

        revision = d.pop("revision")

        users = []
        _users = d.pop("users")
        for users_item_data in _users:
            users_item = UserDto.from_dict(users_item_data)

            users.append(users_item)

        actor = d.pop("actor", UNSET)

        description = d.pop("description", UNSET)

        note = d.pop("note", UNSET)

        _semantics = d.pop("semantics", UNSET)
        semantics: SemanticsKind | Unset
        if isinstance(_semantics, Unset):
            semantics = UNSET
        else:
            semantics = SemanticsKind(_semantics)

        _tests = d.pop("tests", UNSET)
        tests: list[CaseFile] | Unset = UNSET
        if _tests is not UNSET:
            tests = []
            for tests_item_data in _tests:
                tests_item = CaseFile.from_dict(tests_item_data)

                tests.append(tests_item)

        tie_policy = d.pop("tie_policy", UNSET)

        framework_view = cls(
            arguments=arguments,
            builtin=builtin,
            created_at=created_at,
            id=id,
            name=name,
            options=options,
            relations=relations,
            revision=revision,
            users=users,
            actor=actor,
            description=description,
            note=note,
            semantics=semantics,
            tests=tests,
            tie_policy=tie_policy,
        )

        framework_view.additional_properties = d
        return framework_view

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> Any:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
