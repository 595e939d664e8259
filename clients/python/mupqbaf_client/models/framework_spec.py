from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define

from ..models.semantics_kind import SemanticsKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.argument_dto import ArgumentDto
    from ..models.case_file import CaseFile
    from ..models.relation_dto import RelationDto
    from ..models.user_dto import UserDto


T = TypeVar("T", bound="FrameworkSpec")


@_attrs_define
class FrameworkSpec:
    """A MUP-QBAF template: the options, users, every argument that may occur and the relations.

    Example:
        {'arguments': [{'base_score': 0.6, 'id': 'N1', 'label': 'The ward round is running late', 'owner': 'nurse'},
            {'base_score': 0.7, 'id': 'P1', 'label': 'Fast motion frightens me', 'owner': 'patient'}, {'base_score': 0.8,
            'id': 'O1', 'label': 'An obstacle is in the corridor', 'owner': 'task'}], 'id': 'corridor-speed', 'name': 'Move
            fast or slow', 'note': 'First version, agreed with the ward team', 'options': [{'id': 'fast', 'label': 'Move
            fast'}, {'id': 'slow', 'label': 'Move slowly'}], 'relations': [{'from': 'N1', 'to': 'fast', 'type': 'support'},
            {'from': 'P1', 'to': 'fast', 'type': 'attack'}, {'from': 'P1', 'to': 'slow', 'type': 'support'}, {'from': 'O1',
            'to': 'fast', 'type': 'attack'}], 'tests': [{'active': ['N1'], 'expect': {'selected': 'fast'}, 'name': 'late
            round, clear corridor', 'preferences': {'nurse': {'fast': '+', 'slow': '-'}}}, {'active': ['P1', 'O1'],
            'expect': {'most_influential': {'argument': 'P1'}, 'selected': 'slow'}, 'name': 'a frightened patient and an
            obstacle: slow', 'preferences': {'patient': {'fast': '-', 'slow': '+'}}}], 'tie_policy': 'prefer:slow', 'users':
            [{'id': 'nurse', 'label': 'Nurse'}, {'id': 'patient', 'label': 'Patient'}]}

    Attributes:
        id (str):  Example: frailty-repeat.
        name (str):
        options (list[ArgumentDto]): Option arguments, in option order (base score 0.5 unless set). Options and
            `arguments`
            together: at most `--max-framework-arguments` (default 10000).
        arguments (list[ArgumentDto] | Unset): Every non-option argument that may occur in a session.
        description (None | str | Unset):
        note (None | str | Unset): A one-line note on why this revision was made (shown in the revision list; not part
            of
            the framework: a body that differs only in its note makes no new revision).
        relations (list[RelationDto] | Unset): At most `--max-framework-relations` (default 50000).
        semantics (None | SemanticsKind | Unset):
        tests (list[CaseFile] | None | Unset): Test cases the framework carries: the `cases` of a `mupqbaf-suite/1` file
            (docs/GUIDE.md
            "Test suites"). Every revision that carries them is refused (422 naming the failing case)
            unless all of them pass; `POST /v1/frameworks/{id}/tests` runs them.
        tie_policy (None | str | Unset):
        users (list[UserDto] | Unset):
    """

    id: str
    name: str
    options: list[ArgumentDto]
    arguments: list[ArgumentDto] | Unset = UNSET
    description: None | str | Unset = UNSET
    note: None | str | Unset = UNSET
    relations: list[RelationDto] | Unset = UNSET
    semantics: None | SemanticsKind | Unset = UNSET
    tests: list[CaseFile] | None | Unset = UNSET
    tie_policy: None | str | Unset = UNSET
    users: list[UserDto] | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        id = self.id

        name = self.name

        options = []
        for options_item_data in self.options:
            options_item = options_item_data.to_dict()
            options.append(options_item)

        arguments: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.arguments, Unset):
            arguments = []
            for arguments_item_data in self.arguments:
                arguments_item = arguments_item_data.to_dict()
                arguments.append(arguments_item)

        description: None | str | Unset
        if isinstance(self.description, Unset):
            description = UNSET
        else:
            description = self.description

        note: None | str | Unset
        if isinstance(self.note, Unset):
            note = UNSET
        else:
            note = self.note

        relations: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.relations, Unset):
            relations = []
            for relations_item_data in self.relations:
                relations_item = relations_item_data.to_dict()
                relations.append(relations_item)

        semantics: None | str | Unset
        if isinstance(self.semantics, Unset):
            semantics = UNSET
        elif isinstance(self.semantics, SemanticsKind):
            semantics = self.semantics.value
        else:
            semantics = self.semantics

        tests: list[dict[str, Any]] | None | Unset
        if isinstance(self.tests, Unset):
            tests = UNSET
        elif isinstance(self.tests, list):
            tests = []
            for tests_type_0_item_data in self.tests:
                tests_type_0_item = tests_type_0_item_data.to_dict()
                tests.append(tests_type_0_item)

        else:
            tests = self.tests

        tie_policy: None | str | Unset
        if isinstance(self.tie_policy, Unset):
            tie_policy = UNSET
        else:
            tie_policy = self.tie_policy

        users: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.users, Unset):
            users = []
            for users_item_data in self.users:
                users_item = users_item_data.to_dict()
                users.append(users_item)

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "id": id,
                "name": name,
                "options": options,
            }
        )
        if arguments is not UNSET:
            field_dict["arguments"] = arguments
        if description is not UNSET:
            field_dict["description"] = description
        if note is not UNSET:
            field_dict["note"] = note
        if relations is not UNSET:
            field_dict["relations"] = relations
        if semantics is not UNSET:
            field_dict["semantics"] = semantics
        if tests is not UNSET:
            field_dict["tests"] = tests
        if tie_policy is not UNSET:
            field_dict["tie_policy"] = tie_policy
        if users is not UNSET:
            field_dict["users"] = users

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.argument_dto import ArgumentDto  # noqa: PLC0415
        from ..models.case_file import CaseFile  # noqa: PLC0415
        from ..models.relation_dto import RelationDto  # noqa: PLC0415
        from ..models.user_dto import UserDto  # noqa: PLC0415

        d = dict(src_dict)
        id = d.pop("id")

        name = d.pop("name")

        options = []
        _options = d.pop("options")
        for options_item_data in _options:
            options_item = ArgumentDto.from_dict(options_item_data)

            options.append(options_item)

        _arguments = d.pop("arguments", UNSET)
        arguments: list[ArgumentDto] | Unset = UNSET
        if _arguments is not UNSET:
            arguments = []
            for arguments_item_data in _arguments:
                arguments_item = ArgumentDto.from_dict(arguments_item_data)

                arguments.append(arguments_item)

        def _parse_description(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        description = _parse_description(d.pop("description", UNSET))

        def _parse_note(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        note = _parse_note(d.pop("note", UNSET))

        _relations = d.pop("relations", UNSET)
        relations: list[RelationDto] | Unset = UNSET
        if _relations is not UNSET:
            relations = []
            for relations_item_data in _relations:
                relations_item = RelationDto.from_dict(relations_item_data)

                relations.append(relations_item)

        def _parse_semantics(data: object) -> None | SemanticsKind | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                semantics_type_0 = SemanticsKind(data)

                return semantics_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | SemanticsKind | Unset, data)

        semantics = _parse_semantics(d.pop("semantics", UNSET))

        def _parse_tests(data: object) -> list[CaseFile] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                tests_type_0 = []
                _tests_type_0 = data
                for tests_type_0_item_data in _tests_type_0:
                    tests_type_0_item = CaseFile.from_dict(tests_type_0_item_data)

                    tests_type_0.append(tests_type_0_item)

                return tests_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[CaseFile] | None | Unset, data)

        tests = _parse_tests(d.pop("tests", UNSET))

        def _parse_tie_policy(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        tie_policy = _parse_tie_policy(d.pop("tie_policy", UNSET))

        _users = d.pop("users", UNSET)
        users: list[UserDto] | Unset = UNSET
        if _users is not UNSET:
            users = []
            for users_item_data in _users:
                users_item = UserDto.from_dict(users_item_data)

                users.append(users_item)

        framework_spec = cls(
            id=id,
            name=name,
            options=options,
            arguments=arguments,
            description=description,
            note=note,
            relations=relations,
            semantics=semantics,
            tests=tests,
            tie_policy=tie_policy,
            users=users,
        )

        return framework_spec
