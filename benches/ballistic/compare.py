#!/usr/bin/env python3
"""Compares two ensembles of granlift runs (directories of run directories, one per seed):
for lift, drag, the upstream area fraction ν and the Coulomb fraction, the ensemble means and
their standard errors (over seeds) and z = (m_a − m_b)/√(se_a² + se_b²); for the density field
(fields.csv, coarsened to 5 × 5 bins of side d), χ² per degree of freedom of the bin-by-bin
differences over their combined errors. Exit status 1 when some |z| ≥ 3.

    compare.py ENSEMBLE_A ENSEMBLE_B
"""
import csv, json, math, os, sys

def runs(root):
    return sorted(os.path.join(root, d) for d in os.listdir(root)
                  if os.path.isfile(os.path.join(root, d, "summary.json")))

def quantities(run):
    s = json.load(open(os.path.join(run, "summary.json")))
    return {"lift": s["lift"]["mean"], "drag": s["drag"]["mean"],
            "nu": s["upstream_area_fraction"], "coulomb_fraction": s["coulomb_fraction_contacts"]}

def field(run, c=5):
    f = {}
    with open(os.path.join(run, "fields.csv")) as h:
        for r in csv.DictReader(h):
            k = (int(r["ix"]) // c, int(r["iy"]) // c)
            f[k] = f.get(k, 0.0) + float(r["number_density"]) / (c * c)
    return f

def mean_se(v):
    n = len(v)
    m = sum(v) / n
    var = sum((x - m) ** 2 for x in v) / (n - 1)
    return m, math.sqrt(var / n)

def main(a, b):
    ra, rb = runs(a), runs(b)
    if len(ra) < 2 or len(rb) < 2:
        sys.exit("need at least 2 runs in each ensemble")
    print(f"ensembles: {len(ra)} runs ({a}) vs {len(rb)} runs ({b})")
    qa, qb = [quantities(r) for r in ra], [quantities(r) for r in rb]
    worst = 0.0
    print(f"{'quantity':<18}{'A mean':>14}{'A se':>12}{'B mean':>14}{'B se':>12}{'z':>8}")
    for k in qa[0]:
        ma, sa = mean_se([q[k] for q in qa])
        mb, sb = mean_se([q[k] for q in qb])
        z = (ma - mb) / math.sqrt(sa * sa + sb * sb) if sa + sb > 0 else 0.0
        worst = max(worst, abs(z))
        print(f"{k:<18}{ma:>14.6g}{sa:>12.3g}{mb:>14.6g}{sb:>12.3g}{z:>8.2f}")
    fa, fb = [field(r) for r in ra], [field(r) for r in rb]
    chi2, dof = 0.0, 0
    for k in fa[0]:
        ma, sa = mean_se([f[k] for f in fa])
        mb, sb = mean_se([f[k] for f in fb])
        if sa * sa + sb * sb > 0:
            chi2 += (ma - mb) ** 2 / (sa * sa + sb * sb)
            dof += 1
    # With n runs per side the per-bin errors are themselves estimates: the expected value
    # of χ²/dof is then about (n − 1)/(n − 3) rather than 1 (Student's t²).
    n = min(len(ra), len(rb))
    expect = (n - 1) / (n - 3) if n > 3 else float("nan")
    print(f"density field: chi2/dof = {chi2 / max(dof, 1):.3f} over {dof} bins "
          f"(expected about {expect:.2f} for {n} runs a side)")
    print(f"largest |z| = {worst:.2f}")
    return 1 if worst >= 3 else 0

if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
