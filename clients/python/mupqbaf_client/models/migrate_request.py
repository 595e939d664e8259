from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="MigrateRequest")


@_attrs_define
class MigrateRequest:
    """Body of `POST /v1/sessions/{id}/migrate`.

    Example:
        {'actor': 'nurse-station-3', 'revision': 1}

    Attributes:
        revision (int): The revision of the session's framework to move it onto.
        actor (str | Unset): Who asks (with API keys on, the key's name is the actor and this whom it acted for).
    """

    revision: int
    actor: str | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        revision = self.revision

        actor = self.actor

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "revision": revision,
            }
        )
        if actor is not UNSET:
            field_dict["actor"] = actor

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        revision = d.pop("revision")

        actor = d.pop("actor", UNSET)

        migrate_request = cls(
            revision=revision,
            actor=actor,
        )

        return migrate_request
