from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.id_changes_view import IdChangesView
    from ..models.revision_changes_base_scores import RevisionChangesBaseScores


T = TypeVar("T", bound="RevisionChanges")


@_attrs_define
class RevisionChanges:
    """What a revision changed of the one before it.

    Attributes:
        arguments (IdChangesView): Ids added, removed and changed in one list of a framework.
        base_scores (RevisionChangesBaseScores): Arguments (and options) in both revisions whose base score differs.
        options (IdChangesView): Ids added, removed and changed in one list of a framework.
        relations (IdChangesView): Ids added, removed and changed in one list of a framework.
        settings (list[str]): Settings that differ: `name`, `description`, `semantics`, `tie_policy`.
        tests (bool): Whether its test cases differ.
        users (IdChangesView): Ids added, removed and changed in one list of a framework.
    """

    arguments: IdChangesView
    base_scores: RevisionChangesBaseScores
    options: IdChangesView
    relations: IdChangesView
    settings: list[str]
    tests: bool
    users: IdChangesView
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        arguments = self.arguments.to_dict()

        base_scores = self.base_scores.to_dict()

        options = self.options.to_dict()

        relations = self.relations.to_dict()

        settings = self.settings

        tests = self.tests

        users = self.users.to_dict()

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "arguments": arguments,
                "base_scores": base_scores,
                "options": options,
                "relations": relations,
                "settings": settings,
                "tests": tests,
                "users": users,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.id_changes_view import IdChangesView  # noqa: PLC0415
        from ..models.revision_changes_base_scores import RevisionChangesBaseScores  # noqa: PLC0415

        d = dict(src_dict)
        arguments = IdChangesView.from_dict(d.pop("arguments"))

        base_scores = RevisionChangesBaseScores.from_dict(d.pop("base_scores"))

        options = IdChangesView.from_dict(d.pop("options"))

        relations = IdChangesView.from_dict(d.pop("relations"))

        settings = cast(list[str], d.pop("settings"))

        tests = d.pop("tests")

        users = IdChangesView.from_dict(d.pop("users"))

        revision_changes = cls(
            arguments=arguments,
            base_scores=base_scores,
            options=options,
            relations=relations,
            settings=settings,
            tests=tests,
            users=users,
        )

        revision_changes.additional_properties = d
        return revision_changes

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
