#!/usr/bin/env bash
# Every response the HTTP tests received, validated against openapi/openapi.json by openapi-core
# (issue 23), in stages:
#   setup     Python 3 with venv (python3-venv via apt only when missing) and openapi-core==$OC_VERSION
#             from PyPI in its own venv outside the clone,
#             ${XDG_CACHE_HOME:-$HOME/.cache}/mupqbaf-ci/openapi-core (installed only when missing or
#             at another version)
#   validate  .ci/openapi_core_check.py over the exchanges the tests recorded: status, response
#             headers, media type and body of each, against the operation it belongs to
# The exchanges come from the test stage: tests/support/server.rs appends each one to the file
# MUPQBAF_HTTP_RECORD names (.ci/run sets it for the test stage). Prints how long each stage took.
#
# Usage: bash .ci/openapi-core.sh RECORDED_JSONL
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"

RECORDED=${1:?usage: $0 RECORDED_JSONL (the file MUPQBAF_HTTP_RECORD named for the tests)}
OC_VERSION=0.23.1
OC_VENV=${XDG_CACHE_HOME:-$HOME/.cache}/mupqbaf-ci/openapi-core

TIMES=()
now_ms() { echo $(($(date +%s%N) / 1000000)); }
stage_start() { STAGE=$1; T0=$(now_ms); echo "== openapi-core: $STAGE"; }
stage_end() {
  local ms=$(($(now_ms) - T0))
  TIMES+=("$(printf '%-8s %d.%ds' "$STAGE" $((ms / 1000)) $((ms % 1000 / 100)))")
  echo "== openapi-core: $STAGE ok (${TIMES[-1]##* })"
}
fail() {
  echo "openapi-core: FAIL in stage $STAGE: $*" >&2
  [ ${#TIMES[@]} -eq 0 ] || printf '  %s\n' "${TIMES[@]}" >&2
  exit 1
}
apt_install() {
  local sudo=
  [ "$(id -u)" = 0 ] || sudo=sudo
  echo "openapi-core: installing with apt: $*" >&2
  $sudo apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "$@" >/dev/null
}

stage_start setup
if [ "$("$OC_VENV/bin/python" -c 'import importlib.metadata as m; print(m.version("openapi-core"))' 2>/dev/null)" != "$OC_VERSION" ]; then
  command -v python3 >/dev/null 2>&1 || apt_install python3 python3-venv
  # Debian ships venv's ensurepip (and so pip inside venvs) in python3-venv.
  python3 -c 'import ensurepip, venv' 2>/dev/null || apt_install python3-venv
  rm -rf "$OC_VENV"
  mkdir -p "$(dirname "$OC_VENV")"
  python3 -m venv "$OC_VENV" || fail "python3 -m venv $OC_VENV"
  echo "openapi-core: installing openapi-core==$OC_VERSION into $OC_VENV" >&2
  "$OC_VENV/bin/python" -m pip install -q --disable-pip-version-check "openapi-core==$OC_VERSION" ||
    fail "pip install openapi-core==$OC_VERSION"
fi
echo "openapi-core $OC_VERSION"
stage_end

stage_start validate
[ -s "$RECORDED" ] || fail "no exchanges recorded in $RECORDED (were the tests run with MUPQBAF_HTTP_RECORD set?)"
echo "openapi-core: $(wc -l <"$RECORDED") exchanges, $(du -h "$RECORDED" | cut -f1)"
"$OC_VENV/bin/python" .ci/openapi_core_check.py openapi/openapi.json "$RECORDED" ||
  fail "responses that do not conform to openapi/openapi.json (above)"
stage_end

echo "openapi-core: all stages passed"
printf '  %s\n' "${TIMES[@]}"
