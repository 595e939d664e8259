#!/usr/bin/env python3
"""The follow helpers (mupqbaf_follow) against a real server, run by .ci/python-client.sh:

    python3 clients/python-follow/test_follow.py --base-url http://127.0.0.1:8080

Each check prints `ok NAME` or FAIL with what it saw (exit 1).
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from typing import Any, TypeVar

import httpx
from mupqbaf_client import AuthenticatedClient
from mupqbaf_client.api.interactions import change_interaction, create_interaction
from mupqbaf_client.api.sessions import change_session, create_session, delete_session
from mupqbaf_client.models import (
    ChangeSet,
    CreateInteraction,
    InteractionChange,
    InteractionStreamEvent,
    InteractionView,
    SessionView,
    StreamEvent,
    WardEvent,
)
from mupqbaf_follow import (
    ApiProblem,
    Change,
    Deleted,
    Erased,
    change_once,
    change_with_retry,
    connect,
    explanation,
    follow_interaction,
    follow_session,
    follow_ward,
    frames,
)

T = TypeVar("T")
PREFERENCES = {"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}


class Failed(Exception):
    pass


def check(cond: bool, message: str) -> None:
    if not cond:
        raise Failed(message)


def session(client: AuthenticatedClient, labels: dict[str, str] | None = None) -> SessionView:
    body: dict[str, Any] = {"framework": "frailty-repeat", "active": ["CG4", "CG5", "CR3"], "preferences": PREFERENCES}
    if labels:
        body["labels"] = labels
    from mupqbaf_client.models import CreateSession

    res = create_session.sync_detailed(client=client, body=CreateSession.from_dict(body))
    check(isinstance(res.parsed, SessionView), f"create: {res.status_code} {res.content!r}")
    assert isinstance(res.parsed, SessionView)
    return res.parsed


def patch(client: AuthenticatedClient, sid: str, change: dict[str, Any]) -> SessionView:
    res = change_session.sync_detailed(uuid.UUID(sid), client=client, body=ChangeSet.from_dict(change))
    check(isinstance(res.parsed, SessionView), f"patch: {res.status_code} {res.content!r}")
    assert isinstance(res.parsed, SessionView)
    return res.parsed


def later(seconds: float, action: Callable[[], object]) -> threading.Thread:
    """Runs `action` on a thread after `seconds`, while the caller reads a stream."""

    def run() -> None:
        time.sleep(seconds)
        action()

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t


def first(events: Iterator[T], pred: Callable[[T], bool], within: float, what: str) -> T:
    deadline = time.monotonic() + within
    for e in events:
        if pred(e):
            return e
        check(time.monotonic() < deadline, f"{what}: not within {within} s")
    raise Failed(f"{what}: the stream ended")


def test_frames() -> None:
    lines = [": heartbeat", "id: 3", "event: change", 'data: {"a":', "data: 1}", "", "event: none", "", "data:x", ""]
    got = list(frames(lines))
    check([(f.event, f.data, f.id) for f in got] == [("change", '{"a":\n1}', "3"), ("message", "x", None)], f"{got}")


def test_session(client: AuthenticatedClient) -> None:
    s = session(client)
    sid = str(s.id)
    # A change made while following arrives as a typed event; its explanation link is followed.
    later(0.3, lambda: patch(client, sid, {"activate": ["T3"], "actor": "follow-test"}))
    stream = follow_session(client, sid, max_reconnects=0)
    e = first(stream, lambda e: isinstance(e, Change), 10, "the session's change")
    assert isinstance(e, Change) and isinstance(e.data, StreamEvent)
    check(e.data.version == 2 and e.id == "2", f"version {e.data.version}, id {e.id}")
    check(e.data.decision.selected == "not_r", f"decision {e.data.decision.selected}")
    why = explanation(client, e.data)
    check(why.sentence.startswith("The robot changed its mind"), why.sentence)
    # Resuming after version 1 (Last-Event-ID) replays version 2 from the log.
    again = first(follow_session(client, sid, after_version=1, max_reconnects=0), lambda e: True, 10, "resume")
    check(isinstance(again, Change) and again.id == "2", f"resumed with {again}")
    # Erasing it ends the stream with Deleted.
    later(0.3, lambda: delete_session.sync_detailed(uuid.UUID(sid), client=client))
    end = first(follow_session(client, sid, max_reconnects=0), lambda e: isinstance(e, Deleted), 10, "deleted")
    check(isinstance(end, Deleted), f"{end}")


def test_ward(client: AuthenticatedClient) -> None:
    room = "follow-" + uuid.uuid4().hex[:8]
    s = session(client, {"room": room})
    sid = str(s.id)
    later(0.3, lambda: patch(client, sid, {"activate": ["T3"]}))
    ward = follow_ward(client, label=[f"room={room}"], max_reconnects=0)
    e = first(ward, lambda e: isinstance(e, Change), 10, "the ward's change")
    assert isinstance(e, Change) and isinstance(e.data, WardEvent)
    check(e.data.session_id == sid and e.data.version == 2, f"{e.data.session_id} v{e.data.version}")
    check(e.id == str(e.data.seq), f"id {e.id} is not seq {e.data.seq}")
    # An erasure is a typed Erased event (the generated WardEvent cannot read it: no `actor`).
    later(0.3, lambda: delete_session.sync_detailed(uuid.UUID(sid), client=client))
    gone = first(ward, lambda e: isinstance(e, Erased) and e.data.session_id == sid, 10, "the ward's erasure")
    assert isinstance(gone, Erased)
    check(gone.data.framework == "frailty-repeat", f"{gone.data}")


def test_interaction(client: AuthenticatedClient) -> None:
    body = CreateInteraction.from_dict(
        {
            "active": ["CG4", "CG5", "CR3"],
            "features": {"repeat": {"framework": "frailty-repeat", "preferences": PREFERENCES}},
            "labels": {"room": "follow-" + uuid.uuid4().hex[:8]},
        }
    )
    res = create_interaction.sync_detailed(client=client, body=body)
    check(isinstance(res.parsed, InteractionView), f"create interaction: {res.status_code} {res.content!r}")
    assert isinstance(res.parsed, InteractionView)
    iid = res.parsed.id
    change = InteractionChange.from_dict({"activate": ["T3"]})
    later(0.3, lambda: change_interaction.sync_detailed(uuid.UUID(str(iid)), client=client, body=change))
    e = first(
        follow_interaction(client, str(iid), max_reconnects=0), lambda e: isinstance(e, Change), 10, "interaction"
    )
    assert isinstance(e, Change)
    check(isinstance(e.data, InteractionStreamEvent) and e.data.version == 2, f"{e.data}")


def test_if_match_retry(client: AuthenticatedClient) -> None:
    s = session(client)
    sid = str(s.id)
    calls: list[int] = []

    def make(view: SessionView) -> ChangeSet:
        calls.append(view.version)
        if len(calls) == 1:
            # Someone else changes the session between the read and the write: a 412, then a retry.
            patch(client, sid, {"base_scores": {"CG4": 0.6}, "actor": "tablet"})
        return ChangeSet.from_dict({"activate": ["T3"], "actor": "robot"})

    view = change_with_retry(client, sid, make)
    check(calls == [1, 2], f"make_change saw versions {calls}")
    check(view.version == 3, f"version {view.version}")


def test_idempotency(client: AuthenticatedClient) -> None:
    s = session(client)
    sid = str(s.id)
    change = ChangeSet.from_dict({"activate": ["T3"], "actor": "robot"})
    key = "follow-" + uuid.uuid4().hex
    first_view, replayed = change_once(client, sid, change, key=key)
    again, replayed_again = change_once(client, sid, change, key=key)
    check(not replayed and replayed_again, f"replayed: {replayed}, {replayed_again}")
    check(first_view.version == again.version == 2, f"versions {first_view.version}, {again.version}")
    # A refusal is raised as ApiProblem with the problem document.
    try:
        change_once(client, str(uuid.uuid4()), change)
    except ApiProblem as p:
        check(p.status == 404 and p.problem is not None, f"{p.status} {p.problem}")
    else:
        raise Failed("a change of an unknown session was not refused")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--base-url", required=True)
    parser.add_argument("--key", default=None, help="an API key, for a server with --api-keys")
    args = parser.parse_args()
    client = connect(args.base_url, key=args.key)
    tests: list[tuple[str, Callable[[], None]]] = [
        ("frames", test_frames),
        ("session", lambda: test_session(client)),
        ("ward", lambda: test_ward(client)),
        ("interaction", lambda: test_interaction(client)),
        ("if-match retry", lambda: test_if_match_retry(client)),
        ("idempotency", lambda: test_idempotency(client)),
    ]
    try:
        for name, test in tests:
            t0 = time.monotonic()
            test()
            print(f"follow: ok   {name} ({time.monotonic() - t0:.1f} s)", flush=True)
    except (Failed, ApiProblem) as e:
        print(f"follow: FAIL {e}", file=sys.stderr)
        return 1
    except httpx.TransportError as e:
        print(f"follow: FAIL cannot talk to {args.base_url}: {e!r}", file=sys.stderr)
        return 2
    print(f"follow: {len(tests)} passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
