from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeVar, cast

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

if TYPE_CHECKING:
    from ..models.problem_limit import ProblemLimit
    from ..models.relation_dto import RelationDto


T = TypeVar("T", bound="Problem")


@_attrs_define
class Problem:
    """An RFC 9457 problem document (`application/problem+json`). `type` is
    `https://mupqbaf.org/problems/<kind>` (an identifier, not fetched), with these kinds:
    `malformed-json` (400, the body is not JSON), `unreadable-body` (400), `invalid-if-match` (400,
    an unquoted entity tag), `unauthorized` (401, no or an unknown API key), `forbidden` (403, the key's role may not do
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
    server log under `instance`), `storage-full` (507, the disk is full; nothing was written), `timeout` (503), `too-
    many-connections` (503, at `--max-connections`), `not-ready` (503), `http-error` (any other status). `not-
    acceptable` (406, `Accept` names no type the endpoint answers). `too-many-streams` (503, at `--max-streams` live
    streams; `Retry-After`). `busy` (503, the heavy-work queue is full; `Retry-After`). `shutting-down` (503, the server
    is stopping; retry on another replica or once it is back).

        Attributes:
            detail (str): What went wrong with this request, in a sentence a user can act on.
            status (int): HTTP status code.
            title (str): Short summary of the problem kind.
            type_ (str): URI identifying the problem kind.
            argument (None | str | Unset): The offending argument id.
            arguments (list[str] | None | Unset): Several offending argument ids (e.g. a cycle's members).
            column (int | None | Unset): The column on `line`, in characters counted from 1. Example: 5.
            field (None | str | Unset): The offending request field, as a path like `relations[3].to`.
            instance (None | str | Unset): This occurrence: the request id (the `X-Request-Id` response header), to find it
                in the
                server's log. Example: 0193a1f2-5c3d-7e4f-8a9b-0c1d2e3f4a5b.
            limit (None | ProblemLimit | Unset):
            line (int | None | Unset): Where in a text body the problem is (a `.bag` body): the line, counted from 1.
                Example: 3.
            relation (None | RelationDto | Unset):
    """

    detail: str
    status: int
    title: str
    type_: str
    argument: None | str | Unset = UNSET
    arguments: list[str] | None | Unset = UNSET
    column: int | None | Unset = UNSET
    field: None | str | Unset = UNSET
    instance: None | str | Unset = UNSET
    limit: None | ProblemLimit | Unset = UNSET
    line: int | None | Unset = UNSET
    relation: None | RelationDto | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)

    def to_dict(self) -> dict[str, Any]:
        from ..models.problem_limit import ProblemLimit  # noqa: PLC0415
        from ..models.relation_dto import RelationDto  # noqa: PLC0415

        detail = self.detail

        status = self.status

        title = self.title

        type_ = self.type_

        argument: None | str | Unset
        if isinstance(self.argument, Unset):
            argument = UNSET
        else:
            argument = self.argument

        arguments: list[str] | None | Unset
        if isinstance(self.arguments, Unset):
            arguments = UNSET
        elif isinstance(self.arguments, list):
            arguments = self.arguments

        else:
            arguments = self.arguments

        column: int | None | Unset
        if isinstance(self.column, Unset):
            column = UNSET
        else:
            column = self.column

        field: None | str | Unset
        if isinstance(self.field, Unset):
            field = UNSET
        else:
            field = self.field

        instance: None | str | Unset
        if isinstance(self.instance, Unset):
            instance = UNSET
        else:
            instance = self.instance

        limit: dict[str, Any] | None | Unset
        if isinstance(self.limit, Unset):
            limit = UNSET
        elif isinstance(self.limit, ProblemLimit):
            limit = self.limit.to_dict()
        else:
            limit = self.limit

        line: int | None | Unset
        if isinstance(self.line, Unset):
            line = UNSET
        else:
            line = self.line

        relation: dict[str, Any] | None | Unset
        if isinstance(self.relation, Unset):
            relation = UNSET
        elif isinstance(self.relation, RelationDto):
            relation = self.relation.to_dict()
        else:
            relation = self.relation

        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update(
            {
                "detail": detail,
                "status": status,
                "title": title,
                "type": type_,
            }
        )
        if argument is not UNSET:
            field_dict["argument"] = argument
        if arguments is not UNSET:
            field_dict["arguments"] = arguments
        if column is not UNSET:
            field_dict["column"] = column
        if field is not UNSET:
            field_dict["field"] = field
        if instance is not UNSET:
            field_dict["instance"] = instance
        if limit is not UNSET:
            field_dict["limit"] = limit
        if line is not UNSET:
            field_dict["line"] = line
        if relation is not UNSET:
            field_dict["relation"] = relation

        return field_dict

    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.problem_limit import ProblemLimit  # noqa: PLC0415
        from ..models.relation_dto import RelationDto  # noqa: PLC0415

        d = dict(src_dict)
        detail = d.pop("detail")

        status = d.pop("status")

        title = d.pop("title")

        type_ = d.pop("type")

        def _parse_argument(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        argument = _parse_argument(d.pop("argument", UNSET))

        def _parse_arguments(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                arguments_type_0 = cast(list[str], data)

                return arguments_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        arguments = _parse_arguments(d.pop("arguments", UNSET))

        def _parse_column(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        column = _parse_column(d.pop("column", UNSET))

        def _parse_field(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        field = _parse_field(d.pop("field", UNSET))

        def _parse_instance(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        instance = _parse_instance(d.pop("instance", UNSET))

        def _parse_limit(data: object) -> None | ProblemLimit | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                limit_type_0 = ProblemLimit.from_dict(data)

                return limit_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | ProblemLimit | Unset, data)

        limit = _parse_limit(d.pop("limit", UNSET))

        def _parse_line(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        line = _parse_line(d.pop("line", UNSET))

        def _parse_relation(data: object) -> None | RelationDto | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                relation_type_0 = RelationDto.from_dict(data)

                return relation_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | RelationDto | Unset, data)

        relation = _parse_relation(d.pop("relation", UNSET))

        problem = cls(
            detail=detail,
            status=status,
            title=title,
            type_=type_,
            argument=argument,
            arguments=arguments,
            column=column,
            field=field,
            instance=instance,
            limit=limit,
            line=line,
            relation=relation,
        )

        problem.additional_properties = d
        return problem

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
