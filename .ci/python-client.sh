#!/usr/bin/env bash
# CI for the OpenAPI document and the Python client (issue 9), in stages:
#   setup      Python 3.11+ with venv (apt only when missing) and the pinned tools of
#              clients/python-requirements.txt in a venv outside the clone,
#              ${XDG_CACHE_HOME:-$HOME/.cache}/mupqbaf-ci/venv (see .ci/python-env.sh)
#   validate   openapi-spec-validator openapi/openapi.json
#   generate   regenerates the client from openapi/openapi.json into a temporary directory and fails,
#              showing the diff, when it differs from the committed clients/python/
#   build      cargo test --no-run: the binary as the tests build it (CARGO_TARGET_DIR is honoured)
#   robot      starts the server on a free loopback port with a temporary SQLite database, installs
#              the committed client and its hand-written follow layer into the venv
#              (pip install ./clients/python ./clients/python-follow) and runs
#              examples/robot_loop.py and clients/python-follow/test_follow.py (streams followed as
#              typed events, explanation links, If-Match retry, Idempotency-Key) against it; the
#              server is stopped on exit
#   typecheck  mypy --strict on examples/robot_loop.py and the follow layer with its test, against
#              the installed client (mypy installed into the venv only when missing)
# Prints how long each stage took; exits non-zero on the first failure.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"

WORK=$(mktemp -d)
SERVER_PID=
cleanup() {
  if [ -n "$SERVER_PID" ] && kill -0 "$SERVER_PID" 2>/dev/null; then
    kill -TERM "$SERVER_PID" 2>/dev/null || true
    for _ in $(seq 1 50); do kill -0 "$SERVER_PID" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$SERVER_PID" 2>/dev/null || true
    wait "$SERVER_PID" 2>/dev/null || true
  fi
  rm -rf "$WORK"
}
trap cleanup EXIT

TIMES=()
now_ms() { echo $(($(date +%s%N) / 1000000)); }
stage_start() { STAGE=$1; T0=$(now_ms); echo "== python-client: $STAGE"; }
stage_end() {
  local ms=$(($(now_ms) - T0))
  TIMES+=("$(printf '%-10s %d.%ds' "$STAGE" $((ms / 1000)) $((ms % 1000 / 100)))")
  echo "== python-client: $STAGE ok (${TIMES[-1]##* })"
}
fail() {
  echo "python-client: FAIL in stage $STAGE: $*" >&2
  [ ${#TIMES[@]} -eq 0 ] || printf '  %s\n' "${TIMES[@]}" >&2
  exit 1
}

stage_start setup
# shellcheck source-path=SCRIPTDIR
. "$ROOT/.ci/python-env.sh"
stage_end

stage_start validate
openapi-spec-validator --validation-errors all openapi/openapi.json ||
  fail "openapi/openapi.json is not a valid OpenAPI document"
stage_end

stage_start generate
clients/generate-python.sh "$WORK/python" >/dev/null || fail "the client could not be generated"
# What the generated .gitignore ignores, and caches that installing or running the client leaves.
if ! diff -ruN -x __pycache__ -x .ruff_cache -x '*.egg-info' -x build -x dist -x .venv \
  clients/python "$WORK/python" >"$WORK/client.diff"; then
  head -n 400 "$WORK/client.diff"
  lines=$(wc -l <"$WORK/client.diff")
  [ "$lines" -le 400 ] || echo "... ($lines diff lines in all)"
  fail "clients/python/ is not what openapi/openapi.json generates: run clients/generate-python.sh and commit the result"
fi
stage_end

stage_start build
# The binary as `cargo test` builds it (dev-dependency features unified), so after the tests
# this is a no-op rather than a second build of the dependencies.
cargo test --quiet --no-run || fail "cargo test --no-run"
target_dir=$(cargo metadata --format-version 1 --no-deps |
  "$PY" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
BIN="$target_dir/debug/mupqbaf"
[ -x "$BIN" ] || fail "no server binary at $BIN"
stage_end

stage_start robot
"$BIN" serve --listen 127.0.0.1:0 --port-file "$WORK/addr" --database "$WORK/mupqbaf.db" \
  >"$WORK/server.log" 2>&1 &
SERVER_PID=$!
# The committed client, as a user installs it (its build backend is in the venv already), while the
# server starts.
"$PY" -m pip uninstall -q -y mupqbaf-client mupqbaf-follow >/dev/null 2>&1 || true
"$PY" -m pip install -q --disable-pip-version-check --no-build-isolation ./clients/python ./clients/python-follow ||
  fail "pip install ./clients/python ./clients/python-follow"
for _ in $(seq 1 100); do
  [ -s "$WORK/addr" ] && break
  kill -0 "$SERVER_PID" 2>/dev/null || { cat "$WORK/server.log" >&2; fail "the server exited during start-up"; }
  sleep 0.1
done
[ -s "$WORK/addr" ] || { cat "$WORK/server.log" >&2; fail "the server did not start within 10 s"; }
ADDR=$(cat "$WORK/addr")
if ! "$PY" examples/robot_loop.py --base-url "http://$ADDR"; then
  echo "--- server log ---" >&2
  cat "$WORK/server.log" >&2
  fail "examples/robot_loop.py against http://$ADDR"
fi
if ! "$PY" clients/python-follow/test_follow.py --base-url "http://$ADDR"; then
  echo "--- server log ---" >&2
  cat "$WORK/server.log" >&2
  fail "clients/python-follow/test_follow.py against http://$ADDR"
fi
stage_end

stage_start typecheck
command -v mypy >/dev/null 2>&1 || "$PY" -m pip install -q --disable-pip-version-check "$(grep '^mypy==' clients/python-requirements.txt)" ||
  fail "pip install mypy"
mypy --strict --cache-dir "$(dirname "$MUPQBAF_VENV")/mypy-cache" examples/robot_loop.py \
  clients/python-follow/mupqbaf_follow clients/python-follow/test_follow.py ||
  fail "examples/robot_loop.py or clients/python-follow do not type-check against the generated client"
stage_end

echo "python-client: all stages passed"
printf '  %s\n' "${TIMES[@]}"
