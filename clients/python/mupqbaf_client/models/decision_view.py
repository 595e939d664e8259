from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.decision_view_strengths import DecisionViewStrengths
    from ..models.explanation import Explanation
    from ..models.margin_view import MarginView
    from ..models.next_view import NextView
    from ..models.outcome_view import OutcomeView
    from ..models.session_decision import SessionDecision


T = TypeVar("T", bound="DecisionView")


@_attrs_define
class DecisionView:
    """`GET /v1/sessions/{id}/decision`.

    Attributes:
        decision (SessionDecision): A session decision: the MUPCR decision plus the id the event log and `X-Decision-Id`
            repeat.
        strengths (DecisionViewStrengths): σ of every active argument, options included.
        version (int): The session version this decision belongs to (the `ETag`).
        determined (bool | Unset): With unknown observations (or `next=true`): whether every completion of the session's
            unknowns gives the same outcome, as `POST /v1/evaluate` reports it. The `decision` is the
            one with every unknown inactive.
        explanation (Explanation | Unset): Relation Attribution Explanations of a set of topics, with a summary and, on
            request,
            counterfactuals (API.md "Explanation").
        margin (MarginView | Unset): The margin ε of a decision: no change of at most `lower` in each active non-option
            argument's
            base score changes the outcome; the `perturbation` (at most `upper` each) does.
        next_ (list[NextView] | Unset): With `next=true`: what to check next, best first (empty when the decision is
            determined).
        outcomes (list[OutcomeView] | Unset): With unknown observations: the possible outcomes, the likeliest first
            (with `p_active`),
            then most completions.
        relevant (list[str] | Unset): With unknown observations: the unknowns two completions differing only in which
            decide
            differently.
    """

    decision: SessionDecision
    strengths: DecisionViewStrengths
    version: int
    determined: bool | Unset = UNSET
    explanation: Explanation | Unset = UNSET
    margin: MarginView | Unset = UNSET
    next_: list[NextView] | Unset = UNSET
    outcomes: list[OutcomeView] | Unset = UNSET
    relevant: list[str] | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        decision = self.decision.to_dict()

        strengths = self.strengths.to_dict()

        version = self.version

        determined = self.determined

        explanation: dict[str, Any] | Unset = UNSET
        if not isinstance(self.explanation, Unset):
            explanation = self.explanation.to_dict()

        margin: dict[str, Any] | Unset = UNSET
        if not isinstance(self.margin, Unset):
            margin = self.margin.to_dict()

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
                "decision": decision,
                "strengths": strengths,
                "version": version,
            }
        )
        if determined is not UNSET:
            field_dict["determined"] = determined
        if explanation is not UNSET:
            field_dict["explanation"] = explanation
        if margin is not UNSET:
            field_dict["margin"] = margin
        if next_ is not UNSET:
            field_dict["next"] = next_
        if outcomes is not UNSET:
            field_dict["outcomes"] = outcomes
        if relevant is not UNSET:
            field_dict["relevant"] = relevant

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.decision_view_strengths import DecisionViewStrengths  # noqa: PLC0415
        from ..models.explanation import Explanation  # noqa: PLC0415
        from ..models.margin_view import MarginView  # noqa: PLC0415
        from ..models.next_view import NextView  # noqa: PLC0415
        from ..models.outcome_view import OutcomeView  # noqa: PLC0415
        from ..models.session_decision import SessionDecision  # noqa: PLC0415

        d = dict(src_dict)
        decision = SessionDecision.from_dict(d.pop("decision"))

        strengths = DecisionViewStrengths.from_dict(d.pop("strengths"))

        version = d.pop("version")

        determined = d.pop("determined", UNSET)

        _explanation = d.pop("explanation", UNSET)
        explanation: Explanation | Unset
        if isinstance(_explanation, Unset):
            explanation = UNSET
        else:
            explanation = Explanation.from_dict(_explanation)

        _margin = d.pop("margin", UNSET)
        margin: MarginView | Unset
        if isinstance(_margin, Unset):
            margin = UNSET
        else:
            margin = MarginView.from_dict(_margin)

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

        decision_view = cls(
            decision=decision,
            strengths=strengths,
            version=version,
            determined=determined,
            explanation=explanation,
            margin=margin,
            next_=next_,
            outcomes=outcomes,
            relevant=relevant,
        )

        decision_view.additional_properties = d
        return decision_view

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
