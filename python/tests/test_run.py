"""The same configuration gives the same bits from Python as from the binary: summary.json
key by key (the wall-time keys aside) and the tables of forces.csv, fields.csv,
profiles.csv; and however a run is cut into calls."""

import csv
import json
import math

import numpy as np
import pytest

import granlift
from conftest import run_cli, same_bits, small, strip_wall


def cli_run(binary, cfg, tmp_path, name="cli"):
    f = tmp_path / f"{name}.json"
    f.write_text(cfg.to_json())
    out = tmp_path / name
    run_cli(binary, "run", "--quiet", "--config", f, "--out", out)
    return out


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {h: [r[i] for r in rows[1:]] for i, h in enumerate(rows[0])}


def same_column(py, cells, name):
    assert len(py) == len(cells), name
    for i, (a, c) in enumerate(zip(py.tolist(), cells)):
        if c == "":
            assert math.isnan(a), f"{name}[{i}]: {a} vs empty"
        else:
            assert float(a) == float(c), f"{name}[{i}]: {a!r} vs {c}"


@pytest.mark.parametrize(
    "overrides",
    [
        {},
        {"obstacle.phi": -0.3, "flow.boundary_y": "walls", "contact.law": "hooke_history"},
        {"obstacle.shape": "rectangle", "run.ballistic": True},
    ],
    ids=["small", "walls-history", "rectangle-ballistic"],
)
def test_bit_identical_with_the_binary(granlift_bin, tmp_path, overrides):
    cfg = small(**overrides)
    out = cli_run(granlift_bin, cfg, tmp_path)
    cli = json.loads((out / "summary.json").read_text())
    sim = granlift.Simulation(cfg).run(progress=False)
    py = sim.summary()
    assert py["steps"] == cfg["run.thermal_steps"] + cfg["run.measure_steps"]
    same_bits(strip_wall(py), strip_wall(cli))
    f = read_csv(out / "forces.csv")
    for k, col in sim.forces().items():
        same_column(col, f[k], f"forces.{k}")
    f = read_csv(out / "fields.csv")
    for k, col in sim.fields().items():
        same_column(col, f[k], f"fields.{k}")
    f = read_csv(out / "profiles.csv")
    for k, col in sim.profiles().items():
        same_column(col, f[k], f"profiles.{k}")


def test_cut_into_calls_gives_the_same_bits():
    cfg = small()
    whole = granlift.Simulation(cfg).run(progress=False)
    cut = granlift.Simulation(cfg)
    for n in (1, 7, 192, 1, 999):
        cut.step(n)
    assert cut.steps == 1200 and cut.finished
    # Chunks ended by the clock (here: after every step) too.
    clock = granlift.Simulation(cfg)
    while not clock._sim.finished:
        clock._sim.advance(None, 0.0, [])
    for s in (cut, clock):
        same_bits(strip_wall(s.summary()), strip_wall(whole.summary()))
        assert np.array_equal(s.positions, whole.positions)


def test_run_past_the_end_moves_on_unmeasured():
    sim = granlift.Simulation(small()).run(progress=False)
    before = sim.summary()
    sim.run(steps=50, progress=False)
    assert sim.steps == 1250
    after = sim.summary()
    assert after["measured_steps"] == before["measured_steps"]


def test_state_copies():
    sim = granlift.Simulation(small(**{"run.reorder": True})).run(progress=False)
    p, v, w, ids = sim.positions, sim.velocities, sim.omega, sim.ids
    n = small()["system.n"]
    assert p.shape == (n, 2) and v.shape == (n, 2) and w.shape == (n,)
    assert np.array_equal(ids, np.arange(n))
    p[0, 0] = -1.0  # a copy: the simulation is not changed
    assert sim.positions[0, 0] != -1.0


def test_summary_html_and_tables():
    sim = granlift.Simulation(small()).run(progress=False)
    s = sim.summary()
    assert "<table>" in s._repr_html_() and "lift" in s._repr_html_()
    t = sim.forces()
    assert len(t["lift"]) == s["lift"]["n_blocks"]
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError):
            t.to_pandas()
    else:
        df = sim.profiles().to_pandas()
        assert list(df.columns) == list(sim.profiles())
        assert len(sim.fields().to_pandas()) == len(sim.fields()["ix"])


def test_progress_line_without_tqdm(capsys):
    granlift.Simulation(small()).run(progress=True)
    # tqdm or the plain line: something on standard error, nothing on standard output
    out, err = capsys.readouterr()
    assert out == ""


def test_snapshot_png():
    pytest.importorskip("matplotlib")
    png = granlift.Simulation(small()).step(10)._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_engine_errors_do_not_abort():
    """A bad value never reaches the engine as a panic: it is a ValueError."""
    for bad in ({"system.n": -1}, {"obstacle.phi": "left"}, {"run.dt": float("nan")},
                {"obstacle.shape": "polygon", "obstacle.vertices": [[0, 0], [1, 0]]}):
        with pytest.raises(ValueError):
            granlift.Simulation(small(**bad))
