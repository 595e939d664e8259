from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar

from attrs import define as _attrs_define

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.migrate_interaction_request_revisions import MigrateInteractionRequestRevisions


T = TypeVar("T", bound="MigrateInteractionRequest")


@_attrs_define
class MigrateInteractionRequest:
    """Body of `POST /v1/interactions/{id}/migrate`.

    Example:
        {'revisions': {'repeat': 1, 'speed': 1}}

    Attributes:
        revisions (MigrateInteractionRequestRevisions): Feature → the revision of its framework to move its session onto
            (features not named
            stay).
        actor (str | Unset):
    """

    revisions: MigrateInteractionRequestRevisions
    actor: str | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        revisions = self.revisions.to_dict()

        actor = self.actor

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "revisions": revisions,
            }
        )
        if actor is not UNSET:
            field_dict["actor"] = actor

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.migrate_interaction_request_revisions import MigrateInteractionRequestRevisions  # noqa: PLC0415

        d = dict(src_dict)
        revisions = MigrateInteractionRequestRevisions.from_dict(d.pop("revisions"))

        actor = d.pop("actor", UNSET)

        migrate_interaction_request = cls(
            revisions=revisions,
            actor=actor,
        )

        return migrate_interaction_request
