#!/usr/bin/env bash
# End-to-end test of the session viewer (/ui/) in headless Chromium (issue 12), in stages:
#   setup   Debian's chromium and chromium-driver (apt only when missing), Python 3 with venv, and
#           the pins of .ci/browser-requirements.txt (selenium) in a venv outside the clone,
#           ${XDG_CACHE_HOME:-$HOME/.cache}/mupqbaf-ci/browser (reinstalled only when the pins change),
#           and the npm package axe-core (pinned: AXE_VERSION) beside it, installed with npm only
#           when missing; the test injects its axe.min.js into the pages (the pages never load it)
#   build   cargo test --no-run: the debug binary as the tests build it (CARGO_TARGET_DIR is honoured)
#   server  two servers on free loopback ports (127.0.0.1:0, --port-file), each with a temporary
#           database: one open, one with --api-keys (a clinician key and a robot key made here)
#   e2e     .ci/browser_test.py: the list and session pages at 800x1280 and 1280x800 (and the list
#           on a phone), a PATCH that shows up without a reload on the session page and in its list
#           row (within 1 s), words without ids, axe-core (no serious or critical violation), no
#           horizontal overflow, keyboard focus, touch targets, the API-key flow, Swagger UI's
#           Authorize with keys on, and a reconnect after the server restarts (a third server,
#           which the test starts and stops itself on the same port and file; see that file)
# Selenium is pointed at /usr/bin/chromedriver; Selenium Manager is kept offline (SE_OFFLINE).
# Prints how long each stage took.
#
# Usage: bash .ci/browser.sh                      the test
#        bash .ci/browser.sh --screenshots DIR    PNGs of the viewer for the paper's examples instead
# Knobs (environment): MUPQBAF_BROWSER_PICTURE=0 no longer requires the picture (an inline SVG with a text
# alternative); MUPQBAF_BROWSER_WAIT (seconds each check may wait, default 20).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"

SHOTS=
case "${1:-}" in
  --screenshots)
    SHOTS=${2:?--screenshots needs a directory}
    mkdir -p "$SHOTS"
    SHOTS=$(cd "$SHOTS" && pwd)
    ;;
  "") ;;
  *) echo "usage: $0 [--screenshots DIR]" >&2; exit 2 ;;
esac

VENV=${XDG_CACHE_HOME:-$HOME/.cache}/mupqbaf-ci/browser
REQ=$ROOT/.ci/browser-requirements.txt
AXE_VERSION=4.14.1
AXE_DIR=${XDG_CACHE_HOME:-$HOME/.cache}/mupqbaf-ci/axe-core-$AXE_VERSION
AXE=$AXE_DIR/node_modules/axe-core/axe.min.js
WORK=$(mktemp -d)
PIDS=()
cleanup() {
  for pid in "${PIDS[@]}"; do
    if kill -0 "$pid" 2>/dev/null; then
      kill -TERM "$pid" 2>/dev/null || true
      for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -KILL "$pid" 2>/dev/null || true
      wait "$pid" 2>/dev/null || true
    fi
  done
  rm -rf "$WORK"
}
trap cleanup EXIT

