from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, cast

from attrs import define as _attrs_define

from ..types import UNSET, Unset

T = TypeVar("T", bound="MigrateBatchRequest")


@_attrs_define
class MigrateBatchRequest:
    """Body of `POST /v1/frameworks/{id}/migrate`: one bounded batch.

    Example:
        {'from': 1, 'label': ['room=3B'], 'limit': 100, 'to': 1}

    Attributes:
        from_ (int): The revision the sessions to move run on.
        to (int): The revision to move them onto.
        actor (str | Unset):
        cursor (str | Unset): The `next` of the previous batch.
        label (list[str] | Unset): `key=value` label selectors, as `GET /v1/sessions?label=` takes them: all must match.
        limit (int | Unset): Sessions per batch: default 100, at most 1000.
    """

    from_: int
    to: int
    actor: str | Unset = UNSET
    cursor: str | Unset = UNSET
    label: list[str] | Unset = UNSET
    limit: int | Unset = UNSET

    def to_dict(self) -> dict[str, Any]:
        from_ = self.from_

        to = self.to

        actor = self.actor

        cursor = self.cursor

        label: list[str] | Unset = UNSET
        if not isinstance(self.label, Unset):
            label = self.label

        limit = self.limit

        field_dict: dict[str, Any] = {}

        field_dict.update(
            {
                "from": from_,
                "to": to,
            }
        )
        if actor is not UNSET:
            field_dict["actor"] = actor
        if cursor is not UNSET:
            field_dict["cursor"] = cursor
        if label is not UNSET:
            field_dict["label"] = label
        if limit is not UNSET:
            field_dict["limit"] = limit

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        from_ = d.pop("from")

        to = d.pop("to")

        actor = d.pop("actor", UNSET)

        cursor = d.pop("cursor", UNSET)

        label = cast(list[str], d.pop("label", UNSET))

        limit = d.pop("limit", UNSET)

        migrate_batch_request = cls(
            from_=from_,
            to=to,
            actor=actor,
            cursor=cursor,
            label=label,
            limit=limit,
        )

        return migrate_batch_request
