from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.decision_view_strengths import DecisionViewStrengths
    from ..models.explanation import Explanation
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
        explanation (Explanation | Unset): Relation Attribution Explanations of a set of topics, with a summary and, on
            request,
            counterfactuals (API.md "Explanation").
    """

    decision: SessionDecision
    strengths: DecisionViewStrengths
    version: int
    explanation: Explanation | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        decision = self.decision.to_dict()

        strengths = self.strengths.to_dict()

        version = self.version

        explanation: dict[str, Any] | Unset = UNSET
        if not isinstance(self.explanation, Unset):
            explanation = self.explanation.to_dict()

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "decision": decision,
                "strengths": strengths,
                "version": version,
            }
        )
        if explanation is not UNSET:
            field_dict["explanation"] = explanation

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.decision_view_strengths import DecisionViewStrengths  # noqa: PLC0415
        from ..models.explanation import Explanation  # noqa: PLC0415
        from ..models.session_decision import SessionDecision  # noqa: PLC0415

        d = dict(src_dict)
        decision = SessionDecision.from_dict(d.pop("decision"))

        strengths = DecisionViewStrengths.from_dict(d.pop("strengths"))

        version = d.pop("version")

        _explanation = d.pop("explanation", UNSET)
        explanation: Explanation | Unset
        if isinstance(_explanation, Unset):
            explanation = UNSET
        else:
            explanation = Explanation.from_dict(_explanation)

        decision_view = cls(
            decision=decision,
            strengths=strengths,
            version=version,
            explanation=explanation,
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
