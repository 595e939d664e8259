"""Hand-written helpers over the generated client (``mupqbaf_client``): follow the live streams as
typed events, follow an event's explanation link, and change a session safely (``If-Match``
retries, ``Idempotency-Key``). Kept apart from the generated package so that regenerating it
(``clients/generate-python.sh``) never overwrites this code.
"""

from __future__ import annotations

import json
import time
import uuid
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from http import HTTPStatus
from typing import Any, Generic, TypeVar
from urllib.parse import urlencode

import httpx
from mupqbaf_client import AuthenticatedClient
from mupqbaf_client.api.sessions import change_session, get_event_explanation, get_session
from mupqbaf_client.models import (
    ChangeExplanationView,
    ChangeSet,
    InteractionStreamEvent,
    Problem,
    SessionView,
    StreamEvent,
    WardErasure,
    WardEvent,
)

__all__ = [
    "ApiProblem",
    "Change",
    "Deleted",
    "Erased",
    "Frame",
    "change_once",
    "change_with_retry",
    "connect",
    "explanation",
    "follow_interaction",
    "follow_session",
    "follow_ward",
    "frames",
    "new_idempotency_key",
]

T = TypeVar("T")

#: Backoff before a reconnect: 1 s, doubling, at most 30 s (as the viewer does).
FIRST_BACKOFF = 1.0
MAX_BACKOFF = 30.0


class ApiProblem(Exception):
    """The server refused: its status and RFC 9457 problem document (when it sent one)."""

    def __init__(self, status: int, problem: Problem | None, text: str = "") -> None:
        detail = problem.detail if problem is not None else text
        super().__init__(f"{status}: {detail}")
        self.status = status
        self.problem = problem


def connect(
    base_url: str, key: str | None = None, timeout: float = 10.0, raise_on_unexpected_status: bool = False
) -> AuthenticatedClient:
    """A client for the generated calls and these helpers. With ``key`` every request carries
    ``Authorization: Bearer <key>``; without, none (a server without ``--api-keys`` needs none,
    and the generated calls of protected operations are typed for an ``AuthenticatedClient``)."""
    base = base_url.rstrip("/")
    client = AuthenticatedClient(
        base_url=base,
        token=key or "",
        timeout=httpx.Timeout(timeout),
        raise_on_unexpected_status=raise_on_unexpected_status,
    )
    if key is None:
        # The same client without the Authorization header: httpx refuses the "Bearer " an empty
        # token would make.
        client.set_httpx_client(httpx.Client(base_url=base, timeout=httpx.Timeout(timeout)))
    return client


# --- the event-stream format -------------------------------------------------------------------


@dataclass(frozen=True)
class Frame:
    """One Server-Sent Event: its type, its data (lines joined by newlines) and its id."""

    event: str
    data: str
    id: str | None


def frames(lines: Iterable[str]) -> Iterator[Frame]:
    """Parses event-stream lines (without their line ends) into frames (the WHATWG format):
    comments skipped, multi-line data joined, frames without data skipped."""
    data: list[str] = []
    event = ""
    event_id: str | None = None
    for line in lines:
        if line == "":
            if data:
                yield Frame(event or "message", "\n".join(data), event_id)
            data, event, event_id = [], "", None
            continue
        if line.startswith(":"):
            continue
        field, _, value = line.partition(":")
        if value.startswith(" "):
            value = value[1:]
        if field == "data":
            data.append(value)
        elif field == "event":
            event = value
        elif field == "id" and "\0" not in value:
            event_id = value


# --- typed events ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Change(Generic[T]):
    """A ``change`` event: one accepted change set (``data`` is the stream's event model)."""

    id: str | None
    data: T


@dataclass(frozen=True)
class Erased:
    """An ``erased`` event of the ward stream: a session was erased with its log."""

    id: str | None
    data: WardErasure


@dataclass(frozen=True)
class Deleted:
    """The followed session or interaction was erased: its stream ended for good."""

    id: str | None


