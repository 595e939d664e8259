from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.preferences_additional_property import PreferencesAdditionalProperty


T = TypeVar("T", bound="Preferences")


@_attrs_define
class Preferences:
    """user id → option id → sign: every user's preferences (p̂ in the paper, Sec. 4.2.1). In a
    request, options missing from a user's row mean `"0"`; a session shows every option.

        Example:
            {'care_recipient': {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}

    """

    additional_properties: dict[str, PreferencesAdditionalProperty] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:

        field_dict: dict[str, Any] = {}
        for prop_name, prop in self.additional_properties.items():
            field_dict[prop_name] = prop.to_dict()

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.preferences_additional_property import PreferencesAdditionalProperty  # noqa: PLC0415

        d = dict(src_dict)
        preferences = cls()

        additional_properties = {}
        for prop_name, prop_dict in d.items():
            additional_property = PreferencesAdditionalProperty.from_dict(prop_dict)

            additional_properties[prop_name] = additional_property

        preferences.additional_properties = additional_properties
        return preferences

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> PreferencesAdditionalProperty:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: PreferencesAdditionalProperty) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
