from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.change_set import ChangeSet
    from ..models.session_decision import SessionDecision


T = TypeVar("T", bound="EventView")


@_attrs_define
class EventView:
    """One entry of `GET /v1/sessions/{id}/events`.

    Attributes:
        change (ChangeSet): Body of `PATCH /v1/sessions/{id}`: one change set, applied atomically (all or nothing).
            Within a
            change set, added arguments and relations come first (so the other fields may name them), then
            deactivations, activations, base scores, preferences, semantics and tie policy.
        decision (SessionDecision): A session decision: the MUPCR decision plus the id the event log and `X-Decision-Id`
            repeat.
        kind (str): `created` (version 1) or `changed`. Example: changed.
        time (str): RFC 3339, UTC.
        version (int): The session version this change set produced (1 = creation).
        actor (None | str | Unset): Who made the change, when given.
    """

    change: ChangeSet
    decision: SessionDecision
    kind: str
    time: str
    version: int
    actor: None | str | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        change = self.change.to_dict()

        decision = self.decision.to_dict()

        kind = self.kind

        time = self.time

        version = self.version

        actor: None | str | Unset
        if isinstance(self.actor, Unset):
            actor = UNSET
        else:
            actor = self.actor

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "change": change,
                "decision": decision,
                "kind": kind,
                "time": time,
                "version": version,
            }
        )
        if actor is not UNSET:
            field_dict["actor"] = actor

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.change_set import ChangeSet  # noqa: PLC0415
        from ..models.session_decision import SessionDecision  # noqa: PLC0415

        d = dict(src_dict)
        change = ChangeSet.from_dict(d.pop("change"))

        decision = SessionDecision.from_dict(d.pop("decision"))

        kind = d.pop("kind")

        time = d.pop("time")

        version = d.pop("version")

        def _parse_actor(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        actor = _parse_actor(d.pop("actor", UNSET))

        event_view = cls(
            change=change,
            decision=decision,
            kind=kind,
            time=time,
            version=version,
            actor=actor,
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
