#!/usr/bin/env bash
# Side-by-side timing of granlift and LAMMPS on the same physics and the same initial state:
# 2D, periodic x and y, small case N = 2500, L = 100, a circle of radius 10 as a
# frozen grain (large case: N = 10000, L = 200, radius 40),
# pair gran/hooke 50000 0 GAMMA_N 0.1 1 1, Δt = 0.001, grains of mass 1 and diameter 1.
#
# Installs nothing. Needs: `lmp` (Debian: `apt-get install lammps`) and a release build of
# granlift (`cargo build --release -p granlift-cli`). Usage:
#   benches/lammps/compare.sh [STEPS=10000] [REPEATS=5] [GAMMA_N=10] [CASE=small|large]
# Prints the median ns per particle-step of each code and their ratio. The codes are run
# alternately so that machine noise hits both alike.
set -euo pipefail
cd "$(dirname "$0")/../.."
STEPS=${1:-10000}
REPEATS=${2:-5}
GAMMA_N=${3:-10}
CASE=${4:-small}
GL=./target/release/granlift
command -v lmp >/dev/null || { echo "lmp not found: apt-get install lammps" >&2; exit 1; }
[ -x "$GL" ] || { echo "$GL not found: cargo build --release -p granlift-cli" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
SETS=(--set flow.boundary_x=periodic --set obstacle.k=1 --set "contact.gamma_n=$GAMMA_N")
if [ "$CASE" = large ]; then
  SETS+=(--set system.n=10000 --set system.lx=200 --set system.ly=200 --set obstacle.a=40); N=10000
else
  SETS+=(--set obstacle.a=10); N=2500
fi
"$GL" lammps-data "${SETS[@]}" --out "$work/data.granlift"
gl_times=(); lmp_multi=(); lmp_bin=()
for r in $(seq 1 "$REPEATS"); do
  "$GL" run "${SETS[@]}" --set run.thermal_steps=0 --set "run.measure_steps=$STEPS" \
      --set output.fields=false --set output.profiles=false --quiet --out "$work/gl$r"
  gl_times+=("$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['perf']['ns_per_particle_step'])" "$work/gl$r/summary.json")")
  for nbr in multi bin; do
    (cd "$work" && lmp -in "$OLDPWD/benches/lammps/in.granlift" -var data data.granlift -var gamma_n "$GAMMA_N" \
        -var steps "$STEPS" -var nbr "$nbr" -log "lmp_$nbr$r.log" -screen none)
    t=$(grep -m1 "^Loop time" "$work/lmp_$nbr$r.log" | awk '{print $4}')
    ns=$(python3 -c "print($t * 1e9 / ($N * $STEPS))")
    if [ "$nbr" = multi ]; then lmp_multi+=("$ns"); else lmp_bin+=("$ns"); fi
  done
done
python3 - "${gl_times[*]}" "${lmp_multi[*]}" "${lmp_bin[*]}" <<'PY'
import statistics, sys
gl, mu, bi = ([float(v) for v in a.split()] for a in sys.argv[1:4])
g, m, b = statistics.median(gl), statistics.median(mu), statistics.median(bi)
print(f"granlift          median {g:8.2f} ns/particle-step  (runs: {', '.join(f'{v:.2f}' for v in gl)})")
print(f"LAMMPS multi      median {m:8.2f} ns/particle-step  (runs: {', '.join(f'{v:.2f}' for v in mu)})")
print(f"LAMMPS bin        median {b:8.2f} ns/particle-step  (runs: {', '.join(f'{v:.2f}' for v in bi)})")
best = min(m, b)
print(f"ratio LAMMPS(best)/granlift = {best / g:.2f}  (LAMMPS per-grain time counts the N grains, not the obstacle)")
PY
