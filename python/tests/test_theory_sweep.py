"""theory, collide and sweeps: the documents of the binary's --json output, bit for bit;
sweep plan in-process, run and merge through the binary."""

import json

import numpy as np
import pytest

import granlift
from conftest import run_cli, same_bits


def test_theory_is_the_binarys_json(granlift_bin):
    got = granlift.theory(a=10, k=0.5, phi=-0.6, nu=0.2, e=0.9, u=10)
    want = json.loads(run_cli(granlift_bin, "theory", "--a", 10, "--k", 0.5, "--phi", -0.6,
                              "--nu", 0.2, "--e", 0.9, "--u", 10, "--json").stdout)
    same_bits(got, want)
    assert {"lift", "drag"} <= set(got)
    arr = granlift.theory(phi=np.linspace(-1.5, 0, 4))
    assert arr["lift"].shape == (4,)
    assert arr["lift"][1] == granlift.theory(phi=float(np.linspace(-1.5, 0, 4)[1]))["lift"]
    with pytest.raises(ValueError, match="theory at"):
        granlift.theory(k=2.0, phi=0.1)


def test_layer_theory_is_the_binarys_json(granlift_bin):
    for kw, flags in [
        (dict(a=10, k=0.2, phi=-0.6, nu=0.2, e=0.9, u=10, model="layer"), []),
        (dict(a=40, k=0.8, phi=-0.3, nu=0.15, e=0.608, u=10, model="layer", e_grains=0.608,
              mu=0.1), ["--e-grains", 0.608, "--mu", 0.1]),
    ]:
        got = granlift.theory(**kw)
        args = ["theory", "--model", "layer"]
        for key in ("a", "k", "phi", "nu", "e", "u"):
            args += [f"--{key}", kw[key]]
        want = json.loads(run_cli(granlift_bin, *args, *flags, "--json").stdout)
        same_bits(got, want)
        assert got["model"] == "layer" and list(got) == list(want)
    # The layer model predicts less lift than the dilute theory (grains deposited in the layer
    # do not rebound).
    dilute = granlift.theory(a=10, k=0.8, phi=-0.785, enlarged=True)
    layer = granlift.theory(a=10, k=0.8, phi=-0.785, model="layer")
    assert 0 < layer["lift"] < dilute["lift"]
    arr = granlift.theory(phi=np.linspace(-1.5, 0, 4), model="layer", e_grains=0.7)
    assert arr["lift"].shape == (4,) and arr["separation_ad"].dtype == float
    assert arr["lift"][2] == granlift.theory(phi=float(np.linspace(-1.5, 0, 4)[2]),
                                             model="layer", e_grains=0.7)["lift"]
    with pytest.raises(ValueError, match="layer model only"):
        granlift.theory(phi=-0.5, mu=0.1)
    with pytest.raises(ValueError, match="unknown theory model"):
        granlift.theory(phi=-0.5, model="shock")
    with pytest.raises(ValueError, match="e_grains"):
        granlift.theory(phi=-0.5, model="layer", e_grains=1.5)
    with pytest.raises(ValueError, match="densest packing"):
        granlift.theory(phi=-0.5, model="layer", nu=0.95)
    with pytest.raises(ValueError, match="packing fraction"):
        granlift.theory(phi=-0.5, model="layer", nu=0.85)


def test_collide_is_the_binarys_json(granlift_bin):
    got = granlift.collide(e=0.9, against="obstacle", law="hooke")
    want = json.loads(run_cli(granlift_bin, "collide", "--e", 0.9, "--against", "obstacle",
                              "--json").stdout)
    same_bits(got, want)
    with pytest.raises(ValueError, match="unknown contact law"):
        granlift.collide(law="nope")


SWEEP = """
seeds = 2
[base]
system = { n = 200, lx = 30.0, ly = 30.0, seed = 3 }
obstacle = { a = 3.0 }
run = { thermal_steps = 100, measure_steps = 400, block = 100 }
[axes]
"obstacle.phi" = [-0.6, -0.3]
"""


def test_sweep_plan_run_merge(granlift_bin, tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(SWEEP)
    p = granlift.sweep.plan(f)
    assert len(p["points"]) == 2 and len(p["tasks"]) == 4
    t = p["tasks"][0]
    cfg = granlift.Config.from_dict(t["config"])
    assert cfg["obstacle.phi"] == -0.6 and cfg["system.seed"] == t["seed"]
    granlift.sweep.run(f, tmp_path / "sw", jobs=1)
    table = granlift.sweep.merge(tmp_path / "sw", pandas=False)
    assert isinstance(table, dict) and len(table["lift_mean"]) == 2
    assert table["obstacle.phi"].tolist() == [-0.6, -0.3]
    # a task's run from Python gives the bits the sweep recorded
    run = json.loads((tmp_path / "sw" / "runs" / t["name"] / "summary.json").read_text())
    sim = granlift.Simulation(cfg).run(progress=False)
    assert sim.summary()["lift"] == run["lift"]
    pd = pytest.importorskip("pandas")
    df = granlift.sweep.merge(tmp_path / "sw")
    assert isinstance(df, pd.DataFrame) and list(df["lift_mean"]) == table["lift_mean"].tolist()


def test_bad_sweep_file(tmp_path, granlift_bin):
    """Rejected with the binary's message: the error and its causes (here the base
    configuration's), joined as `granlift sweep plan` prints them."""
    from conftest import cli_error

    f = tmp_path / "s.toml"
    for text in ("seeds = 0\n", "seeds = 1\n[base]\nobstacle = { a = -1.0 }\n"):
        f.write_text(text)
        want = cli_error(granlift_bin, "sweep", "plan", f)
        with pytest.raises(granlift.ConfigError) as e:
            granlift.sweep.plan(f)
        assert str(e.value) == want
    assert "obstacle.a" in want
