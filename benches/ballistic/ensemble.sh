#!/usr/bin/env bash
# Ensembles of the ballistic and the stepped scheme side by side (docs/performance.md,
# "Ballistic stepping"): SEEDS independent runs of the paper's small (N = 2500, a = 10) or
# large (N = 10⁴, a = 40) system for each scheme, then compare.py for lift, drag, ν, the
# Coulomb fraction and the density field.
#
#   benches/ballistic/ensemble.sh small 10 [OUT] [--set KEY=VALUE ...]
#   benches/ballistic/ensemble.sh large 4  [OUT]
#
# The stepped runs use seeds 1001.., the ballistic ones 1..: independent ensembles.
# Two runs at a time (one per core). Needs the release binary (cargo build --release).
set -euo pipefail
case_=${1:?small or large}; seeds=${2:?number of seeds}; out=${3:-runs/ballistic-$case_}
shift $(( $# < 3 ? $# : 3 ))
bin=${GRANLIFT:-target/release/granlift}
extra=("$@")
if [ "$case_" = large ]; then
  sys=(--set system.n=10000 --set system.lx=200 --set system.ly=200 --set obstacle.a=40
       --set run.thermal_steps=40000 --set run.measure_steps=60000)
else
  sys=(--set run.thermal_steps=20000 --set run.measure_steps=60000)
fi
mkdir -p "$out"
jobs=()
for seed in $(seq 1 "$seeds"); do
  for scheme in true false; do
    dir="$out/$scheme/$seed"
    [ -f "$dir/summary.json" ] && continue
    rm -rf "$dir"
    # Independent ensembles: the stepped runs take other seeds (with the same seeds the two
    # runs of a pair stay correlated for a while and the comparison would be too lenient).
    s=$seed; [ "$scheme" = false ] && s=$((seed + 1000))
    "$bin" run --quiet --out "$dir" "${sys[@]}" --set system.seed="$s" \
      --set run.ballistic="$scheme" "${extra[@]}" > /dev/null &
    jobs+=($!)
    if [ ${#jobs[@]} -ge 2 ]; then wait "${jobs[0]}"; jobs=("${jobs[@]:1}"); fi
  done
done
wait
python3 "$(dirname "$0")/compare.py" "$out/true" "$out/false"
