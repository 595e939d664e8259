from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

T = TypeVar("T", bound="MigrationEventView")


@_attrs_define
class MigrationEventView:
    """A session's move onto a framework revision, as its event records it.

    Attributes:
        deactivated (list[str]): Arguments the new revision no longer has, which the migration deactivated.
        to (int):
        from_ (int | Unset): The revision it ran on (absent for a creation).
    """

    deactivated: list[str]
    to: int
    from_: int | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        deactivated = self.deactivated

        to = self.to

        from_ = self.from_

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "deactivated": deactivated,
                "to": to,
            }
        )
        if from_ is not UNSET:
            field_dict["from"] = from_

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        deactivated = cast(list[str], d.pop("deactivated"))

        to = d.pop("to")

        from_ = d.pop("from", UNSET)

        migration_event_view = cls(
            deactivated=deactivated,
            to=to,
            from_=from_,
        )

        migration_event_view.additional_properties = d
        return migration_event_view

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
