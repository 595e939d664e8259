from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

T = TypeVar("T", bound="NextView")


@_attrs_define
class NextView:
    """An unknown worth observing, with what observing it settles.

    Attributes:
        argument (str):
        expected_outcomes (float): The expected number of outcomes still possible once it is observed.
        p_determined (float): The probability that the decision is determined once it is observed.
        sentence (str): For the robot to say.
    """

    argument: str
    expected_outcomes: float
    p_determined: float
    sentence: str
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        argument = self.argument

        expected_outcomes = self.expected_outcomes

        p_determined = self.p_determined

        sentence = self.sentence

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "argument": argument,
                "expected_outcomes": expected_outcomes,
                "p_determined": p_determined,
                "sentence": sentence,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        argument = d.pop("argument")

        expected_outcomes = d.pop("expected_outcomes")

        p_determined = d.pop("p_determined")

        sentence = d.pop("sentence")

        next_view = cls(
            argument=argument,
            expected_outcomes=expected_outcomes,
            p_determined=p_determined,
            sentence=sentence,
        )

        next_view.additional_properties = d
        return next_view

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
