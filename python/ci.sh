#!/usr/bin/env bash
# The Python package's CI: a fresh virtual environment, `pip install ./python pytest numpy`
# (pandas too with GRANLIFT_PY_PANDAS=1), then the pytest suite python/tests, which compares
# with the granlift binary ($GRANLIFT_BIN, default target/release/granlift, built here if
# absent). The wheel is built by maturin (fetched by pip into its isolated build
# environment) in the workspace's target/, so the engine's release build is shared with the
# Rust CI. Usage: python/ci.sh [pytest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
export GRANLIFT_BIN="${GRANLIFT_BIN:-$root/target/release/granlift}"
if [ ! -x "$GRANLIFT_BIN" ]; then
  cargo build --release -p granlift-cli
fi
venv="$(mktemp -d "${TMPDIR:-/tmp}/granlift-py-ci.XXXXXX")"
trap 'rm -rf "$venv"' EXIT
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
extra=()
if [ "${GRANLIFT_PY_PANDAS:-0}" = 1 ]; then extra+=(pandas); fi
start=$(date +%s)
"$venv/bin/python" -m pip install --quiet ./python pytest numpy "${extra[@]}"
echo "python/ci.sh: pip install ./python took $(( $(date +%s) - start )) s"
# Run from python/tests so that the installed package, not python/granlift, is imported.
cd python/tests
"$venv/bin/python" -c 'import granlift, sys; print("granlift", granlift.__version__, "from", granlift.__file__)'
"$venv/bin/python" -m pytest -q -p no:cacheprovider "$@"
