"""Configurations: built from keywords, dicts and files as the binary reads them, and
rejected with the binary's messages, naming the key as docs/config.md spells it."""

import json
import pickle

import pytest

import granlift
from conftest import cli_error, small


def test_defaults_and_overrides():
    c = granlift.Config()
    assert c["obstacle.a"] == 10.0 and c["system.n"] == 2500
    c = granlift.Config(obstacle={"a": 10, "phi": -0.785}, **{"run.measure_steps": 10_000})
    assert c["obstacle.phi"] == -0.785 and c["run.measure_steps"] == 10_000
    assert c["obstacle.k"] == 0.8  # the rest of the section keeps its defaults
    d = c.to_dict()
    assert set(d) >= {"system", "obstacle", "contact", "flow", "run", "output"}
    assert granlift.Config.from_dict(d) == c
    assert c.replace(**{"obstacle.a": 5.0})["obstacle.a"] == 5.0
    assert pickle.loads(pickle.dumps(c)) == c


def test_from_file_toml_and_json(tmp_path):
    t = tmp_path / "run.toml"
    t.write_text("[obstacle]\na = 6.0\nphi = -0.5\n[run]\nmeasure_steps = 3000\n")
    j = tmp_path / "run.JSON"
    j.write_text(json.dumps({"obstacle": {"a": 6.0, "phi": -0.5}, "run": {"measure_steps": 3000}}))
    a, b = granlift.Config.from_file(t), granlift.Config.from_file(j)
    assert a == b and a["obstacle.a"] == 6.0
    assert granlift.Config.from_file(t, **{"obstacle.a": 7.0})["obstacle.a"] == 7.0


@pytest.mark.parametrize(
    "sets",
    [
        ["obstacle.a=-1"],
        ["system.n=0"],
        ["run.dt=0"],
        ["contact.mu=-0.5"],
        ["obstacle.k=2"],
        ["obstacle.nosuchkey=1"],
        ["flow.boundary_y=sideways"],
    ],
)
def test_errors_are_the_binary_messages(granlift_bin, sets):
    """The same bad value gives the same message as `granlift run --set` (granlift: error: …)."""
    want = cli_error(granlift_bin, "run", "--quiet", "--out", "/nonexistent/never", *sum((["--set", s] for s in sets), []))
    overrides = {}
    for s in sets:
        k, v = s.split("=", 1)
        try:
            overrides[k] = json.loads(v)
        except ValueError:
            overrides[k] = v
    with pytest.raises(ValueError) as e:
        granlift.Config(**overrides)
    assert isinstance(e.value, granlift.ConfigError)
    assert str(e.value) == want


def test_file_errors(tmp_path, granlift_bin):
    missing = tmp_path / "none.toml"
    with pytest.raises(OSError, match="cannot read config"):
        granlift.Config.from_file(missing)
    bad = tmp_path / "bad.toml"
    bad.write_text("[obstacle]\nphi = nan\n")
    want = cli_error(granlift_bin, "run", "--quiet", "--config", bad, "--out", tmp_path / "o")
    with pytest.raises(granlift.ConfigError) as e:
        granlift.Config.from_file(bad)
    assert str(e.value) == want and "obstacle.phi" in want
    js = tmp_path / "bad.json"
    js.write_text("{")
    want = cli_error(granlift_bin, "run", "--quiet", "--config", js, "--out", tmp_path / "o")
    with pytest.raises(granlift.ConfigError) as e:
        granlift.Config.from_file(js)
    assert str(e.value) == want


def test_unphysical_is_refused_unless_allowed():
    cfg = small(**{"flow.u": 100.0, "run.dt": 0.002})  # drift 0.22 d per step
    assert any(sev == "unphysical" for sev, _, _ in cfg.sanity())
    with pytest.raises(granlift.ConfigError, match="hard sanity limit"):
        granlift.Simulation(cfg)
    with pytest.warns(RuntimeWarning):
        granlift.Simulation(cfg, allow_unphysical=True)
