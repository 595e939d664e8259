#!/usr/bin/env bash
# Fuzzing the served OpenAPI document with Schemathesis (issue 10, item 8), in stages:
#   setup   Python 3 with venv (python3-venv via apt only when missing) and schemathesis==$ST_VERSION
#           from PyPI in its own venv outside the clone, ${XDG_CACHE_HOME:-$HOME/.cache}/mupqbaf-ci/schemathesis
#           (installed only when missing or at another version)
#   build   cargo test --no-run: the debug binary as the tests build it (CARGO_TARGET_DIR is honoured)
#   server  starts it on a free loopback port (127.0.0.1:0, --port-file) with a temporary database
#   fuzz    schemathesis run http://ADDR/openapi.json with every check (--checks all) and every phase
#           (examples, coverage, fuzzing, stateful), bounded by --max-examples and a hard timeout
# Fails on any failed check: a 5xx, a response that does not match the document (status, content
# type, headers, body schema), a schema-violating request accepted, ... See the configuration below
# for the one check whose expectations are adjusted, and why. Prints how long each stage took.
#
# Knobs (environment): MUPQBAF_ST_MAX_EXAMPLES (default 100 per operation and phase), MUPQBAF_ST_SEED
# (default 1; the run is reproducible for a seed), MUPQBAF_ST_TIMEOUT (hard bound of the fuzz stage
# in seconds, default 300), MUPQBAF_ST_REPORT_DIR (keep the JUnit and NDJSON reports there),
# MUPQBAF_ST_STRICT=1 (positive_data_acceptance at Schemathesis's defaults: lists the schema-valid
# requests answered 422, i.e. rules the document could state but does not; informational).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"

ST_VERSION=4.32.5
ST_VENV=${XDG_CACHE_HOME:-$HOME/.cache}/mupqbaf-ci/schemathesis
MAX_EXAMPLES=${MUPQBAF_ST_MAX_EXAMPLES:-100}
SEED=${MUPQBAF_ST_SEED:-1}
ST_TIMEOUT=${MUPQBAF_ST_TIMEOUT:-300}

