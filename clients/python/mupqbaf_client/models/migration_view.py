from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.session_decision import SessionDecision
    from ..models.session_view import SessionView


T = TypeVar("T", bound="MigrationView")


@_attrs_define
class MigrationView:
    """A session after `POST /v1/sessions/{id}/migrate`.

    Attributes:
        deactivated (list[str]): Arguments the session had activated that the revision no longer has: deactivated.
        decision_after (SessionDecision): A session decision: the MUPCR decision plus the id the event log and
            `X-Decision-Id` repeat.
        decision_before (SessionDecision): A session decision: the MUPCR decision plus the id the event log and
            `X-Decision-Id` repeat.
        decision_changed (bool): Whether the selected option or the status changed.
        from_ (int): The revision it ran on.
        migrated (bool): False when the session ran on that revision already (nothing was written).
        session (SessionView): A session as `GET /v1/sessions/{id}` shows it.
        to (int): The revision it runs on now.
        explanation (str | Unset): The migration event's change explanation (sufficient, counterfactual and necessary
            sets, before on the old revision and after on the new), when one was written. Example:
            /v1/sessions/0193a5b2-7c1d-7e4f-9a8b-0c1d2e3f4a5b/events/4/explanation.
    """

    deactivated: list[str]
    decision_after: SessionDecision
    decision_before: SessionDecision
    decision_changed: bool
    from_: int
    migrated: bool
    session: SessionView
    to: int
    explanation: str | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        deactivated = self.deactivated

        decision_after = self.decision_after.to_dict()

        decision_before = self.decision_before.to_dict()

        decision_changed = self.decision_changed

        from_ = self.from_

        migrated = self.migrated

        session = self.session.to_dict()

        to = self.to

        explanation = self.explanation

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "deactivated": deactivated,
                "decision_after": decision_after,
                "decision_before": decision_before,
                "decision_changed": decision_changed,
                "from": from_,
                "migrated": migrated,
                "session": session,
                "to": to,
            }
        )
        if explanation is not UNSET:
            field_dict["explanation"] = explanation

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.session_decision import SessionDecision  # noqa: PLC0415
        from ..models.session_view import SessionView  # noqa: PLC0415

        d = dict(src_dict)
        deactivated = cast(list[str], d.pop("deactivated"))

        decision_after = SessionDecision.from_dict(d.pop("decision_after"))

        decision_before = SessionDecision.from_dict(d.pop("decision_before"))

        decision_changed = d.pop("decision_changed")

        from_ = d.pop("from")

        migrated = d.pop("migrated")

        session = SessionView.from_dict(d.pop("session"))

        to = d.pop("to")

        explanation = d.pop("explanation", UNSET)

        migration_view = cls(
            deactivated=deactivated,
            decision_after=decision_after,
            decision_before=decision_before,
            decision_changed=decision_changed,
            from_=from_,
            migrated=migrated,
            session=session,
            to=to,
            explanation=explanation,
        )

        migration_view.additional_properties = d
        return migration_view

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
