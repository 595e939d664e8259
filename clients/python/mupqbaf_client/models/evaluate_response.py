from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..models.semantics_kind import SemanticsKind
from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.decision import Decision
    from ..models.evaluate_response_strengths import EvaluateResponseStrengths
    from ..models.explanation import Explanation
    from ..models.margin_view import MarginView
    from ..models.next_view import NextView
    from ..models.outcome_view import OutcomeView


T = TypeVar("T", bound="EvaluateResponse")


@_attrs_define
class EvaluateResponse:
    """Response of `POST /v1/evaluate`.

    Attributes:
        converged (bool): Whether the solver reached its tolerance (always true on acyclic graphs).
        iterations (int): Topological passes (1 on acyclic graphs) or RK4 steps (cyclic graphs).
        semantics (SemanticsKind): The semantics a request can name.
        strengths (EvaluateResponseStrengths): σ of every argument.
        decision (Decision | Unset): A MUPCR decision as the API shows it.
        determined (bool | Unset): With `unknown`: whether every completion gives the same outcome.
        explanation (Explanation | Unset): Relation Attribution Explanations of a set of topics, with a summary and, on
            request,
            counterfactuals (API.md "Explanation").
        margin (MarginView | Unset): The margin ε of a decision: no change of at most `lower` in each active non-option
            argument's
            base score changes the outcome; the `perturbation` (at most `upper` each) does.
        next_ (list[NextView] | Unset): With `next`: what to check next, best first.
        notes (list[str] | Unset): Remarks about how the request was handled.
        outcomes (list[OutcomeView] | Unset): With `unknown`: the possible outcomes, the likeliest first (with
            `p_active`), then most
            completions.
        relevant (list[str] | Unset): With `unknown`: the unknowns two completions differing only in which decide
            differently.
    """

    converged: bool
    iterations: int
    semantics: SemanticsKind
    strengths: EvaluateResponseStrengths
    decision: Decision | Unset = UNSET
    determined: bool | Unset = UNSET
    explanation: Explanation | Unset = UNSET
    margin: MarginView | Unset = UNSET
    next_: list[NextView] | Unset = UNSET
    notes: list[str] | Unset = UNSET
    outcomes: list[OutcomeView] | Unset = UNSET
    relevant: list[str] | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        converged = self.converged

        iterations = self.iterations

        semantics = self.semantics.value

        strengths = self.strengths.to_dict()

        decision: dict[str, Any] | Unset = UNSET
        if not isinstance(self.decision, Unset):
            decision = self.decision.to_dict()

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

        notes: list[str] | Unset = UNSET
        if not isinstance(self.notes, Unset):
            notes = self.notes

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
                "converged": converged,
                "iterations": iterations,
                "semantics": semantics,
                "strengths": strengths,
            }
        )
        if decision is not UNSET:
            field_dict["decision"] = decision
        if determined is not UNSET:
            field_dict["determined"] = determined
        if explanation is not UNSET:
            field_dict["explanation"] = explanation
        if margin is not UNSET:
            field_dict["margin"] = margin
        if next_ is not UNSET:
            field_dict["next"] = next_
        if notes is not UNSET:
            field_dict["notes"] = notes
        if outcomes is not UNSET:
            field_dict["outcomes"] = outcomes
        if relevant is not UNSET:
            field_dict["relevant"] = relevant

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.decision import Decision  # noqa: PLC0415
        from ..models.evaluate_response_strengths import EvaluateResponseStrengths  # noqa: PLC0415
        from ..models.explanation import Explanation  # noqa: PLC0415
        from ..models.margin_view import MarginView  # noqa: PLC0415
        from ..models.next_view import NextView  # noqa: PLC0415
        from ..models.outcome_view import OutcomeView  # noqa: PLC0415

        d = dict(src_dict)
        converged = d.pop("converged")

        iterations = d.pop("iterations")

        semantics = SemanticsKind(d.pop("semantics"))

        strengths = EvaluateResponseStrengths.from_dict(d.pop("strengths"))

        _decision = d.pop("decision", UNSET)
        decision: Decision | Unset
        if isinstance(_decision, Unset):
            decision = UNSET
        else:
            decision = Decision.from_dict(_decision)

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

        notes = cast(list[str], d.pop("notes", UNSET))

        _outcomes = d.pop("outcomes", UNSET)
        outcomes: list[OutcomeView] | Unset = UNSET
        if _outcomes is not UNSET:
            outcomes = []
            for outcomes_item_data in _outcomes:
                outcomes_item = OutcomeView.from_dict(outcomes_item_data)

                outcomes.append(outcomes_item)

        relevant = cast(list[str], d.pop("relevant", UNSET))

        evaluate_response = cls(
            converged=converged,
            iterations=iterations,
            semantics=semantics,
            strengths=strengths,
            decision=decision,
            determined=determined,
            explanation=explanation,
            margin=margin,
            next_=next_,
            notes=notes,
            outcomes=outcomes,
            relevant=relevant,
        )

        evaluate_response.additional_properties = d
        return evaluate_response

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