WORK=$(mktemp -d)
REPORT_DIR=${MUPQBAF_ST_REPORT_DIR:-$WORK/report}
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
stage_start() { STAGE=$1; T0=$(now_ms); echo "== schemathesis: $STAGE"; }
stage_end() {
  local ms=$(($(now_ms) - T0))
  TIMES+=("$(printf '%-7s %d.%ds' "$STAGE" $((ms / 1000)) $((ms % 1000 / 100)))")
  echo "== schemathesis: $STAGE ok (${TIMES[-1]##* })"
}
fail() {
  local ms=$(($(now_ms) - T0))
  TIMES+=("$(printf '%-7s %d.%ds (failed)' "$STAGE" $((ms / 1000)) $((ms % 1000 / 100)))")
  echo "schemathesis: FAIL in stage $STAGE: $*" >&2
  [ ${#TIMES[@]} -eq 0 ] || printf '  %s\n' "${TIMES[@]}" >&2
  exit 1
}
apt_install() {
  local sudo=
  [ "$(id -u)" = 0 ] || sudo=sudo
  echo "schemathesis: installing with apt: $*" >&2
  $sudo apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "$@" >/dev/null
}

stage_start setup
if [ "$("$ST_VENV/bin/schemathesis" --version 2>/dev/null)" != "schemathesis, version $ST_VERSION" ]; then
  command -v python3 >/dev/null 2>&1 || apt_install python3 python3-venv
  python3 -c 'import sys; assert sys.version_info >= (3, 11)' 2>/dev/null ||
    fail "schemathesis $ST_VERSION needs Python >= 3.11; python3 is $(python3 --version 2>&1)"
  # Debian ships venv's ensurepip (and so pip inside venvs) in python3-venv.
  python3 -c 'import ensurepip, venv' 2>/dev/null || apt_install python3-venv
  rm -rf "$ST_VENV"
  mkdir -p "$(dirname "$ST_VENV")"
  python3 -m venv "$ST_VENV" || fail "python3 -m venv $ST_VENV"
  echo "schemathesis: installing schemathesis==$ST_VERSION into $ST_VENV" >&2
  "$ST_VENV/bin/python" -m pip install -q --disable-pip-version-check "schemathesis==$ST_VERSION" ||
    fail "pip install schemathesis==$ST_VERSION"
fi
"$ST_VENV/bin/schemathesis" --version
stage_end

stage_start build
# The binary as `cargo test` builds it (dev-dependency features unified), so after the tests
# this is a no-op rather than a second build of the dependencies.
cargo test --quiet --no-run || fail "cargo test --no-run"
target_dir=$(cargo metadata --format-version 1 --no-deps |
  "$ST_VENV/bin/python" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
BIN="$target_dir/debug/mupqbaf"
[ -x "$BIN" ] || fail "no server binary at $BIN"
stage_end

stage_start server
"$BIN" serve --listen 127.0.0.1:0 --port-file "$WORK/addr" --database "$WORK/mupqbaf.db" \
  >"$WORK/server.log" 2>&1 &
SERVER_PID=$!
for _ in $(seq 1 300); do
  [ -s "$WORK/addr" ] && break
  kill -0 "$SERVER_PID" 2>/dev/null || { cat "$WORK/server.log" >&2; fail "the server exited during start-up"; }
  sleep 0.1
done
[ -s "$WORK/addr" ] || { cat "$WORK/server.log" >&2; fail "the server did not start within 30 s"; }
ADDR=$(cat "$WORK/addr")
case "$ADDR" in 127.0.0.1:*) ;; *) fail "the server listens on $ADDR, not on loopback" ;; esac
echo "schemathesis: server at http://$ADDR"
stage_end

stage_start fuzz
# positive_data_acceptance ("a schema-valid request is accepted") is kept, but a schema-valid request
# may also be answered 412 or 422 here. Much of what this API refuses cannot be written in JSON
# Schema: an argument id in a relation, in `activate` or in `condition_on` must name an argument of
# the framework or session; relations must not form a cycle and must reach an option; argument ids
# must be unique; a cursor must be one the list returned; If-Match must name the current version.
# A request that breaks such a rule is schema-valid and rightly refused with 422 (or 412), so that
# answer is no finding. Other refusals still are: a schema-valid request answered 400 (the request
# itself is malformed, so the document should say so) fails the run. Everything else runs at its
# defaults: 5xx, status codes, content types, headers and bodies against the document, and
# schema-violating requests that are accepted.
if [ "${MUPQBAF_ST_STRICT:-0}" = 1 ]; then
  : >"$WORK/schemathesis.toml"
else
  cat >"$WORK/schemathesis.toml" <<'EOF'
[checks.positive_data_acceptance]
expected-statuses = ["2xx", "3xx", "401", "403", "404", "409", "412", "422", "429", "5xx"]

# The coverage phase of Schemathesis 4.32.5 labels some cases "Default positive test case" whose
# If-Match header it generated in negative mode (the case's own metadata says `header: negative`,
# e.g. `If-Match: 0`, which breaks the documented pattern); the 400 they rightly get would fail
# positive_data_acceptance (the tool's bug class, schemathesis#4592). Only there, 400 is accepted;
# the fuzzing and stateful phases, and negative_data_rejection everywhere, stay strict.
[[operations]]
include-operation-id = ["changeSession", "deleteSession", "changeInteraction", "deleteInteraction", "whatIf", "createFramework", "migrateSession", "migrateInteraction"]
phases.coverage.checks.positive_data_acceptance.expected-statuses = ["2xx", "3xx", "400", "401", "403", "404", "409", "412", "422", "429", "5xx"]
EOF
fi
mkdir -p "$REPORT_DIR"
# The live streams (streamSession, streamSessions, streamInteraction) are left out: their answers
# never end, so every case would wait for the request timeout; tests/stream.rs covers them (status, media type, events,
# filters and their 422s, resume, limit).
# One worker: with several, CPython 3.11.7's ast module (which Hypothesis uses to describe its
# filters) fails under threads with "AST constructor recursion depth mismatch" (CPython gh-106905),
# an error of the tool, not of the API. --request-timeout is above the server's own 30 s timeout, so
# a slow request shows as the server's 503 (a failure of not_a_server_error), not as a client error.
cmd=("$ST_VENV/bin/schemathesis" --config-file "$WORK/schemathesis.toml" --no-color
  run "http://$ADDR/openapi.json" --checks all --workers 1 --max-examples "$MAX_EXAMPLES"
  --exclude-operation-id streamSession --exclude-operation-id streamSessions
  --exclude-operation-id streamInteraction
  --seed "$SEED" --generation-database none --request-timeout 40 --wait-for-schema 30
  --report "junit,ndjson" --report-dir "$REPORT_DIR")
echo "schemathesis: ${cmd[*]}"
status=0
(cd "$WORK" && timeout --kill-after=15 "$ST_TIMEOUT" "${cmd[@]}") || status=$?
if ! kill -0 "$SERVER_PID" 2>/dev/null; then
  echo "--- server log ---" >&2
  tail -n 100 "$WORK/server.log" >&2
  fail "the server died during the run"
fi
case $status in
  0) ;;
  124 | 137) fail "the run did not finish within ${ST_TIMEOUT}s" ;;
  *) fail "schemathesis found failures (exit $status; seed $SEED reproduces them)" ;;
esac
stage_end

echo "schemathesis: all stages passed"
printf '  %s\n' "${TIMES[@]}"
