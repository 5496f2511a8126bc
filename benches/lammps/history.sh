#!/usr/bin/env bash
# The history contact law side by side with LAMMPS (docs/model.md, "Tangential
# history"): a glancing collision of two free grains with `pair gran/hooke` and
# `pair gran/hooke/history` and `pair gran/hertz/history` (κ = 50000, κ_t = 2κ/7, γ_n = 10,
# γ_t = 0.1, μ = 1, Δt = 0.001),
# and granlift's `contact.law = "hooke"`, `"hooke_history"` and `"hertz_history"` from the same state
# (examples/glancing.rs). Prints each code's velocities and spins after the collision and
# their largest difference.
#
# Installs nothing. Needs `lmp` (Debian: `apt-get install lammps`) and cargo. Usage:
#   benches/lammps/history.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
command -v lmp >/dev/null || { echo "lmp not found: apt-get install lammps" >&2; exit 1; }
cargo build --release --quiet --example glancing
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
here=$PWD
printf '%-14s %5s %5s %5s  %-8s %24s %24s %24s %24s %24s %24s\n' law speed b spin code vx0 vy0 w0 vx1 vy1 w1
for law in hooke hooke_history hertz_history; do
  for case in "1 0.6 0" "10 0.3 0" "1 0.8 -5" "3 0.5 20"; do
    read -r speed impact spin <<<"$case"
    ours=$("$here/target/release/examples/glancing" "law=$law" "speed=$speed" "impact=$impact" "spin=$spin")
    steps=$(python3 -c "import json,sys; print(json.loads(sys.argv[1])['steps'])" "$ours")
    (cd "$work" && lmp -in "$here/benches/lammps/in.glancing" -var law "$law" -var speed "$speed" \
        -var impact "$impact" -var spin "$spin" -var steps "$steps" -log lmp.log -screen none)
    theirs=$(tail -1 "$work/result.txt")
    python3 - "$law" "$speed" "$impact" "$spin" "$ours" "$theirs" <<'PY'
import json, sys
law, speed, b, spin, ours, theirs = sys.argv[1:]
o = json.loads(ours)
g = o["v0"] + o["v1"]
l = [float(v) for v in theirs.split()[1:]]
row = lambda code, v: print(f"{law:14s} {speed:>5s} {b:>5s} {spin:>5s}  {code:8s} " + " ".join(f"{x:24.16e}" for x in v))
row("granlift", g)
row("LAMMPS", l)
print(f"{'':32s}max |difference| {max(abs(a - c) for a, c in zip(g, l)):.3e}")
PY
  done
done
