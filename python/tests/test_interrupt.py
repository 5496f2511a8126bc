"""Ctrl-C: SIGINT to a process running `sim.run()` raises KeyboardInterrupt after a whole
step; the state saved then continues to the bits of an uninterrupted run."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np

import granlift
from conftest import small

# The child restores Python's own SIGINT handler: a test runner started in the background by
# a shell without job control inherits SIGINT ignored, and Python then installs no handler.
CHILD = textwrap.dedent(
    """
    import signal, sys, granlift
    signal.signal(signal.SIGINT, signal.default_int_handler)
    cfg = granlift.Config.small(**{"run.measure_steps": 100_000_000})
    sim = granlift.Simulation(cfg)
    sim.step(1)
    print("started", flush=True)
    try:
        sim.run(progress=False)
    except KeyboardInterrupt:
        sim.save(sys.argv[1])
        print("interrupted", sim.steps, flush=True)
        sys.exit(0)
    print("not interrupted", flush=True)
    sys.exit(1)
    """
)


def test_sigint_raises_keyboard_interrupt_with_a_whole_state(tmp_path):
    ck = tmp_path / "ck.bin"
    p = subprocess.Popen([sys.executable, "-c", CHILD, str(ck)], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "started"
        time.sleep(0.5)
        os.kill(p.pid, signal.SIGINT)
        out, _ = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 0, out
    word, steps = out.split()
    assert word == "interrupted" and int(steps) > 1
    back = granlift.Simulation.restore(ck)
    assert back.steps == int(steps)
    assert back.summary()["interrupted"] is True
    back.step(300)
    ref = granlift.Simulation(small(**{"run.measure_steps": 100_000_000})).step(int(steps) + 300)
    assert np.array_equal(back.positions, ref.positions)
    assert np.array_equal(back.velocities, ref.velocities)
