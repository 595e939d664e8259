#!/usr/bin/env bash
# Regenerates the Python client from the committed OpenAPI document:
#
#   clients/generate-python.sh            # replaces clients/python/
#   clients/generate-python.sh DIR        # writes the client to DIR instead (DIR must not exist)
#
# Uses openapi-python-client and ruff as pinned in clients/python-requirements.txt (installed into a
# venv outside the clone on first use, see .ci/python-env.sh) with clients/python-config.yaml, and
# reads openapi/openapi.json as it is (no patching). Fails on any generator warning: a warning means
# part of the API is missing from the client.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source-path=SCRIPTDIR/..
. "$ROOT/.ci/python-env.sh"

target=${1:-$ROOT/clients/python}
case $target in /*) ;; *) target=$PWD/$target ;; esac
if [ $# -ge 1 ] && [ -e "$target" ]; then
  echo "generate-python: $target exists" >&2
  exit 2
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The generator runs its ruff hooks inside the output directory; it gets a neutral place to live in.
(
  cd "$work"
  openapi-python-client generate \
    --path "$ROOT/openapi/openapi.json" \
    --config "$ROOT/clients/python-config.yaml" \
    --meta poetry \
    --fail-on-warning \
    --output-path "$work/python" >"$work/log" 2>&1
) || {
  cat "$work/log" >&2
  echo "generate-python: openapi-python-client failed on openapi/openapi.json" >&2
  exit 1
}

mkdir -p "$(dirname "$target")"
rm -rf "$target"
mv "$work/python" "$target"
echo "generate-python: wrote ${target#"$ROOT"/} ($(find "$target" -type f | wc -l) files)"
