from __future__ import annotations

import datetime
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.revision_changes import RevisionChanges


T = TypeVar("T", bound="RevisionView")


@_attrs_define
class RevisionView:
    """One revision in a framework's revision list.

    Attributes:
        changes (None | RevisionChanges):
        created_at (datetime.datetime):
        revision (int):
        summary (str): A sentence: what changed, in words.
        actor (str | Unset):
        note (str | Unset):
    """

    changes: None | RevisionChanges
    created_at: datetime.datetime
    revision: int
    summary: str
    actor: str | Unset = UNSET
    note: str | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        from ..models.revision_changes import RevisionChanges  # noqa: PLC0415

        changes: dict[str, Any] | None
        if isinstance(self.changes, RevisionChanges):
            changes = self.changes.to_dict()
        else:
            changes = self.changes

        created_at = self.created_at.isoformat()

        revision = self.revision

        summary = self.summary

        actor = self.actor

        note = self.note

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "changes": changes,
                "created_at": created_at,
                "revision": revision,
                "summary": summary,
            }
        )
        if actor is not UNSET:
            field_dict["actor"] = actor
        if note is not UNSET:
            field_dict["note"] = note

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.revision_changes import RevisionChanges  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_changes(data: object) -> None | RevisionChanges:
            if data is None:
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                changes_type_0 = RevisionChanges.from_dict(data)

                return changes_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | RevisionChanges, data)

        changes = _parse_changes(d.pop("changes"))

        created_at = datetime.datetime.fromisoformat(d.pop("created_at"))

        revision = d.pop("revision")

        summary = d.pop("summary")

        actor = d.pop("actor", UNSET)

        note = d.pop("note", UNSET)

        revision_view = cls(
            changes=changes,
            created_at=created_at,
            revision=revision,
            summary=summary,
            actor=actor,
            note=note,
        )

        revision_view.additional_properties = d
        return revision_view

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
