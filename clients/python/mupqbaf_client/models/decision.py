from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.case import Case
from ..models.decision_status import DecisionStatus

if TYPE_CHECKING:
    from ..models.decision_strengths import DecisionStrengths
    from ..models.decision_warning import DecisionWarning


T = TypeVar("T", bound="Decision")


@_attrs_define
class Decision:
    """A MUPCR decision as the API shows it.

    Attributes:
        candidates (list[str]): The option set MUPCR maximised over.
        case (Case): The preference situation MUPCR branches on.
        cases (list[Case]): Every matching conflict case (empty when none).
        selected (None | str): The chosen option; null when tied and the tie policy is `report`.
        status (DecisionStatus): Whether MUPCR found a unique maximum.
        strengths (DecisionStrengths): Option strengths.
        tie_policy (str): What to do when options tie: `report` (status tie, selected null), `first` (first tied option
            in framework order), `prefer:<option_id>` (that option when tied, else first).
        tied (list[str]): Option ids sharing the maximum strength (empty when resolved).
        warnings (list[DecisionWarning]):
    """

    candidates: list[str]
    case: Case
    cases: list[Case]
    selected: None | str
    status: DecisionStatus
    strengths: DecisionStrengths
    tie_policy: str
    tied: list[str]
    warnings: list[DecisionWarning]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        candidates = self.candidates

        case = self.case.value

        cases = []
        for cases_item_data in self.cases:
            cases_item = cases_item_data.value
            cases.append(cases_item)

        selected: None | str
        selected = self.selected

        status = self.status.value

        strengths = self.strengths.to_dict()

        tie_policy = self.tie_policy

        tied = self.tied

        warnings = []
        for warnings_item_data in self.warnings:
            warnings_item = warnings_item_data.to_dict()
            warnings.append(warnings_item)

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "candidates": candidates,
                "case": case,
                "cases": cases,
                "selected": selected,
                "status": status,
                "strengths": strengths,
                "tie_policy": tie_policy,
                "tied": tied,
                "warnings": warnings,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.decision_strengths import DecisionStrengths  # noqa: PLC0415
        from ..models.decision_warning import DecisionWarning  # noqa: PLC0415

        d = dict(src_dict)
        candidates = cast(list[str], d.pop("candidates"))

        case = Case(d.pop("case"))

        cases = []
        _cases = d.pop("cases")
        for cases_item_data in _cases:
            cases_item = Case(cases_item_data)

            cases.append(cases_item)

        def _parse_selected(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        selected = _parse_selected(d.pop("selected"))

        status = DecisionStatus(d.pop("status"))

        strengths = DecisionStrengths.from_dict(d.pop("strengths"))

        tie_policy = d.pop("tie_policy")

        tied = cast(list[str], d.pop("tied"))

        warnings = []
        _warnings = d.pop("warnings")
        for warnings_item_data in _warnings:
            warnings_item = DecisionWarning.from_dict(warnings_item_data)

            warnings.append(warnings_item)

        decision = cls(
            candidates=candidates,
            case=case,
            cases=cases,
            selected=selected,
            status=status,
            strengths=strengths,
            tie_policy=tie_policy,
            tied=tied,
            warnings=warnings,
        )

        decision.additional_properties = d
        return decision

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
