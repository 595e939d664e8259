from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.decision_status import DecisionStatus
from ..types import UNSET, Unset

T = TypeVar("T", bound="OutcomeView")


@_attrs_define
class OutcomeView:
    """One possible outcome of the completions of the unknowns.

    Attributes:
        completions (int): Completions leading to it.
        selected (None | str): The option chosen; null for a tie.
        status (DecisionStatus): Whether MUPCR found a unique maximum.
        tied (list[str]): The tied options (empty when resolved).
        probability (float | Unset): Its probability under `p_active`; absent without priors.
    """

    completions: int
    selected: None | str
    status: DecisionStatus
    tied: list[str]
    probability: float | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        completions = self.completions

        selected: None | str
        selected = self.selected

        status = self.status.value

        tied = self.tied

        probability = self.probability

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "completions": completions,
                "selected": selected,
                "status": status,
                "tied": tied,
            }
        )
        if probability is not UNSET:
            field_dict["probability"] = probability

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        completions = d.pop("completions")

        def _parse_selected(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        selected = _parse_selected(d.pop("selected"))

        status = DecisionStatus(d.pop("status"))

        tied = cast(list[str], d.pop("tied"))

        probability = d.pop("probability", UNSET)

        outcome_view = cls(
            completions=completions,
            selected=selected,
            status=status,
            tied=tied,
            probability=probability,
        )

        outcome_view.additional_properties = d
        return outcome_view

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
