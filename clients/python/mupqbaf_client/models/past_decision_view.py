from __future__ import annotations

import datetime
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast
from uuid import UUID

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.explanation import Explanation
    from ..models.outcome_view import OutcomeView
    from ..models.past_decision_view_strengths import PastDecisionViewStrengths
    from ..models.session_decision import SessionDecision


T = TypeVar("T", bound="PastDecisionView")


@_attrs_define
class PastDecisionView:
    """`GET /v1/decisions/{decision_id}`: a decision, where and when it was taken.

    Attributes:
        decision (SessionDecision): A session decision: the MUPCR decision plus the id the event log and `X-Decision-Id`
            repeat.
        session_id (UUID): The session the decision belongs to.
        strengths (PastDecisionViewStrengths): σ of every active argument at that version, options included.
        time (datetime.datetime): When it was taken (its event's time), RFC 3339.
        version (int): The session version it was taken at.
        determined (bool | Unset): When the session had unknown observations at that version (issue 25): whether the
            decision was settled whatever they were, as the decision read reported it then.
        explanation (Explanation | Unset): Relation Attribution Explanations of a set of topics, with a summary and, on
            request,
            counterfactuals (API.md "Explanation").
        outcomes (list[OutcomeView] | Unset): With unknowns: the possible outcomes and how many completions led to each.
        relevant (list[str] | Unset): With unknowns: the relevant ones.
    """

    decision: SessionDecision
    session_id: UUID
    strengths: PastDecisionViewStrengths
    time: datetime.datetime
    version: int
    determined: bool | Unset = UNSET
    explanation: Explanation | Unset = UNSET
    outcomes: list[OutcomeView] | Unset = UNSET
    relevant: list[str] | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        decision = self.decision.to_dict()

        session_id = str(self.session_id)

        strengths = self.strengths.to_dict()

        time = self.time.isoformat()

        version = self.version

        determined = self.determined

        explanation: dict[str, Any] | Unset = UNSET
        if not isinstance(self.explanation, Unset):
            explanation = self.explanation.to_dict()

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
                "session_id": session_id,
                "strengths": strengths,
                "time": time,
                "version": version,
            }
        )
        if determined is not UNSET:
            field_dict["determined"] = determined
        if explanation is not UNSET:
            field_dict["explanation"] = explanation
        if outcomes is not UNSET:
            field_dict["outcomes"] = outcomes
        if relevant is not UNSET:
            field_dict["relevant"] = relevant

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.explanation import Explanation  # noqa: PLC0415
        from ..models.outcome_view import OutcomeView  # noqa: PLC0415
        from ..models.past_decision_view_strengths import PastDecisionViewStrengths  # noqa: PLC0415
        from ..models.session_decision import SessionDecision  # noqa: PLC0415

        d = dict(src_dict)
        decision = SessionDecision.from_dict(d.pop("decision"))

        session_id = UUID(d.pop("session_id"))

        strengths = PastDecisionViewStrengths.from_dict(d.pop("strengths"))

        time = datetime.datetime.fromisoformat(d.pop("time"))

        version = d.pop("version")

        determined = d.pop("determined", UNSET)

        _explanation = d.pop("explanation", UNSET)
        explanation: Explanation | Unset
        if isinstance(_explanation, Unset):
            explanation = UNSET
        else:
            explanation = Explanation.from_dict(_explanation)

        _outcomes = d.pop("outcomes", UNSET)
        outcomes: list[OutcomeView] | Unset = UNSET
        if _outcomes is not UNSET:
            outcomes = []
            for outcomes_item_data in _outcomes:
                outcomes_item = OutcomeView.from_dict(outcomes_item_data)

                outcomes.append(outcomes_item)

        relevant = cast(list[str], d.pop("relevant", UNSET))

        past_decision_view = cls(
            decision=decision,
            session_id=session_id,
            strengths=strengths,
            time=time,
            version=version,
            determined=determined,
            explanation=explanation,
            outcomes=outcomes,
            relevant=relevant,
        )

        past_decision_view.additional_properties = d
        return past_decision_view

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
