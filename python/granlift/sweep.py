"""Sweeps (docs/sweeps.md): a base configuration, axes of config keys and the values each
takes, and an ensemble of runs at every grid point.

- :func:`plan` reads a sweep file in-process (the library's own reader and validation) and
  returns its grid points and tasks.
- :func:`run` and :func:`merge` work on a sweep *directory*, whose layout (claims, partial
  runs, failures, the merged table) belongs to the ``granlift`` binary: they call it
  (``granlift sweep run`` / ``granlift sweep merge``), found as ``$GRANLIFT_BIN``, else
  ``granlift`` on ``PATH`` (``cargo install --path crates/cli`` puts it there). The
  directories are the same whichever program made them.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import tempfile
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _granlift

PathLike = Union[str, "os.PathLike[str]"]

__all__ = ["plan", "run", "merge", "binary"]


def plan(path: PathLike) -> Dict[str, List[Dict[str, Any]]]:
    """The grid points and the tasks of the sweep file ``path`` (TOML, or JSON by the
    extension ``.json``), as ``granlift sweep plan`` lists them: ``{"points": [...], "tasks":
    [...]}``; each task has ``id``, ``name``, ``grid``, ``point``, ``point_name``, ``member``,
    ``seed``, ``params`` and ``config`` (the run file: ``granlift.Config.from_dict(t["config"])``
    is its configuration). A rejected file raises ``granlift.ConfigError`` with the binary's
    message."""
    return json.loads(_granlift.sweep_tasks(os.fspath(path)))


def binary() -> str:
    """The ``granlift`` binary :func:`run` and :func:`merge` call: ``$GRANLIFT_BIN``, else
    ``granlift`` on ``PATH``."""
    b = os.environ.get("GRANLIFT_BIN")
    if b:
        return b
    found = shutil.which("granlift")
    if found:
        return found
    raise FileNotFoundError(
        "granlift.sweep.run/merge call the granlift binary: set GRANLIFT_BIN to it or put it "
        "on PATH (cargo install --path crates/cli)"
    )


def _call(args: Sequence[str], quiet: bool) -> None:
    r = subprocess.run([binary(), *args], stdout=subprocess.DEVNULL if quiet else None,
                       stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        msg = r.stderr.strip().splitlines()
        raise RuntimeError(
            f"granlift {' '.join(args)} exited with {r.returncode}: "
            + ("; ".join(msg) if msg else "no message")
        )


def run(path: PathLike, directory: PathLike, *, jobs: Optional[int] = None,
        shard: Optional[str] = None, task: Optional[int] = None, update: bool = False,
        allow_unphysical: bool = False, quiet: bool = True) -> None:
    """Runs the tasks of the sweep file ``path`` into the sweep directory ``directory``
    (``granlift sweep run PATH --out DIRECTORY``); rerun to resume. ``jobs`` runs at once,
    ``shard="I/N"`` or ``task=K`` select tasks. Raises ``RuntimeError`` with the binary's
    message when it fails."""
    args = ["sweep", "run", os.fspath(path), "--out", os.fspath(directory)]
    if jobs is not None:
        args += ["--jobs", str(int(jobs))]
    if shard is not None:
        args += ["--shard", str(shard)]
    if task is not None:
        args += ["--task", str(int(task))]
    if update:
        args.append("--update")
    if allow_unphysical:
        args.append("--allow-unphysical")
    if quiet:
        args.append("--quiet")
    _call(args, quiet)


def _columns(path: str) -> Dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    head, body = rows[0], rows[1:]
    out: Dict[str, np.ndarray] = {}
    for c, name in enumerate(head):
        cells = [r[c] if c < len(r) else "" for r in body]
        try:
            out[name] = np.array([float(x) if x != "" else np.nan for x in cells])
        except ValueError:
            out[name] = np.array(cells, dtype=object)
    return out


def merge(directory: PathLike, *more: PathLike, allow_missing: bool = False,
          out: Optional[PathLike] = None, pandas: Optional[bool] = None) -> Any:
    """The points table of the sweep directory ``directory`` (and of shards ``more`` of the
    same sweep): ``granlift sweep merge`` into ``out`` (a temporary directory when not given),
    then its ``points.csv`` as a ``pandas.DataFrame`` when pandas is installed (or
    ``pandas=True``), else a dict of numpy arrays (numbers as floats, NaN in empty cells;
    text columns as object arrays). The columns are those of docs/sweeps.md, "Merged table"."""
    dirs = [os.fspath(directory), *map(os.fspath, more)]

    def read(table_dir: str) -> Any:
        p = os.path.join(table_dir, "points.csv")
        use_pandas = pandas
        if use_pandas is None:
            try:
                import pandas as _pd  # noqa: F401

                use_pandas = True
            except ImportError:
                use_pandas = False
        if use_pandas:
            import pandas as pd

            return pd.read_csv(p)
        return _columns(p)

    if out is not None:
        args = ["sweep", "merge", *dirs, "--out", os.fspath(out), "--force"]
        if allow_missing:
            args.append("--allow-missing")
        _call(args, True)
        return read(os.fspath(out))
    with tempfile.TemporaryDirectory(prefix="granlift-merge-") as tmp:
        t = os.path.join(tmp, "table")
        args = ["sweep", "merge", *dirs, "--out", t]
        if allow_missing:
            args.append("--allow-missing")
        _call(args, True)
        return read(t)