TIMES=()
now_ms() { echo $(($(date +%s%N) / 1000000)); }
stage_start() { STAGE=$1; T0=$(now_ms); echo "== browser: $STAGE"; }
stage_end() {
  local ms=$(($(now_ms) - T0))
  TIMES+=("$(printf '%-7s %d.%ds' "$STAGE" $((ms / 1000)) $((ms % 1000 / 100)))")
  echo "== browser: $STAGE ok (${TIMES[-1]##* })"
}
fail() {
  local ms=$(($(now_ms) - T0))
  TIMES+=("$(printf '%-7s %d.%ds (failed)' "$STAGE" $((ms / 1000)) $((ms % 1000 / 100)))")
  echo "browser: FAIL in stage $STAGE: $*" >&2
  [ ${#TIMES[@]} -eq 0 ] || printf '  %s\n' "${TIMES[@]}" >&2
  exit 1
}
apt_install() {
  local sudo=
  [ "$(id -u)" = 0 ] || sudo=sudo
  echo "browser: installing with apt: $*" >&2
  $sudo apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "$@" >/dev/null
}

stage_start setup
need=()
[ -x /usr/bin/chromium ] || need+=(chromium)
[ -x /usr/bin/chromedriver ] || need+=(chromium-driver)
command -v python3 >/dev/null 2>&1 || need+=(python3 python3-venv)
[ ${#need[@]} -eq 0 ] || apt_install "${need[@]}" || fail "apt-get install ${need[*]}"
python3 -c 'import ensurepip, venv' 2>/dev/null || apt_install python3-venv || fail "apt-get install python3-venv"
if ! cmp -s "$REQ" "$VENV/.mupqbaf-requirements" ||
  ! "$VENV/bin/python" -c 'import selenium' 2>/dev/null; then
  rm -rf "$VENV"
  mkdir -p "$(dirname "$VENV")"
  python3 -m venv "$VENV" || fail "python3 -m venv $VENV"
  echo "browser: installing $(grep -c '==' "$REQ") pinned packages into $VENV" >&2
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$REQ" || fail "pip install -r $REQ"
  cp "$REQ" "$VENV/.mupqbaf-requirements"
fi
if [ ! -s "$AXE" ]; then
  command -v npm >/dev/null 2>&1 || apt_install npm || fail "apt-get install npm"
  mkdir -p "$AXE_DIR"
  echo "browser: installing axe-core@$AXE_VERSION into $AXE_DIR" >&2
  npm install --prefix "$AXE_DIR" --no-save --no-audit --no-fund --silent "axe-core@$AXE_VERSION" >/dev/null ||
    fail "npm install axe-core@$AXE_VERSION"
  [ -s "$AXE" ] || fail "npm installed axe-core without $AXE"
fi
echo "axe-core $AXE_VERSION"
/usr/bin/chromium --version 2>/dev/null | head -n 1
/usr/bin/chromedriver --version | head -n 1
echo "selenium $("$VENV/bin/python" -c 'import selenium; print(selenium.__version__)')"
stage_end

stage_start build
# The binary as `cargo test` builds it (dev-dependency features unified), so after the tests
# this is a no-op rather than a second build of the dependencies.
cargo test --quiet --no-run || fail "cargo test --no-run"
target_dir=$(cargo metadata --format-version 1 --no-deps |
  "$VENV/bin/python" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
BIN="$target_dir/debug/mupqbaf"
[ -x "$BIN" ] || fail "no server binary at $BIN"
stage_end

# start NAME ARGS...: a server on a free loopback port; sets ADDR.
start() {
  local name=$1
  shift
  "$BIN" serve --listen 127.0.0.1:0 --port-file "$WORK/$name.addr" --database "$WORK/$name.db" "$@" \
    >"$WORK/$name.log" 2>&1 &
  PIDS+=($!)
  local pid=$!
  for _ in $(seq 1 300); do
    [ -s "$WORK/$name.addr" ] && break
    kill -0 "$pid" 2>/dev/null || { cat "$WORK/$name.log" >&2; fail "the $name server exited during start-up"; }
    sleep 0.1
  done
  [ -s "$WORK/$name.addr" ] || { cat "$WORK/$name.log" >&2; fail "the $name server did not start within 30 s"; }
  ADDR=$(cat "$WORK/$name.addr")
  case "$ADDR" in 127.0.0.1:*) ;; *) fail "the $name server listens on $ADDR, not on loopback" ;; esac
  echo "browser: $name server at http://$ADDR"
}

stage_start server
start open
OPEN=http://$ADDR
KEYED=
if [ -z "$SHOTS" ]; then
  CLINICIAN_KEY=$(head -c 24 /dev/urandom | od -An -tx1 | tr -d ' \n')
  ROBOT_KEY=$(head -c 24 /dev/urandom | od -An -tx1 | tr -d ' \n')
  digest() { printf '%s' "$1" | sha256sum | cut -d' ' -f1; }
  printf '[{"name":"nurse-1","role":"clinician","key_sha256":"%s"},{"name":"robot-1","role":"robot","key_sha256":"%s"}]\n' \
    "$(digest "$CLINICIAN_KEY")" "$(digest "$ROBOT_KEY")" >"$WORK/keys.json"
  start keyed --api-keys "$WORK/keys.json"
  KEYED=http://$ADDR
fi
stage_end

status=0
if [ -n "$SHOTS" ]; then
  stage_start shots
  "$VENV/bin/python" .ci/browser_test.py --open "$OPEN" --screenshots "$SHOTS" || status=$?
else
  stage_start e2e
  picture=()
  [ "${MUPQBAF_BROWSER_PICTURE:-1}" = 1 ] && picture=(--expect-picture)
  "$VENV/bin/python" .ci/browser_test.py --open "$OPEN" --keyed "$KEYED" --key "$CLINICIAN_KEY" \
    --robot-key "$ROBOT_KEY" --bin "$BIN" --axe "$AXE" "${picture[@]}" || status=$?
fi
if [ "$status" != 0 ]; then
  for log in "$WORK"/*.log; do
    echo "--- $(basename "$log") (last 40 lines) ---" >&2
    tail -n 40 "$log" >&2
  done
  fail "the browser test failed (exit $status)"
fi
stage_end

echo "browser: all stages passed"
printf '  %s\n' "${TIMES[@]}"
