from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.change_explanation_view import ChangeExplanationView
    from ..models.decision import Decision
    from ..models.explanation import Explanation
    from ..models.next_view import NextView
    from ..models.outcome_view import OutcomeView


T = TypeVar("T", bound="WhatIfView")


@_attrs_define
class WhatIfView:
    """What a change set would lead to (`POST /v1/sessions/{id}/what-if`).

    Attributes:
        change (ChangeExplanationView): Why the decision changed from one state to another (Kampik, Čyras & Ruiz Alarcón
            2024): the
            minimal sets of arguments (ids) that explain the change of the options' order.
        decision (Decision): A MUPCR decision as the API shows it.
        explanation (Explanation): Relation Attribution Explanations of a set of topics, with a summary and, on request,
            counterfactuals (API.md "Explanation").
        version (int): The session version the change set was tried on (nothing was written: it stays current).
        determined (bool | Unset): When the session would have unknown observations (issue 25): whether the decision
            would be
            settled whatever they are, as the decision read reports it.
        next_ (list[NextView] | Unset): With unknowns: what to check next, best first.
        outcomes (list[OutcomeView] | Unset): With unknowns: the possible outcomes.
        relevant (list[str] | Unset): With unknowns: the relevant ones.
    """

    change: ChangeExplanationView
    decision: Decision
    explanation: Explanation
    version: int
    determined: bool | Unset = UNSET
    next_: list[NextView] | Unset = UNSET
    outcomes: list[OutcomeView] | Unset = UNSET
    relevant: list[str] | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        change = self.change.to_dict()

        decision = self.decision.to_dict()

        explanation = self.explanation.to_dict()

        version = self.version

        determined = self.determined

        next_: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.next_, Unset):
            next_ = []
            for next_item_data in self.next_:
                next_item = next_item_data.to_dict()
                next_.append(next_item)

        outcomes: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.outcomes, Unset):
            outcomes = []
            for outcomes_item_data in self.outcomes:
                outcomes_item = outcomes_item_data.to_dict()
                outcomes.append(outcomes_item)

        relevant: list[str] | Unset = UNSET
        if not isinstance(self.relevant, Unset):
            relevant = self.relevant

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "change": change,
                "decision": decision,
                "explanation": explanation,
                "version": version,
            }
        )
        if determined is not UNSET:
            field_dict["determined"] = determined
        if next_ is not UNSET:
            field_dict["next"] = next_
        if outcomes is not UNSET:
            field_dict["outcomes"] = outcomes
        if relevant is not UNSET:
            field_dict["relevant"] = relevant

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.change_explanation_view import ChangeExplanationView  # noqa: PLC0415
        from ..models.decision import Decision  # noqa: PLC0415
        from ..models.explanation import Explanation  # noqa: PLC0415
        from ..models.next_view import NextView  # noqa: PLC0415
        from ..models.outcome_view import OutcomeView  # noqa: PLC0415

        d = dict(src_dict)
        change = ChangeExplanationView.from_dict(d.pop("change"))

        decision = Decision.from_dict(d.pop("decision"))

        explanation = Explanation.from_dict(d.pop("explanation"))

        version = d.pop("version")

        determined = d.pop("determined", UNSET)

        _next_ = d.pop("next", UNSET)
        next_: list[NextView] | Unset = UNSET
        if _next_ is not UNSET:
            next_ = []
            for next_item_data in _next_:
                next_item = NextView.from_dict(next_item_data)

                next_.append(next_item)

        _outcomes = d.pop("outcomes", UNSET)
        outcomes: list[OutcomeView] | Unset = UNSET
        if _outcomes is not UNSET:
            outcomes = []
            for outcomes_item_data in _outcomes:
                outcomes_item = OutcomeView.from_dict(outcomes_item_data)

                outcomes.append(outcomes_item)

        relevant = cast(list[str], d.pop("relevant", UNSET))

        what_if_view = cls(
            change=change,
            decision=decision,
            explanation=explanation,
            version=version,
            determined=determined,
            next_=next_,
            outcomes=outcomes,
            relevant=relevant,
        )

        what_if_view.additional_properties = d
        return what_if_view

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
