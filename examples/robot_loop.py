#!/usr/bin/env python3
"""A robot controller's loop against mupqbaf, written with the generated client (clients/python/).

The paper's first example: the caregiver wants the frailty test repeated (`r`), the care recipient
does not (`not_r`); the caregiver's arguments CG4, CG5 and the care recipient's CR3 are active. The
robot then observes a lost balance (T3; the risk of falling T1 follows it) and grows more confident
about it (a base-score change). Meanwhile a second client (the caregiver's tablet) changes the same
session, so the robot's conditional write (`If-Match`) is refused with 412 and retried after
re-reading the session. The robot polls the decision with `If-None-Match` (304 while nothing
changed), says the summary sentence of the explained decision, and the tablet finally sends the
session's `preferences` back unchanged in a change set.

Every step checks what the service answers; the first mismatch prints FAIL and exits with status 1
(2 when the server cannot be reached). About 15 requests.

    pip install ./clients/python ./clients/python-follow
    python3 examples/robot_loop.py --base-url http://127.0.0.1:8080
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, TypeVar, cast

import httpx
from mupqbaf_client import AuthenticatedClient

# The endpoint modules are named after the document's operation ids.
from mupqbaf_client.api.sessions import change_session, create_session, get_decision, get_session, list_events
from mupqbaf_client.models import ChangeSet, CreateSession, DecisionView, EventList, Explanation, Problem, SessionView
from mupqbaf_client.types import Response
from mupqbaf_follow import connect

ROBOT = "robot-1"
TABLET = "tablet"
T = TypeVar("T")
MAX_ATTEMPTS = 3  # a conditional change is tried at most this often (412 means: someone else was first)


class Failed(Exception):
    """What the service answered differs from what the example expects."""


def check(condition: bool, message: str) -> None:
    if not condition:
        raise Failed(message)


def problem_text(response: Response[Any]) -> str:
    if isinstance(response.parsed, Problem):
        return f"{response.status_code.value} {response.parsed.title}: {response.parsed.detail}"
    return f"{response.status_code.value}: {response.content[:300]!r}"


def expect(response: Response[Any], status: int, kind: type[T], what: str) -> T:
    """The parsed body of `response`, which must have `status` and parse as `kind`."""
    check(response.status_code == status, f"{what}: expected HTTP {status}, got {problem_text(response)}")
    check(isinstance(response.parsed, kind), f"{what}: expected a {kind.__name__}, got {response.parsed!r}")
    return cast(T, response.parsed)


def etag_of(response: Response[Any]) -> str:
    etag = response.headers.get("etag")
    if etag is None or not (len(etag) > 2 and etag.startswith('"') and etag.endswith('"')):
        raise Failed(f"no quoted ETag in the {response.status_code.value} response: {etag!r}")
    return str(etag)


def strengths(view: SessionView | DecisionView) -> dict[str, float]:
    return dict(view.decision.strengths.additional_properties)


def report(client: AuthenticatedClient, session: SessionView, etag: str, change: ChangeSet, what: str) -> tuple[SessionView, str]:
    """Sends one observation as a conditional change to `session`, held at `etag`; on 412 re-reads the
    session and tries again. Returns the new session view and its ETag."""
    session_id = session.id
    for attempt in range(1, MAX_ATTEMPTS + 1):
        response = change_session.sync_detailed(session_id, client=client, body=change, if_match=etag)
        if response.status_code == 412:
            print(f"  {what}: 412 with If-Match {etag} (attempt {attempt}), re-reading the session")
            current = get_session.sync_detailed(session_id, client=client)
            view = expect(current, 200, SessionView, "re-read after 412")
            etag = etag_of(current)
            # A real controller would check here that its observation still applies to `view`.
            print(f"  session is at version {view.version} ({etag}), changed by someone else; retrying")
            continue
        view = expect(response, 200, SessionView, what)
        return view, etag_of(response)
    raise Failed(f"{what}: still 412 after {MAX_ATTEMPTS} attempts")


def run(base_url: str) -> None:
    # The contract declares the bearer key (optional on a server without --api-keys), so the calls
    # take an AuthenticatedClient; `connect` makes one that sends no key.
    with connect(base_url, key=None, raise_on_unexpected_status=True) as client:
        # 1. Start the interaction: the paper's first example.
        body = CreateSession.from_dict(
            {
                "framework": "frailty-repeat",
                "active": ["CG4", "CG5", "CR3"],
                "preferences": {
                    "caregiver": {"r": "+", "not_r": "-"},
                    "care_recipient": {"r": "-", "not_r": "+"},
                },
                "actor": ROBOT,
            }
        )
        created = create_session.sync_detailed(client=client, body=body)
        session = expect(created, 201, SessionView, "create session")
        etag = etag_of(created)
        sid = session.id
        print(f"session {sid}: version {session.version}, decision {session.decision.selected}, {strengths(session)}")
        check(session.version == 1 and etag == '"1"', f"a new session is version 1, got {session.version} ({etag})")
        check(session.decision.selected == "r", f"version 1 selects r, got {session.decision.selected}")
        check(abs(strengths(session)["r"] - 0.6) < 1e-9, f"sigma(r) = 0.6 at version 1, got {strengths(session)}")

        # 2. The caregiver's tablet changes the session before the robot writes (the robot still holds "1").
        #    Neutral for the decision: it restates CG4's base score.
        tablet = ChangeSet.from_dict({"base_scores": {"CG4": 0.5}, "actor": TABLET})
        by_tablet = change_session.sync_detailed(sid, client=client, body=tablet, if_match='"1"')
        expect(by_tablet, 200, SessionView, "tablet change")
        print(f"tablet changed the session: now {etag_of(by_tablet)}")

        # 3. The robot observes a lost balance (T3); it still holds ETag "1", so the first try gets a 412.
        session, etag = report(client, session, etag, ChangeSet(activate=["T3"], actor=ROBOT), "observation T3")
        print(f"after T3: version {session.version}, active {session.active}, decision {session.decision.selected}")
        check(etag == '"3"' and session.version == 3, f"expected version 3 after the retry, got {session.version}")
        check("T1" in session.active and "T3" in session.active, f"T1 follows T3, active: {session.active}")
        check(session.decision.selected == "not_r", f"after T3 the decision is not_r, got {session.decision.selected}")
        after_t3 = strengths(session)

        # 4. The robot is surer of the balance loss: a base-score change, made conditionally.
        change = ChangeSet.from_dict({"base_scores": {"T3": 0.9}, "actor": ROBOT})
        session, etag = report(client, session, etag, change, "base score T3")
        print(f"T3 at 0.9: version {session.version}, decision {session.decision.selected}, {strengths(session)}")
        check(session.base_scores["T3"] == 0.9, f"T3's base score is 0.9, got {session.base_scores['T3']}")
        check(session.decision.selected == "not_r", f"still not_r, got {session.decision.selected}")
        check(strengths(session)["not_r"] > after_t3["not_r"], "a surer T3 strengthens not_r")

        # 5. Poll the decision: 304 while the version the robot holds is current, 200 for an old one.
        polled = get_decision.sync_detailed(sid, client=client, if_none_match=etag)
        check(polled.status_code == 304, f"poll with the current ETag {etag} is 304, got {problem_text(polled)}")
        check(polled.content == b"", "a 304 has no body")
        polled = get_decision.sync_detailed(sid, client=client, if_none_match='"3"')
        decision = expect(polled, 200, DecisionView, "poll with an old ETag")
        check(etag_of(polled) == etag, f"the decision's ETag is the session's {etag}, got {etag_of(polled)}")
        check(decision.decision.selected == "not_r", f"polled decision is not_r, got {decision.decision.selected}")
        unchanged = get_session.sync_detailed(sid, client=client, if_none_match=etag)
        check(unchanged.status_code == 304, f"session GET with the current ETag is 304, got {unchanged.status_code}")
        print(f'polls: 304 at {etag}, 200 for "3"')

        # 6. Say why: the explained decision's summary sentence.
        explained = expect(get_decision.sync_detailed(sid, client=client, explain=True), 200, DecisionView, "explained")
        explanation = explained.explanation
        if not isinstance(explanation, Explanation):
            raise Failed(f"explain=true returns an explanation, got {explanation!r}")
        summary = explanation.summary
        print(f"robot says: {summary}")
        check("Do not repeat the test" in summary, f"the summary names the chosen option: {summary}")

        # 7. The tablet sends the session's preferences back as they are: a change set made from the
        #    session view's own `preferences` object, with no conversion.
        current = get_session.sync_detailed(sid, client=client)
        session = expect(current, 200, SessionView, "read before the round trip")
        before = session.preferences.to_dict()
        try:
            change = ChangeSet(preferences=session.preferences, actor=TABLET)
            response = change_session.sync_detailed(sid, client=client, body=change, if_match=etag_of(current))
        except TypeError as error:
            raise Failed(
                f"the session's preferences ({type(session.preferences).__name__}) cannot be sent back in a"
                f" change set: TypeError: {error}"
            ) from error
        session = expect(response, 200, SessionView, "preferences round trip")
        check(session.preferences.to_dict() == before, f"preferences unchanged: {before} -> {session.preferences}")
        check(session.decision.selected == "not_r", f"the same preferences keep not_r, got {session.decision.selected}")
        print(f"preferences round trip: version {session.version}, {session.preferences.to_dict()}")

        # 8. The audit trail: one event per accepted change set, with its actor.
        log = expect(list_events.sync_detailed(sid, client=client), 200, EventList, "events")
        actors = [(event.version, event.actor) for event in log.items]
        print(f"events: {actors}")
        check([v for v, _ in actors] == list(range(1, session.version + 1)), f"one event per version: {actors}")
        check([a for _, a in actors] == [ROBOT, TABLET, ROBOT, ROBOT, TABLET], f"actors as sent: {actors}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--base-url", default="http://127.0.0.1:8080", help="the service (default: %(default)s)")
    args = parser.parse_args()
    try:
        run(args.base_url.rstrip("/"))
    except Failed as failure:
        print(f"FAIL: {failure}", file=sys.stderr)
        return 1
    except httpx.TransportError as error:
        print(f"FAIL: cannot talk to {args.base_url}: {error!r}", file=sys.stderr)
        return 2
    print("robot loop: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
