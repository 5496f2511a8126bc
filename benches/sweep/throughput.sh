#!/usr/bin/env bash
# Runs per hour of `granlift sweep run` with --jobs 1 and --jobs 2 on the sweep of
# throughput.toml (8 runs), alternated, REPEATS sittings each; prints every sitting and the
# medians. Usage: benches/sweep/throughput.sh [REPEATS] (default 5), from the repository root,
# after `cargo build --release -p granlift-cli`.
set -euo pipefail
repeats=${1:-5}
bin=${GRANLIFT:-target/release/granlift}
sweep=benches/sweep/throughput.toml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
runs=$("$bin" sweep tasks "$sweep" | wc -l)
declare -A rates
for r in $(seq 1 "$repeats"); do
  for j in 1 2; do
    out="$tmp/j$j-$r"
    t0=$(date +%s.%N)
    "$bin" sweep run "$sweep" --out "$out" --jobs "$j" --quiet
    t1=$(date +%s.%N)
    rate=$(echo "$runs * 3600 / ($t1 - $t0)" | bc -l)
    rates[$j]+="$rate "
    printf 'sitting %d, --jobs %d: %6.2f s, %8.1f runs/hour\n' "$r" "$j" "$(echo "$t1 - $t0" | bc -l)" "$rate"
    rm -rf "$out"
  done
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
m1=$(echo "${rates[1]}" | median)
m2=$(echo "${rates[2]}" | median)
printf 'median runs/hour: --jobs 1 %.1f, --jobs 2 %.1f, ratio %.2f\n' "$m1" "$m2" "$(echo "$m2 / $m1" | bc -l)"
