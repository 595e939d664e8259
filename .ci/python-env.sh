# shellcheck shell=bash
# Sourced by .ci/python-client.sh and clients/generate-python.sh: makes sure a Python 3.11+ with
# venv support exists (Debian's python3, python3-venv and python3-pip, installed with apt only when
# missing) and that the venv at $MUPQBAF_VENV (default: ${XDG_CACHE_HOME:-$HOME/.cache}/mupqbaf-ci/venv,
# outside the clone) holds exactly the pins of clients/python-requirements.txt. Reinstalls only when
# that file changed. Puts the venv's bin first on PATH and sets PY to its python.
# Needs ROOT (the repository root) to be set by the caller.

MUPQBAF_VENV=${MUPQBAF_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/mupqbaf-ci/venv}
_req="$ROOT/clients/python-requirements.txt"

_apt_install() {
  local sudo=
  [ "$(id -u)" = 0 ] || sudo=sudo
  echo "python-env: installing with apt: $*" >&2
  $sudo apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "$@" >/dev/null
}

# A venv made earlier still works when its interpreter does (a removed or upgraded python breaks it).
if ! "$MUPQBAF_VENV/bin/python" -c 'import sys; assert sys.version_info >= (3, 11)' 2>/dev/null; then
  if ! command -v python3 >/dev/null 2>&1; then
    _apt_install python3 python3-venv python3-pip
  fi
  python3 -c 'import sys; assert sys.version_info >= (3, 11)' 2>/dev/null || {
    echo "python-env: the generated client needs Python >= 3.11; python3 is $(python3 --version 2>&1)" >&2
    return 1
  }
  # Debian ships venv's ensurepip (and so pip inside venvs) in python3-venv.
  python3 -c 'import ensurepip, venv' 2>/dev/null || _apt_install python3-venv python3-pip
  rm -rf "$MUPQBAF_VENV"
  mkdir -p "$(dirname "$MUPQBAF_VENV")"
  python3 -m venv "$MUPQBAF_VENV"
fi

_stamp="$MUPQBAF_VENV/.mupqbaf-requirements"
if ! cmp -s "$_req" "$_stamp"; then
  echo "python-env: installing $(grep -c '==' "$_req") pinned packages into $MUPQBAF_VENV" >&2
  "$MUPQBAF_VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$_req"
  cp "$_req" "$_stamp"
fi

export PATH="$MUPQBAF_VENV/bin:$PATH"
# shellcheck disable=SC2034 # for the callers
PY="$MUPQBAF_VENV/bin/python"
unset _req _stamp
