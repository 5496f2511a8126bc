#!/usr/bin/env bash
# Writes a small run with frames and a snapshot, then reads every export back with VTK's own
# readers and ASE (tests/exports/check_exports.py). Installs vtk and ase into a virtual
# environment under target/ (kept between runs). Part of .ci/run.
set -euo pipefail
cd "$(dirname "$0")/../.."
venv=target/export-readers
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import vtk, ase' 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check vtk ase
fi
bin=${GRANLIFT:-target/release/granlift}
[ -x "$bin" ] || cargo build --quiet --release -p granlift-cli
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin" run --quiet --out "$out/run" \
  --set system.n=300 --set system.lx=36 --set system.ly=30 --set obstacle.a=4 \
  --set obstacle.phi=-0.6 --set run.thermal_steps=300 --set run.measure_steps=1200 \
  --set run.block=300 --set output.frames_every=250 --set output.snapshot=true
"$venv/bin/python" tests/exports/check_exports.py "$out/run"
