from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.sign import Sign
from ..types import UNSET, Unset

T = TypeVar("T", bound="DecisionWarning")


@_attrs_define
class DecisionWarning:
    """Something the decision's consumer should know, e.g. an inconsistent user (SPEC §5).

    Attributes:
        kind (str): Machine-readable kind, e.g. `inconsistent_user`.
        message (str): A sentence for people.
        option (str | Unset): The option concerned.
        preference (Sign | Unset): A user's categorical preference for one option: `+` (for it), `-` (against it), `0`
            (indifferent). Generated clients name them plus, minus and zero (`x-enum-varnames`).
        user (str | Unset): The user concerned.
    """

    kind: str
    message: str
    option: str | Unset = UNSET
    preference: Sign | Unset = UNSET
    user: str | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        kind = self.kind

        message = self.message

        option = self.option

        preference: str | Unset = UNSET
        if not isinstance(self.preference, Unset):
            preference = self.preference.value

        user = self.user

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "kind": kind,
                "message": message,
            }
        )
        if option is not UNSET:
            field_dict["option"] = option
        if preference is not UNSET:
            field_dict["preference"] = preference
        if user is not UNSET:
            field_dict["user"] = user

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        kind = d.pop("kind")

        message = d.pop("message")

        option = d.pop("option", UNSET)

        _preference = d.pop("preference", UNSET)
        preference: Sign | Unset
        if isinstance(_preference, Unset):
            preference = UNSET
        else:
            preference = Sign(_preference)

        user = d.pop("user", UNSET)

        decision_warning = cls(
            kind=kind,
            message=message,
            option=option,
            preference=preference,
            user=user,
        )

        decision_warning.additional_properties = d
        return decision_warning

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