def _follow(
    client: AuthenticatedClient,
    path: str,
    parse: Callable[[Mapping[str, Any]], T],
    last_event_id: str | None,
    max_reconnects: int | None,
    sleep: Callable[[float], None],
) -> Iterator[Change[T] | Erased | Deleted]:
    """The stream at ``path`` as typed events, reconnecting with ``Last-Event-ID`` and backoff
    after ``lagged``, ``shutdown`` or a dropped connection; ends after ``deleted``. A refusal (a
    4xx answer) raises ``ApiProblem``; a 503 (too many streams, shutting down) is retried."""
    http = client.get_httpx_client()
    backoff = FIRST_BACKOFF
    reconnects = 0
    last = last_event_id
    while True:
        headers = {"Accept": "text/event-stream"}
        if last is not None:
            headers["Last-Event-ID"] = last
        try:
            # No read timeout: a stream is quiet between events (comments every 15 s keep it open).
            with http.stream("GET", path, headers=headers, timeout=httpx.Timeout(10.0, read=None)) as res:
                if res.status_code != HTTPStatus.OK:
                    text = res.read().decode(errors="replace")
                    if res.status_code < 500:
                        raise ApiProblem(res.status_code, _problem(text), text)
                else:
                    backoff = FIRST_BACKOFF
                    for frame in frames(res.iter_lines()):
                        if frame.event == "change":
                            last = frame.id or last
                            yield Change(frame.id, parse(json.loads(frame.data)))
                        elif frame.event == "erased":
                            last = frame.id or last
                            yield Erased(frame.id, WardErasure.from_dict(json.loads(frame.data)))
                        elif frame.event == "deleted":
                            yield Deleted(frame.id)
                            return
                        elif frame.event in ("lagged", "shutdown"):
                            break
        except (httpx.TransportError, httpx.StreamError):
            pass  # the server went (restart, network): reconnect below
        reconnects += 1
        if max_reconnects is not None and reconnects > max_reconnects:
            return
        sleep(backoff)
        backoff = min(backoff * 2, MAX_BACKOFF)


def _problem(text: str) -> Problem | None:
    try:
        return Problem.from_dict(json.loads(text))
    except (ValueError, KeyError, TypeError):
        return None


def follow_session(
    client: AuthenticatedClient,
    session_id: str,
    after_version: int | None = None,
    max_reconnects: int | None = None,
    sleep: Callable[[float], None] = time.sleep,
) -> Iterator[Change[StreamEvent] | Erased | Deleted]:
    """The session's accepted changes after ``after_version`` (default: only new ones), until it
    is erased (``Deleted``)."""
    last = None if after_version is None else str(after_version)
    return _follow(client, f"/v1/sessions/{session_id}/stream", StreamEvent.from_dict, last, max_reconnects, sleep)


def follow_interaction(
    client: AuthenticatedClient,
    interaction_id: str,
    after_version: int | None = None,
    max_reconnects: int | None = None,
    sleep: Callable[[float], None] = time.sleep,
) -> Iterator[Change[InteractionStreamEvent] | Erased | Deleted]:
    """The interaction's accepted changes after ``after_version``, until it is erased."""
    last = None if after_version is None else str(after_version)
    path = f"/v1/interactions/{interaction_id}/stream"
    return _follow(client, path, InteractionStreamEvent.from_dict, last, max_reconnects, sleep)


def follow_ward(
    client: AuthenticatedClient,
    label: Sequence[str] = (),
    framework: str | None = None,
    status: str | None = None,
    selected: str | None = None,
    after_seq: int | None = None,
    max_reconnects: int | None = None,
    sleep: Callable[[float], None] = time.sleep,
) -> Iterator[Change[WardEvent] | Erased | Deleted]:
    """Every matching session's changes (``Change``) and erasures (``Erased``), in the log's
    order; ``label`` items are ``key=value`` and must all match."""
    query: list[tuple[str, str]] = [("label", v) for v in label]
    for name, value in (("framework", framework), ("status", status), ("selected", selected)):
        if value is not None:
            query.append((name, value))
    if after_seq is not None:
        query.append(("after_seq", str(after_seq)))
    path = "/v1/stream" + ("?" + urlencode(query) if query else "")
    return _follow(client, path, WardEvent.from_dict, None, max_reconnects, sleep)


