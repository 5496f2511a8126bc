"""Fixtures of the granlift Python tests: a small configuration, the ``granlift`` binary (for
the tests that compare with it: ``$GRANLIFT_BIN``, else the repository's
target/release/granlift, built by ``cargo build --release -p granlift-cli``) and a helper
that runs it."""

import json
import os
import subprocess
from pathlib import Path

import pytest

import granlift

REPO = Path(__file__).resolve().parents[2]


def small(**overrides):
    """300 grains, 1200 steps (200 unmeasured), 4 blocks: a fraction of a second."""
    return granlift.Config.small(**overrides)


@pytest.fixture(scope="session")
def granlift_bin():
    b = os.environ.get("GRANLIFT_BIN") or str(REPO / "target" / "release" / "granlift")
    if not Path(b).is_file():
        pytest.fail(
            f"the granlift binary is not at {b}: cargo build --release -p granlift-cli, or set GRANLIFT_BIN"
        )
    os.environ["GRANLIFT_BIN"] = b
    return b


def run_cli(binary, *args, check=True):
    r = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"granlift {' '.join(map(str, args))}: {r.returncode}\n{r.stderr}")
    return r


def cli_error(binary, *args):
    """The message the binary prints after `granlift: error: `."""
    r = run_cli(binary, *args, check=False)
    assert r.returncode == 2, r
    line = [l for l in r.stderr.splitlines() if l.startswith("granlift: error: ")]
    assert line, r.stderr
    return r.stderr.split("granlift: error: ", 1)[1].rstrip("\n")


# Keys of summary.json that measure wall time, not physics.
WALL_KEYS = {("perf", "wall_seconds"), ("perf", "ns_per_particle_step")}


def strip_wall(doc):
    doc = json.loads(json.dumps(doc))
    for a, b in WALL_KEYS:
        doc[a].pop(b, None)
    return doc


def same_bits(a, b, path="summary"):
    """Key by key, values bit-identical (floats compared by their repr, NaN equal to NaN)."""
    assert type(a) is type(b) or {type(a), type(b)} <= {int, float}, f"{path}: {a!r} vs {b!r}"
    if isinstance(a, dict):
        assert list(a) == list(b), f"{path}: keys {list(a)} vs {list(b)}"
        for k in a:
            same_bits(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), f"{path}: lengths {len(a)} vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            same_bits(x, y, f"{path}[{i}]")
    elif isinstance(a, float):
        assert repr(a) == repr(float(b)), f"{path}: {a!r} vs {b!r}"
    else:
        assert a == b, f"{path}: {a!r} vs {b!r}"
