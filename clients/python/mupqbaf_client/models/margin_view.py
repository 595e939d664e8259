from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.margin_view_perturbation import MarginViewPerturbation


T = TypeVar("T", bound="MarginView")


@_attrs_define
class MarginView:
    """The margin ε of a decision: no change of at most `lower` in each active non-option argument's
    base score changes the outcome; the `perturbation` (at most `upper` each) does.

        Attributes:
            lower (float): Sound lower bound.
            perturbation (MarginViewPerturbation): That perturbation: argument id → new base score.
            sentence (str): For people.
            upper (float | None): The largest change of a perturbation found to change the outcome; null when none was
                found.
    """

    lower: float
    perturbation: MarginViewPerturbation
    sentence: str
    upper: float | None
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        lower = self.lower

        perturbation = self.perturbation.to_dict()

        sentence = self.sentence

        upper: float | None
        upper = self.upper

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "lower": lower,
                "perturbation": perturbation,
                "sentence": sentence,
                "upper": upper,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.margin_view_perturbation import MarginViewPerturbation  # noqa: PLC0415

        d = dict(src_dict)
        lower = d.pop("lower")

        perturbation = MarginViewPerturbation.from_dict(d.pop("perturbation"))

        sentence = d.pop("sentence")

        def _parse_upper(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        upper = _parse_upper(d.pop("upper"))

        margin_view = cls(
            lower=lower,
            perturbation=perturbation,
            sentence=sentence,
            upper=upper,
        )

        margin_view.additional_properties = d
        return margin_view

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
