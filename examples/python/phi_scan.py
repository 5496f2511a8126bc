"""A phi scan from Python: the lift on a small tilted ellipse versus its tilt, measured with
granlift's DEM beside the dilute-stream theory at the measured upstream area fraction
(docs/theory.md). Small system (300 grains, a = 4), so it runs in well under a minute:

    pip install ./python matplotlib
    python examples/python/phi_scan.py        # writes phi_scan.png

Each tilt is one run; its error bar is the standard error over force blocks. Expect the
measured lift below the theory's (the dense shock in front of the obstacle, docs/reproduction.md).
"""

import sys

import numpy as np

import granlift

phis = np.linspace(-np.pi / 2, 0.0, 7)
base = granlift.Config.small(**{"run.thermal_steps": 1000, "run.measure_steps": 40000, "run.block": 2000})
lift, err, nus = [], [], []
for phi in phis:
    s = granlift.Simulation(base.replace(**{"obstacle.phi": float(phi)})).run(progress=False).summary()
    lift.append(s["lift"]["mean"])
    err.append(s["lift"]["sem"] or 0.0)
    nus.append(s["upstream_area_fraction"])
    print(f"phi = {phi:+.3f}  lift = {lift[-1]:8.2f} ± {err[-1]:.2f}  (nu = {nus[-1]:.3f})")

nu = float(np.mean(nus))
fine = np.linspace(-np.pi / 2, 0.0, 61)
th = granlift.theory(a=base["obstacle.a"], k=base["obstacle.k"], phi=fine, nu=nu,
                     e=granlift.collide(gamma_n=base["contact.gamma_n"], against="obstacle")["exact"],
                     u=base["flow.u"])

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot (pip install matplotlib)")
    sys.exit(0)

fig, ax = plt.subplots(figsize=(6, 4))
ax.errorbar(phis / np.pi, lift, yerr=err, fmt="o", label="granlift DEM")
ax.plot(fine / np.pi, th["lift"], "-", label=f"dilute-stream theory, ν = {nu:.3f}")
ax.axhline(0, color="0.7", lw=0.8)
ax.set_xlabel("φ / π")
ax.set_ylabel("lift")
ax.set_title(f"a = {base['obstacle.a']}, k = {base['obstacle.k']}, N = {base['system.n']}")
ax.legend()
fig.tight_layout()
fig.savefig("phi_scan.png", dpi=120)
print("wrote phi_scan.png")
