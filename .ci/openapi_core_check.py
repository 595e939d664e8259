"""Validates recorded HTTP exchanges against openapi/openapi.json with openapi-core (issue 23).

The integration tests' harness (tests/support/server.rs, `MUPQBAF_HTTP_RECORD`) appends one JSON
line per exchange: request method, URL, headers and body; response status, headers and body. Each
response is validated here as openapi-core validates a server's answer: the operation found by
path and method, the status documented, the response headers the document declares (required ones
present, values as their schemas say), the content type and the body. This is a second validator
beside the Rust one in tests/support/openapi.rs, which does not look at headers; that one is the
closed-world check (undeclared members fail), which openapi-core's "forbid" policy cannot be,
since it rejects the members an `allOf` part leaves to the other parts.

Not validated, as the Rust check does: paths no template matches and methods a path does not
document (the server's 404/405 problem documents, outside every operation) and CORS preflights;
a live stream's body (it never ends; its status, headers and media type are validated).

Usage: openapi_core_check.py OPENAPI_JSON RECORDED_JSONL
Prints the failures grouped by operation, status and message (with one example each) and exits 1
when there is any.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from urllib.parse import parse_qsl, urlsplit

from openapi_core import Config, OpenAPI
from openapi_core.templating.paths.exceptions import (
    OperationNotFound,
    PathNotFound,
    PathsNotFound,
)
from openapi_core.testing import MockRequest, MockResponse


def json_body(value: bytes, **_parameters: str) -> object:
    return json.loads(value)


def text_body(value: bytes, **parameters: str) -> str:
    return value.decode(parameters.get("charset", "utf-8"))


# openapi-core reads application/json (and a few others) only; these are the document's other
# media types, read as what they are: problem documents are JSON, pictures and streams text.
MEDIA_TYPES = {
    "application/problem+json": json_body,
    "image/svg+xml": text_body,
    "text/vnd.graphviz": text_body,
    "text/event-stream": text_body,
}


def check(cond: bool, message: str) -> None:
    if not cond:
        raise SystemExit(f"openapi-core: {message}")


def pairs_to_dict(pairs: list[list[str]]) -> dict[str, str]:
    """Headers as one value per name (repeated headers joined, as HTTP allows)."""
    out: dict[str, str] = {}
    for name, value in pairs:
        out[name] = f"{out[name]}, {value}" if name in out else value
    return out


def main() -> int:
    spec_path, records_path = sys.argv[1], sys.argv[2]
    with open(spec_path, encoding="utf-8") as f:
        openapi = OpenAPI.from_dict(
            json.load(f), config=Config(extra_media_type_deserializers=MEDIA_TYPES)
        )
    failures: dict[tuple[str, int, str], list[str]] = defaultdict(list)
    checked = skipped = 0
    with open(records_path, encoding="utf-8") as f:
        for line in f:
            x = json.loads(line)
            url = urlsplit(x["url"])
            method = x["method"]
            req_headers = pairs_to_dict(x["request_headers"])
            if method == "OPTIONS" or url.path.startswith(("/docs", "/ui")) or url.path == "/":
                skipped += 1
                continue
            req = MockRequest(
                f"{url.scheme}://{url.netloc}",
                method,
                url.path,
                args=parse_qsl(url.query, keep_blank_values=True),  # type: ignore[arg-type]
                headers=req_headers,
                data=(x["request_body"] or "").encode(),
                content_type=req_headers.get("content-type", ""),
            )
            headers = pairs_to_dict(x["headers"])
            resp = MockResponse(
                x["body"].encode(),
                status_code=x["status"],
                headers=headers,
                content_type=headers.get("content-type", ""),
            )
            try:
                # A live stream's body was not read: it is recorded as the comment line that
                # stands for it, so its status, headers and media type are what is checked.
                openapi.validate_response(req, resp)
                checked += 1
            except (PathNotFound, PathsNotFound, OperationNotFound):
                # The server's own 404/405 problem documents; the Rust check covers them.
                check(x["status"] in (404, 405), f"{method} {url.path} -> {x['status']} belongs to no operation")
                skipped += 1
            except Exception as e:  # every other error is a mismatch to report
                cause = e.__cause__ or e
                detail = str(cause).splitlines()[0][:300]
                key = (f"{method} {url.path}", x["status"], f"{type(e).__name__}: {detail}")
                failures[key].append(x["body"][:300])
    total = sum(len(v) for v in failures.values())
    print(f"openapi-core: {checked} responses conform, {total} do not, {skipped} outside the document")
    for (op, status, message), bodies in sorted(failures.items()):
        print(f"- {op} -> {status} ({len(bodies)}x): {message}\n    body: {bodies[0]}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
