#!/usr/bin/env bash
# The force on the obstacle, block by block, from granlift and LAMMPS on the same stream and
# the same initial state: the physics of benches/lammps/compare.sh (small case,
# periodic x and y, a circle of radius 10 as a frozen grain), with either contact law:
# `pair gran/hooke` / `contact.law = "hooke"` or `pair gran/hooke/history` /
# `contact.law = "hooke_history"` or `pair gran/hertz/history` / `contact.law = "hertz_history"`
# (κ_t = 2κ/7 in all). Prints drag and lift of each
# 1000-step block from both codes and their relative difference. The stream is chaotic, so
# the codes' round-off differences (and the lever-arm convention, docs/model.md) grow
# from block to block; the first blocks are the comparison.
#
# Installs nothing. Needs `lmp` (Debian: `apt-get install lammps`) and a release build of
# granlift (`cargo build --release -p granlift-cli`). Usage:
#   benches/lammps/forces.sh [LAW=hooke_history] [GAMMA_N=10] [STEPS=3000]
set -euo pipefail
cd "$(dirname "$0")/../.."
LAW=${1:-hooke_history}
GAMMA_N=${2:-10}
STEPS=${3:-3000}
GL=./target/release/granlift
command -v lmp >/dev/null || { echo "lmp not found: apt-get install lammps" >&2; exit 1; }
[ -x "$GL" ] || { echo "$GL not found: cargo build --release -p granlift-cli" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
SETS=(--set flow.boundary_x=periodic --set obstacle.k=1 --set obstacle.a=10
      --set "contact.gamma_n=$GAMMA_N" --set "contact.law=$LAW")
"$GL" lammps-data "${SETS[@]}" --out "$work/data.granlift"
"$GL" run "${SETS[@]}" --set run.thermal_steps=0 --set "run.measure_steps=$STEPS" \
    --set output.fields=false --set output.profiles=false --quiet --out "$work/gl"
(cd "$work" && lmp -in "$OLDPWD/benches/lammps/in.granlift" -var data data.granlift \
    -var gamma_n "$GAMMA_N" -var steps "$STEPS" -var nbr multi -var law "$LAW" \
    -log lmp.log -screen none)
python3 - "$work/gl/forces.csv" "$work/lammps_forces.txt" "$LAW" "$GAMMA_N" <<'PY'
import csv, sys
gl = list(csv.DictReader(open(sys.argv[1])))
lm = [l.split() for l in open(sys.argv[2]) if l.strip() and not l.startswith("#")]
print(f"law {sys.argv[3]}, gamma_n {sys.argv[4]}: force on the obstacle, 1000-step block means")
print(f"{'step':>6} {'drag granlift':>15} {'drag LAMMPS':>15} {'rel. diff':>10} {'lift granlift':>15} {'lift LAMMPS':>15} {'diff/drag':>10}")
for g, l in zip(gl, lm):
    dg, lg = float(g["drag"]), float(g["lift"])
    dl, ll = float(l[1]), float(l[2])
    print(f"{g['step']:>6} {dg:15.6f} {dl:15.6f} {abs(dg - dl) / abs(dl):10.2e} {lg:15.6f} {ll:15.6f} {abs(lg - ll) / abs(dl):10.2e}")
PY
