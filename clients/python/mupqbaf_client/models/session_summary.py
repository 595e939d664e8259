from __future__ import annotations

import datetime
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar
from uuid import UUID

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.preferences import Preferences
    from ..models.session_decision import SessionDecision
    from ..models.session_summary_labels import SessionSummaryLabels


T = TypeVar("T", bound="SessionSummary")


@_attrs_define
class SessionSummary:
    """A session in a list: its identity, version, labels, every declared user's preferences and the
    current decision (what one line of a ward's screen shows).

        Attributes:
            created_at (datetime.datetime):
            decision (SessionDecision): A session decision: the MUPCR decision plus the id the event log and `X-Decision-Id`
                repeat.
            framework (str):
            framework_revision (int): The revision of `framework` the session runs on.
            id (UUID):
            labels (SessionSummaryLabels): The session's labels.
            preferences (Preferences): user id → option id → sign: every user's preferences (p̂ in the paper, Sec. 4.2.1).
                In a
                request, options missing from a user's row mean `"0"`; a session shows every option. Example: {'care_recipient':
                {'not_r': '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}.
            updated_at (datetime.datetime):
            version (int):
            summary (str | Unset): With `include=summary`: the decision in a sentence for people (the explanation's
                `summary`). Absent when the session changed or went while the page was read.
    """

    created_at: datetime.datetime
    decision: SessionDecision
    framework: str
    framework_revision: int
    id: UUID
    labels: SessionSummaryLabels
    preferences: Preferences
    updated_at: datetime.datetime
    version: int
    summary: str | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        created_at = self.created_at.isoformat()

        decision = self.decision.to_dict()

        framework = self.framework

        framework_revision = self.framework_revision

        id = str(self.id)

        labels = self.labels.to_dict()

        preferences = self.preferences.to_dict()

        updated_at = self.updated_at.isoformat()

        version = self.version

        summary = self.summary

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "created_at": created_at,
                "decision": decision,
                "framework": framework,
                "framework_revision": framework_revision,
                "id": id,
                "labels": labels,
                "preferences": preferences,
                "updated_at": updated_at,
                "version": version,
            }
        )
        if summary is not UNSET:
            field_dict["summary"] = summary

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.preferences import Preferences  # noqa: PLC0415
        from ..models.session_decision import SessionDecision  # noqa: PLC0415
        from ..models.session_summary_labels import SessionSummaryLabels  # noqa: PLC0415

        d = dict(src_dict)
        created_at = datetime.datetime.fromisoformat(d.pop("created_at"))

        decision = SessionDecision.from_dict(d.pop("decision"))

        framework = d.pop("framework")

        framework_revision = d.pop("framework_revision")

        id = UUID(d.pop("id"))

        labels = SessionSummaryLabels.from_dict(d.pop("labels"))

        preferences = Preferences.from_dict(d.pop("preferences"))

        updated_at = datetime.datetime.fromisoformat(d.pop("updated_at"))

        version = d.pop("version")

        summary = d.pop("summary", UNSET)

        session_summary = cls(
            created_at=created_at,
            decision=decision,
            framework=framework,
            framework_revision=framework_revision,
            id=id,
            labels=labels,
            preferences=preferences,
            updated_at=updated_at,
            version=version,
            summary=summary,
        )

        session_summary.additional_properties = d
        return session_summary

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
