"""Zero-copy views: the engine's own storage, read-only, in storage order with the ids
beside, valid only inside the with-block; while arrays from one live the simulation does
not step (their memory would change under them)."""

import gc

import numpy as np
import pytest

import granlift
from conftest import small


def sorted_sim():
    # Two threads with reordering: the storage order differs from the identity order.
    sim = granlift.Simulation(small(**{"run.threads": 2, "run.reorder": True}))
    sim.run(progress=False)
    return sim


def test_view_matches_the_copies_through_the_ids():
    sim = sorted_sim()
    pos = sim.positions
    with sim.view() as s:
        ids = s.ids
        x, y = s.x, s.y
        assert not x.flags.writeable and not x.flags.owndata
        assert not np.array_equal(ids, np.arange(len(ids))), "storage order expected to differ"
        assert np.array_equal(pos[ids, 0], x) and np.array_equal(pos[ids, 1], y)
        with pytest.raises(ValueError):
            x[0] = 1.0
        # zero-copy: two reads of one field are the same memory
        assert s.x.__array_interface__["data"][0] == x.__array_interface__["data"][0]
        del x, y, ids


def test_closed_view_raises_and_live_arrays_block_stepping():
    sim = sorted_sim()
    with sim.view() as s:
        with pytest.raises(RuntimeError, match="view is open"):
            sim.step(1)
        kept = s.vx
    with pytest.raises(RuntimeError, match="closed"):
        s.x
    assert not s.is_open
    with pytest.raises(RuntimeError, match="still referenced"):
        sim.step(1)
    before = kept.copy()
    del kept, s
    gc.collect()
    sim.step(1)  # free again
    assert sim.steps == 1201
    assert before.shape == (small()["system.n"],)
