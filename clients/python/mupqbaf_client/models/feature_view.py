from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast
from uuid import UUID

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.explanation import Explanation
    from ..models.outcome_view import OutcomeView
    from ..models.session_decision import SessionDecision


T = TypeVar("T", bound="FeatureView")


@_attrs_define
class FeatureView:
    """One feature of an interaction: its session and that session's current decision.

    Attributes:
        session (UUID): The feature's session (a full session: `GET /v1/sessions/{id}`).
        decision (SessionDecision | Unset): A session decision: the MUPCR decision plus the id the event log and
            `X-Decision-Id` repeat.
        determined (bool | Unset): When the feature's session has unknown observations (issue 25): whether its decision
            is
            settled whatever they are, as its decision read says.
        erased (bool | Unset): True when the feature's session is missing from the store. A feature's session is not
            erased on its own (`DELETE /v1/sessions/{id}` refuses it with 409); this reports a store
            that lost one rather than failing the whole interaction.
        explanation (Explanation | Unset): Relation Attribution Explanations of a set of topics, with a summary and, on
            request,
            counterfactuals (API.md "Explanation").
        framework (str | Unset): The session's framework; absent when the session is missing (see `erased`).
        outcomes (list[OutcomeView] | Unset): With unknowns: the possible outcomes and how many completions lead to
            each.
        relevant (list[str] | Unset): With unknowns: the relevant ones.
        summary (str | Unset): With `explain=true`: the decision in a sentence for people.
        version (int | Unset): The session's version; absent when the session is missing (see `erased`).
    """

    session: UUID
    decision: SessionDecision | Unset = UNSET
    determined: bool | Unset = UNSET
    erased: bool | Unset = UNSET
    explanation: Explanation | Unset = UNSET
    framework: str | Unset = UNSET
    outcomes: list[OutcomeView] | Unset = UNSET
    relevant: list[str] | Unset = UNSET
    summary: str | Unset = UNSET
    version: int | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        session = str(self.session)

        decision: dict[str, Any] | Unset = UNSET
        if not isinstance(self.decision, Unset):
            decision = self.decision.to_dict()

        determined = self.determined

        erased = self.erased

        explanation: dict[str, Any] | Unset = UNSET
        if not isinstance(self.explanation, Unset):
            explanation = self.explanation.to_dict()

        framework = self.framework

        outcomes: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.outcomes, Unset):
            outcomes = []
            for outcomes_item_data in self.outcomes:
                outcomes_item = outcomes_item_data.to_dict()
                outcomes.append(outcomes_item)

        relevant: list[str] | Unset = UNSET
        if not isinstance(self.relevant, Unset):
            relevant = self.relevant

        summary = self.summary

        version = self.version

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "session": session,
            }
        )
        if decision is not UNSET:
            field_dict["decision"] = decision
        if determined is not UNSET:
            field_dict["determined"] = determined
        if erased is not UNSET:
            field_dict["erased"] = erased
        if explanation is not UNSET:
            field_dict["explanation"] = explanation
        if framework is not UNSET:
            field_dict["framework"] = framework
        if outcomes is not UNSET:
            field_dict["outcomes"] = outcomes
        if relevant is not UNSET:
            field_dict["relevant"] = relevant
        if summary is not UNSET:
            field_dict["summary"] = summary
        if version is not UNSET:
            field_dict["version"] = version

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.explanation import Explanation  # noqa: PLC0415
        from ..models.outcome_view import OutcomeView  # noqa: PLC0415
        from ..models.session_decision import SessionDecision  # noqa: PLC0415

        d = dict(src_dict)
        session = UUID(d.pop("session"))

        _decision = d.pop("decision", UNSET)
        decision: SessionDecision | Unset
        if isinstance(_decision, Unset):
            decision = UNSET
        else:
            decision = SessionDecision.from_dict(_decision)

        determined = d.pop("determined", UNSET)

        erased = d.pop("erased", UNSET)

        _explanation = d.pop("explanation", UNSET)
        explanation: Explanation | Unset
        if isinstance(_explanation, Unset):
            explanation = UNSET
        else:
            explanation = Explanation.from_dict(_explanation)

        framework = d.pop("framework", UNSET)

        _outcomes = d.pop("outcomes", UNSET)
        outcomes: list[OutcomeView] | Unset = UNSET
        if _outcomes is not UNSET:
            outcomes = []
            for outcomes_item_data in _outcomes:
                outcomes_item = OutcomeView.from_dict(outcomes_item_data)

                outcomes.append(outcomes_item)

        relevant = cast(list[str], d.pop("relevant", UNSET))

        summary = d.pop("summary", UNSET)

        version = d.pop("version", UNSET)

        feature_view = cls(
            session=session,
            decision=decision,
            determined=determined,
            erased=erased,
            explanation=explanation,
            framework=framework,
            outcomes=outcomes,
            relevant=relevant,
            summary=summary,
            version=version,
        )

        feature_view.additional_properties = d
        return feature_view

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
