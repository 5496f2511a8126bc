"""save/restore and pickling continue bit for bit; the file is the one `granlift run
--resume DIR` reads as DIR/checkpoint.bin; a damaged file is refused."""

import json
import pickle

import numpy as np
import pytest

import granlift
from conftest import run_cli, same_bits, small, strip_wall


def test_save_restore_and_pickle_continue_bit_for_bit(tmp_path):
    cfg = small()
    whole = granlift.Simulation(cfg).run(progress=False)
    sim = granlift.Simulation(cfg).step(555)
    sim.save(tmp_path / "ck.bin")
    back = granlift.Simulation.restore(tmp_path / "ck.bin")
    assert back.steps == 555
    assert np.array_equal(back.positions, sim.positions)
    pickled = pickle.loads(pickle.dumps(sim))
    for s in (back, pickled):
        s.run(progress=False)
        same_bits(strip_wall(s.summary()), strip_wall(whole.summary()))


def test_the_binary_resumes_a_python_checkpoint(granlift_bin, tmp_path):
    cfg = small(**{"output.snapshot": True})
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    sim = granlift.Simulation(cfg).step(700)
    sim.save(run_dir)  # run/checkpoint.bin
    run_cli(granlift_bin, "run", "--quiet", "--resume", run_dir)
    cli = json.loads((run_dir / "summary.json").read_text())
    sim.run(progress=False)
    same_bits(strip_wall(sim.summary()), strip_wall(cli))
    assert sim.summary()["config"]["output"]["snapshot"] is True


def test_damaged_checkpoints_are_refused(tmp_path):
    sim = granlift.Simulation(small()).step(10)
    p = tmp_path / "ck.bin"
    sim.save(p)
    good = p.read_bytes()
    # A flip in the payload, in the magic, in the length; a truncation.
    for at, why in [(len(good) // 2, "checksum mismatch"), (0, "wrong magic"), (13, "length")]:
        data = bytearray(good)
        data[at] ^= 0xFF
        p.write_bytes(bytes(data))
        with pytest.raises(granlift.ConfigError, match=f"damaged or truncated: .*{why}"):
            granlift.Simulation.restore(p)
    p.write_bytes(good[: len(good) - 1])
    with pytest.raises(granlift.ConfigError, match="damaged or truncated: length"):
        granlift.Simulation.restore(p)
    p.write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError):
        granlift.Simulation.restore(p)
