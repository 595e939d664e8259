from __future__ import annotations

import datetime
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.change_set import ChangeSet
    from ..models.migration_event_view import MigrationEventView
    from ..models.session_decision import SessionDecision


T = TypeVar("T", bound="EventView")


@_attrs_define
class EventView:
    """One entry of `GET /v1/sessions/{id}/events`.

    Attributes:
        actor (None | str): Who made the change, when given.
        change (ChangeSet): Body of `PATCH /v1/sessions/{id}`: one change set, applied atomically (all or nothing).
            Within a
            change set, added arguments and relations come first (so the other fields may name them), then
            deactivations, activations, base scores, preferences, semantics and tie policy. Example: {'activate': ['T3'],
            'actor': 'robot-1'}.
        decision (SessionDecision): A session decision: the MUPCR decision plus the id the event log and `X-Decision-Id`
            repeat.
        description (str): The change in words, one line, with argument labels and user names (computed when served).
            Example: observed: Lost balance in the SPPB standing-balance test; Caregiver now prefers Repeat the test.
        kind (str): `created` (version 1), `changed`, or `migrated` (moved onto another framework revision:
            `migration` says from which to which). Example: changed.
        time (datetime.datetime): RFC 3339, UTC.
        version (int): The session version this change set produced (1 = creation).
        explanation (str | Unset): The change explanation of this event
            (`/v1/sessions/{id}/events/{version}/explanation`),
            on changes whose decision differs from the previous event's (on a session stream, also on
            the first change it sends; on the ward stream, on every change). Example:
            /v1/sessions/0193a5b2-7c1d-7e4f-9a8b-0c1d2e3f4a5b/events/2/explanation.
        migration (MigrationEventView | Unset): A session's move onto a framework revision, as its event records it.
        on_behalf_of (str | Unset): With API keys on, `actor` is the key's name and this is the actor the request named.
    """

    actor: None | str
    change: ChangeSet
    decision: SessionDecision
    description: str
    kind: str
    time: datetime.datetime
    version: int
    explanation: str | Unset = UNSET
    migration: MigrationEventView | Unset = UNSET
    on_behalf_of: str | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        actor: None | str
        actor = self.actor

        change = self.change.to_dict()

        decision = self.decision.to_dict()

        description = self.description

        kind = self.kind

        time = self.time.isoformat()

        version = self.version

        explanation = self.explanation

        migration: dict[str, Any] | Unset = UNSET
        if not isinstance(self.migration, Unset):
            migration = self.migration.to_dict()

        on_behalf_of = self.on_behalf_of

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "actor": actor,
                "change": change,
                "decision": decision,
                "description": description,
                "kind": kind,
                "time": time,
                "version": version,
            }
        )
        if explanation is not UNSET:
            field_dict["explanation"] = explanation
        if migration is not UNSET:
            field_dict["migration"] = migration
        if on_behalf_of is not UNSET:
            field_dict["on_behalf_of"] = on_behalf_of

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.change_set import ChangeSet  # noqa: PLC0415
        from ..models.migration_event_view import MigrationEventView  # noqa: PLC0415
        from ..models.session_decision import SessionDecision  # noqa: PLC0415

        d = dict(src_dict)

        def _parse_actor(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        actor = _parse_actor(d.pop("actor"))

        change = ChangeSet.from_dict(d.pop("change"))

        decision = SessionDecision.from_dict(d.pop("decision"))

        description = d.pop("description")

        kind = d.pop("kind")

        time = datetime.datetime.fromisoformat(d.pop("time"))

        version = d.pop("version")

        explanation = d.pop("explanation", UNSET)

        _migration = d.pop("migration", UNSET)
        migration: MigrationEventView | Unset
        if isinstance(_migration, Unset):
            migration = UNSET
        else:
            migration = MigrationEventView.from_dict(_migration)

        on_behalf_of = d.pop("on_behalf_of", UNSET)

        event_view = cls(
            actor=actor,
            change=change,
            decision=decision,
            description=description,
            kind=kind,
            time=time,
            version=version,
            explanation=explanation,
            migration=migration,
            on_behalf_of=on_behalf_of,
        )

        event_view.additional_properties = d
        return event_view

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
