from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar
from uuid import UUID

from attrs import define as _attrs_define
from attrs import field as _attrs_field

if TYPE_CHECKING:
    from ..models.problem import Problem


T = TypeVar("T", bound="RefusedMigration")


@_attrs_define
class RefusedMigration:
    """A session a batch could not move, and why (the problem its own migration would answer).

    Attributes:
        id (UUID):
        problem (Problem): An RFC 9457 problem document (`application/problem+json`). `type` is
            `https://mupqbaf.org/problems/<kind>` (an identifier, not fetched), with these kinds:
            `malformed-json` (400, the body is not JSON), `unreadable-body` (400), `invalid-if-match` (400,
            an unquoted entity tag), `unauthorized` (401, no or an unknown API key), `forbidden` (403, the key's role may
            not do
            this), `not-found` (404, no resource with this id), `unknown-route` (404),
            `method-not-allowed` (405), `framework-exists` (409), `contended` (409, the session kept
            changing; retry), `invalid-idempotency-key` (400), `idempotency-key-in-flight` (409, a request
            with this key is still running), `idempotency-key-reused` (422, the key was used for another
            request), `stale-version` (412, `If-Match` names another version; `ETag` has the
            current one), `too-large` (413), `uri-too-long` (414), `headers-too-large` (431),
            `limit-exceeded` (413 or 422, a growth limit of the server; `limit` names it),
            `unsupported-media-type` (415), `malformed-bag` (400, a `.bag` body that is not the format;
            `line`/`column` say where), `invalid-value` (422, a value
            is invalid; `field` names it), `invalid-query` (422), `empty-change` (422, a change set that changes nothing),
            `unknown-argument` (422), `duplicate-argument`
            (422), `duplicate-relation` (422), `attack-and-support` (422), `observation-conflict` (422,
            an interaction change that would leave a shared observation different between features;
            `argument` names it), `shared-observation` (409, a session's own change naming an observation
            other features of its interaction share; `field` and `argument` name it),
            `interaction-label` (409, a change of the labels linking a session to its interaction),
            `interaction-feature` (409, erasing an interaction's session on its own),
            `invalid-structure` (422, a
            MUP-QBAF structure rule; `argument`/`arguments`/`relation` name what breaks it),
            `too-many-patterns` (422, an analysis above the server's limit), `internal` (500, details in the
            server log under `instance`), `storage-full` (507, the disk is full; nothing was written), `timeout` (503),
            `too-many-connections` (503, at `--max-connections`), `not-ready` (503), `http-error` (any other status). `not-
            acceptable` (406, `Accept` names no type the endpoint answers). `too-many-streams` (503, at `--max-streams` live
            streams; `Retry-After`). `busy` (503, the heavy-work queue is full; `Retry-After`). `shutting-down` (503, the
            server is stopping; retry on another replica or once it is back).
    """

    id: UUID
    problem: Problem
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        id = str(self.id)

        problem = self.problem.to_dict()

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "id": id,
                "problem": problem,
            }
        )

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.problem import Problem  # noqa: PLC0415

        d = dict(src_dict)
        id = UUID(d.pop("id"))

        problem = Problem.from_dict(d.pop("problem"))

        refused_migration = cls(
            id=id,
            problem=problem,
        )

        refused_migration.additional_properties = d
        return refused_migration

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
