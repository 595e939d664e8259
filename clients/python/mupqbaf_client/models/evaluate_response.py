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
        explanation (Explanation | Unset): Relation Attribution Explanations of a set of topics, with a summary and, on
            request,
            counterfactuals (API.md "Explanation").
        notes (list[str] | Unset): Remarks about how the request was handled.
    """

    converged: bool
    iterations: int
    semantics: SemanticsKind
    strengths: EvaluateResponseStrengths
    decision: Decision | Unset = UNSET
    explanation: Explanation | Unset = UNSET
    notes: list[str] | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        converged = self.converged

        iterations = self.iterations

        semantics = self.semantics.value

        strengths = self.strengths.to_dict()

        decision: dict[str, Any] | Unset = UNSET
        if not isinstance(self.decision, Unset):
            decision = self.decision.to_dict()

        explanation: dict[str, Any] | Unset = UNSET
        if not isinstance(self.explanation, Unset):
            explanation = self.explanation.to_dict()

        notes: list[str] | Unset = UNSET
        if not isinstance(self.notes, Unset):
            notes = self.notes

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
        if explanation is not UNSET:
            field_dict["explanation"] = explanation
        if notes is not UNSET:
            field_dict["notes"] = notes

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.decision import Decision  # noqa: PLC0415
        from ..models.evaluate_response_strengths import EvaluateResponseStrengths  # noqa: PLC0415
        from ..models.explanation import Explanation  # noqa: PLC0415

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

        _explanation = d.pop("explanation", UNSET)
        explanation: Explanation | Unset
        if isinstance(_explanation, Unset):
            explanation = UNSET
        else:
            explanation = Explanation.from_dict(_explanation)

        notes = cast(list[str], d.pop("notes", UNSET))

        evaluate_response = cls(
            converged=converged,
            iterations=iterations,
            semantics=semantics,
            strengths=strengths,
            decision=decision,
            explanation=explanation,
            notes=notes,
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
