from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.change_set_preferences_type_0_additional_property import ChangeSetPreferencesType0AdditionalProperty


T = TypeVar("T", bound="ChangeSetPreferencesType0")


@_attrs_define
class ChangeSetPreferencesType0:
    """Replaces the preferences of each named user (options missing from a user's row become `"0"`);
    users not named keep theirs.

    """

    additional_properties: dict[str, ChangeSetPreferencesType0AdditionalProperty] = _attrs_field(
        init=False, factory=dict
    )

    def to_dict(self) -> dict[str, Any]:

        field_dict: dict[str, Any] = {}
        for prop_name, prop in self.additional_properties.items():
            field_dict[prop_name] = prop.to_dict()

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.change_set_preferences_type_0_additional_property import (
            ChangeSetPreferencesType0AdditionalProperty,  # noqa: PLC0415
        )

        d = dict(src_dict)
        change_set_preferences_type_0 = cls()

        additional_properties = {}
        for prop_name, prop_dict in d.items():
            additional_property = ChangeSetPreferencesType0AdditionalProperty.from_dict(prop_dict)

            additional_properties[prop_name] = additional_property

        change_set_preferences_type_0.additional_properties = additional_properties
        return change_set_preferences_type_0

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> ChangeSetPreferencesType0AdditionalProperty:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: ChangeSetPreferencesType0AdditionalProperty) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
