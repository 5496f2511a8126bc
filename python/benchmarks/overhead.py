"""The cost of running from Python, measured (docs/python.md, "Overheads").

    GRANLIFT_BIN=target/release/granlift python python/benchmarks/overhead.py [--repeat 3]

1. The same configuration run by the binary (`granlift run --quiet`, the whole process) and
   by `granlift.Simulation(cfg).run(progress=False)` (construction included), alternated,
   `--repeat` times each; the best and the median of each.
2. The same run with Python observers: batched obstacle contacts, grain-grain contacts,
   `on_block`, `on_step` every 100 steps and every step, each relative to the run without.

The configuration: the paper's box (N = 2500, L = 100, a = 10, k = 0.8, phi = -pi/4) with
2000 + 30000 steps.
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import granlift

CFG = granlift.Config(**{"run.thermal_steps": 2000, "run.measure_steps": 30000})


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


NS = {"binary": [], "python": []}


def cli(binary, cfg_path, tmp):
    out = os.path.join(tmp, "run")
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([binary, "run", "--quiet", "--config", cfg_path, "--out", out], check=True,
                   stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        NS["binary"].append(json.load(f)["perf"]["ns_per_particle_step"])


def py(observers=(), record=False):
    sim = granlift.Simulation(CFG).run(progress=False, observers=list(observers))
    if record:
        NS["python"].append(sim.summary()["perf"]["ns_per_particle_step"])


class Contacts:
    def __init__(self):
        self.n = 0

    def on_obstacle_contacts(self, c):
        self.n += len(c["step"])


class Pairs:
    def __init__(self):
        self.n = 0

    def on_pair_contacts(self, c):
        self.n += int((c["overlap"] > 0.01).sum())


class Blocks:
    def on_block(self, b):
        pass


class Steps:
    def __init__(self, k):
        self.every = k

    def on_step(self, s):
        s["positions"].mean()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    binary = granlift.sweep.binary()
    with tempfile.TemporaryDirectory() as tmp:
        cfg_path = os.path.join(tmp, "cfg.json")
        with open(cfg_path, "w") as f:
            f.write(CFG.to_json())
        py()  # warm the page cache and the import
        t_cli, t_py = [], []
        for _ in range(args.repeat):
            t_cli.append(timed(lambda: cli(binary, cfg_path, tmp)))
            t_py.append(timed(lambda: py(record=True)))
        print(f"config: N = {CFG['system.n']}, {CFG['run.thermal_steps']} + {CFG['run.measure_steps']} steps")
        for name, t in (("binary", t_cli), ("python", t_py)):
            print(f"{name:8s} best {min(t):.3f} s  median {statistics.median(t):.3f} s  ({', '.join(f'{x:.3f}' for x in t)})")
        print(f"python / binary (median): {statistics.median(t_py) / statistics.median(t_cli):.3f}")
        for name, v in NS.items():
            print(f"{name:8s} stepping: {statistics.median(v):.2f} ns per particle-step (median; {', '.join(f'{x:.2f}' for x in v)})")
        cases = [
            ("obstacle contacts", lambda: [Contacts()]),
            ("pair contacts", lambda: [Pairs()]),
            ("on_block", lambda: [Blocks()]),
            ("on_step every 100", lambda: [Steps(100)]),
            ("on_step every 1", lambda: [Steps(1)]),
        ]
        for name, make in cases:
            base, obs = [], []
            for _ in range(args.repeat):
                base.append(timed(py))
                obs.append(timed(lambda: py(make())))
            b, o = statistics.median(base), statistics.median(obs)
            print(f"{name:18s} {o:.3f} s vs {b:.3f} s without: {100 * (o / b - 1):+.1f} %")


if __name__ == "__main__":
    sys.exit(main())
