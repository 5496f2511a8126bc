"""Observers in Python: fed batched numpy arrays, they see what the engine's own
measurements see, and they change no bit of the run."""

import numpy as np
import pytest

import granlift
from conftest import same_bits, small, strip_wall


class Everything(granlift.Observer):
    every = 100

    def __init__(self):
        self.obstacle, self.pairs, self.walls, self.blocks, self.steps = [], [], [], [], []

    def on_obstacle_contacts(self, c):
        self.obstacle.append(c)

    def on_pair_contacts(self, c):
        self.pairs.append(c)

    def on_wall_contacts(self, c):
        self.walls.append(c)

    def on_block(self, b):
        self.blocks.append(b)

    def on_step(self, s):
        self.steps.append(s["step"])


def cat(batches, key):
    return np.concatenate([b[key] for b in batches]) if batches else np.array([])


def test_observers_see_what_the_engine_measures_and_change_nothing():
    cfg = small(**{"flow.boundary_y": "walls"})
    plain = granlift.Simulation(cfg).run(progress=False)
    obs = Everything()
    blocks = []
    sim = granlift.Simulation(cfg).run(progress=False, observers=[obs, blocks.append])
    same_bits(strip_wall(sim.summary()), strip_wall(plain.summary()))
    assert np.array_equal(sim.positions, plain.positions)
    # on_step every 100 steps
    assert obs.steps == list(range(100, 1201, 100))
    # a block's mean force is forces.csv's row
    f = sim.forces()
    assert [b["end_step"] for b in obs.blocks] == f["step"].tolist()
    assert [b["lift"] for b in obs.blocks] == f["lift"].tolist()
    assert [b["drag"] for b in blocks] == f["drag"].tolist()  # a plain callable: on_block
    # the obstacle contacts of the measured steps are those the profiles counted
    step = cat(obs.obstacle, "step")
    assert np.all(np.diff(step) >= 0)
    measured = step > cfg["run.thermal_steps"]
    assert measured.sum() == sim.profiles()["contacts"].sum() > 0
    # pairs named by identities i < j; walls with their flag
    i, j = cat(obs.pairs, "i"), cat(obs.pairs, "j")
    assert len(i) > 0 and np.all(i < j)
    assert len(cat(obs.walls, "grain")) > 0
    assert set(obs.walls[0]) >= {"step", "grain", "upper", "overlap", "fx", "fy", "sliding"}


def test_an_observer_error_stops_the_run_and_is_raised():
    class Boom:
        every = 10

        def on_step(self, s):
            if s["step"] == 300:
                raise ZeroDivisionError("boom")

    sim = granlift.Simulation(small())
    with pytest.raises(ZeroDivisionError, match="boom"):
        sim.run(progress=False, observers=[Boom()])
    assert sim.steps == 300
    sim.run(progress=False)  # and it continues
    assert sim.finished


def test_every_helper():
    seen = []
    granlift.Simulation(small()).step(50, observers=[granlift.every(25, lambda s: seen.append(s["step"]))])
    assert seen == [25, 50]
    with pytest.raises(ValueError):
        granlift.every(0, print)
    # up to exactly the end of the thermalisation, then across the measurement, then past
    # the end: the same rule, every K steps after the step
    seen.clear()
    sim = granlift.Simulation(small())
    sim.step(200, observers=[granlift.every(50, lambda s: seen.append(s["step"]))])
    sim.run(progress=False, observers=[granlift.every(250, lambda s: seen.append(s["step"]))])
    sim.run(steps=100, progress=False, observers=[granlift.every(50, lambda s: seen.append(s["step"]))])
    assert seen == [50, 100, 150, 200, 250, 500, 750, 1000, 1250, 1300]


def test_progress_is_quiet_off_a_terminal(capsys):
    """The plain progress line is for a terminal: captured (as in a log or a pipe) a run
    prints nothing on standard error, as the binary does."""
    try:
        import tqdm  # noqa: F401

        pytest.skip("tqdm draws the bar itself")
    except ImportError:
        pass
    granlift.Simulation(small()).run()
    assert "steps" not in capsys.readouterr().err
