from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

T = TypeVar("T", bound="PatternOutcomeView")


@_attrs_define
class PatternOutcomeView:
    """A pattern's outcome: the option selected alone, or the tied options.

    Attributes:
        selected (None | str): The option chosen alone; null for a tie.
        tied (list[str]): The tied options (empty when one is chosen).
    """

    selected: None | str
    tied: list[str]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        selected: None | str
        selected = self.selected

        tied = self.tied

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "selected": selected,
                "tied": tied,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)

        def _parse_selected(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        selected = _parse_selected(d.pop("selected"))

        tied = cast(list[str], d.pop("tied"))

        pattern_outcome_view = cls(
            selected=selected,
            tied=tied,
        )

        pattern_outcome_view.additional_properties = d
        return pattern_outcome_view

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