# --- links and safe changes --------------------------------------------------------------------


def explanation(
    client: AuthenticatedClient, event: StreamEvent | WardEvent | InteractionStreamEvent | str
) -> ChangeExplanationView:
    """Follows an event's ``explanation`` link (``/v1/sessions/{id}/events/{version}/explanation``)
    with the generated typed call."""
    link = event if isinstance(event, str) else getattr(event, "explanation", None)
    if not isinstance(link, str):
        raise ValueError("this event has no explanation link (its decision did not change)")
    parts = link.strip("/").split("/")
    if len(parts) != 6 or parts[:2] != ["v1", "sessions"] or parts[3] != "events" or parts[5] != "explanation":
        raise ValueError(f"not an explanation link: {link!r}")
    res = get_event_explanation.sync_detailed(uuid.UUID(parts[2]), int(parts[4]), client=client)
    if isinstance(res.parsed, ChangeExplanationView):
        return res.parsed
    raise ApiProblem(res.status_code, res.parsed if isinstance(res.parsed, Problem) else None)


def _etag(headers: Mapping[str, str]) -> str:
    tag = headers.get("etag")
    if tag is None:
        raise ApiProblem(0, None, "the answer has no ETag")
    return tag


def change_with_retry(
    client: AuthenticatedClient,
    session_id: str,
    make_change: Callable[[SessionView], ChangeSet],
    attempts: int = 8,
) -> SessionView:
    """Reads the session, sends ``make_change(view)`` with ``If-Match`` on the version read, and on
    412 (someone else changed it meanwhile) reads it again and asks ``make_change`` anew."""
    sid = uuid.UUID(session_id)
    for _ in range(attempts):
        read = get_session.sync_detailed(sid, client=client)
        if not isinstance(read.parsed, SessionView):
            raise ApiProblem(read.status_code, read.parsed if isinstance(read.parsed, Problem) else None)
        res = change_session.sync_detailed(
            sid, client=client, body=make_change(read.parsed), if_match=_etag(read.headers)
        )
        if isinstance(res.parsed, SessionView):
            return res.parsed
        if res.status_code != HTTPStatus.PRECONDITION_FAILED:
            raise ApiProblem(res.status_code, res.parsed if isinstance(res.parsed, Problem) else None)
    raise ApiProblem(HTTPStatus.PRECONDITION_FAILED, None, f"still 412 after {attempts} attempts")


def new_idempotency_key() -> str:
    """A fresh ``Idempotency-Key``: one per intended change, reused for its retries."""
    return str(uuid.uuid4())


def change_once(
    client: AuthenticatedClient,
    session_id: str,
    change: ChangeSet,
    key: str | None = None,
    attempts: int = 4,
    sleep: Callable[[float], None] = time.sleep,
) -> tuple[SessionView, bool]:
    """Sends ``change`` under one ``Idempotency-Key`` and retries a lost answer (a dropped
    connection, 503, or 409 while the first attempt is still running) with the same key: the
    server applies it once and answers every retry with that outcome. Returns the view and whether
    the answer was a replay (``Idempotent-Replayed: true``)."""
    key = key or new_idempotency_key()
    sid = uuid.UUID(session_id)
    backoff = FIRST_BACKOFF
    last: ApiProblem | None = None
    for _ in range(attempts):
        try:
            res = change_session.sync_detailed(sid, client=client, body=change, idempotency_key=key)
        except httpx.TransportError as error:
            last = ApiProblem(0, None, f"no answer: {error!r}")
        else:
            if isinstance(res.parsed, SessionView):
                return res.parsed, res.headers.get("idempotent-replayed") == "true"
            last = ApiProblem(res.status_code, res.parsed if isinstance(res.parsed, Problem) else None)
            in_flight = (
                res.status_code == HTTPStatus.CONFLICT
                and last.problem is not None
                and (last.problem.type_.endswith("/idempotency-key-in-flight"))
            )
            if res.status_code != HTTPStatus.SERVICE_UNAVAILABLE and not in_flight:
                raise last
        sleep(backoff)
        backoff = min(backoff * 2, MAX_BACKOFF)
    assert last is not None
    raise last
