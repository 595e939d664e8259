from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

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
        explanation (Explanation | None | Unset):
    """

    decision: SessionDecision
    strengths: DecisionViewStrengths
    version: int
    explanation: Explanation | None | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        from ..models.explanation import Explanation  # noqa: PLC0415

        decision = self.decision.to_dict()

        strengths = self.strengths.to_dict()

        version = self.version

        explanation: dict[str, Any] | None | Unset
        if isinstance(self.explanation, Unset):
            explanation = UNSET
        elif isinstance(self.explanation, Explanation):
            explanation = self.explanation.to_dict()
        else:
            explanation = self.explanation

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

        def _parse_explanation(data: object) -> Explanation | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                explanation_type_0 = Explanation.from_dict(data)

                return explanation_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(Explanation | None | Unset, data)

        explanation = _parse_explanation(d.pop("explanation", UNSET))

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
