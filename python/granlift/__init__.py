"""granlift from Python: a granular stream of soft frictional disks past a fixed tilted
obstacle, its lift and drag from discrete-element simulation and from the dilute-stream theory.

The same configuration gives the same bits here as from the ``granlift`` binary and from
Rust: every number comes from the compiled engine (``granlift._granlift``); this module adds
the Pythonic surface (dicts, numpy arrays, progress bars, observers, pandas). Units are the
engine's (docs/conventions.md): disk diameter d = 1, mass m = 1; the stream moves along +x;
lift is the force on the obstacle along +y, drag along +x.

Quick start::

    import granlift
    cfg = granlift.Config(obstacle={"a": 4.0, "phi": -0.6},
                          **{"system.n": 300, "run.measure_steps": 1000})
    sim = granlift.Simulation(cfg)
    sim.run()
    s = sim.summary()            # the keys and numbers of summary.json
    print(s["lift"]["mean"], s["theory"]["lift"])

docs/python.md documents the whole API.
"""

from __future__ import annotations

import json
import os
import sys
import time
import warnings
from typing import Any, Callable, Dict, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _granlift
from ._granlift import CHECKPOINT_VERSION, INERTIA, MASS, RADIUS, ConfigError

__all__ = [
    "Config",
    "ConfigError",
    "Simulation",
    "View",
    "Summary",
    "Table",
    "Observer",
    "every",
    "theory",
    "collide",
    "sweep",
    "RADIUS",
    "MASS",
    "INERTIA",
    "CHECKPOINT_VERSION",
    "__version__",
]

__version__: str = _granlift.__version__

PathLike = Union[str, "os.PathLike[str]"]


# ---------------------------------------------------------------------------------------------
# Configuration


def _merge(doc: Dict[str, Any], sections: Mapping[str, Any]) -> Dict[str, Any]:
    """Merges keyword overrides into a document tree: ``section={...}`` merges that table,
    ``"section.key": value`` sets one key (the dotted names of docs/config.md)."""
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in doc.items()}
    for name, value in sections.items():
        if "." in name:
            section, key = name.split(".", 1)
            if not section or not key or "." in key:
                raise ConfigError(
                    f"invalid override `{name}`: expected section.key"
                )
            table = out.setdefault(section, {})
            if not isinstance(table, dict):
                raise ConfigError(
                    f"invalid override `{name}`: that section is not a table"
                )
            table[key] = value
        elif isinstance(value, Mapping):
            table = out.setdefault(name, {})
            if not isinstance(table, dict):
                raise ConfigError(
                    f"invalid override `{name}`: that section is not a table"
                )
            table.update(value)
        else:
            out[name] = value
    return out


def _plain(v: Any) -> Any:
    """numpy scalars and arrays as JSON-able Python values (floats keep their bits)."""
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    raise TypeError(f"{type(v).__name__} is not a configuration value")


class Config:
    """A validated run configuration: the engine's sections ``system``, ``obstacle``,
    ``contact``, ``flow``, ``run`` and the output switches ``output`` (docs/config.md).

    ``Config(**overrides)`` starts from the defaults; ``Config.from_file(path)`` reads a TOML
    file (JSON by the extension ``.json``) as ``granlift run --config`` does;
    ``Config.from_dict(d)`` a document tree. Overrides are sections as dicts
    (``obstacle={"a": 10, "phi": -0.785}``) or dotted keys (``**{"run.measure_steps": 10_000}``).
    A rejected value raises :class:`ConfigError` (a ``ValueError``) with the binary's message,
    naming the key as docs/config.md spells it.
    """

    __slots__ = ("_inner", "_doc")

    def __init__(self, **overrides: Any) -> None:
        self._set(_merge({}, overrides))

    def _set(self, doc: Dict[str, Any]) -> None:
        text = json.dumps(doc, default=_plain, allow_nan=True)
        self._inner = _granlift.Config.from_json(text)
        self._doc = doc

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], **overrides: Any) -> "Config":
        """The configuration of the document tree ``d`` (as a run file's TOML or JSON holds
        it), with ``overrides`` applied."""
        if not isinstance(d, Mapping):
            raise TypeError("Config.from_dict takes a dict of sections")
        self = cls.__new__(cls)
        self._set(_merge(dict(d), overrides))
        return self

    @classmethod
    def from_file(cls, path: PathLike, **overrides: Any) -> "Config":
        """The configuration of the run file ``path`` (TOML, or JSON by the extension
        ``.json``), with ``overrides`` applied, as ``granlift run --config PATH --set ...``
        reads it (``OSError`` when it cannot be read)."""
        doc = json.loads(_granlift.read_config_document(os.fspath(path)))
        if not isinstance(doc, dict):
            raise ConfigError("invalid config: the document is not a table")
        return cls.from_dict(doc, **overrides)

    @classmethod
    def small(cls, **overrides: Any) -> "Config":
        """A small configuration (300 grains, a = 4, 1200 steps: about a second), the
        engine's ``Config::small()``, with ``overrides``."""
        return cls.from_dict(_SMALL, **overrides)

    def replace(self, **overrides: Any) -> "Config":
        """A copy with ``overrides`` applied."""
        return Config.from_dict(self._doc, **overrides)

    def to_dict(self, resolved: bool = False) -> Dict[str, Any]:
        """Every key with its value, defaults included; ``resolved`` fills in the defaults
        that depend on other keys, as summary.json's ``config`` records them."""
        return json.loads(
            self._inner.resolved_json() if resolved else self._inner.to_json()
        )

    def __getitem__(self, dotted: str) -> Any:
        """A value by its dotted name, e.g. ``cfg["obstacle.phi"]``."""
        section, _, key = dotted.partition(".")
        d = self.to_dict()
        try:
            return d[section][key] if key else d[section]
        except (KeyError, TypeError):
            raise KeyError(dotted) from None

    def sanity(self) -> list:
        """The sanity checks before a run (docs/model.md): ``(severity, code, message)``."""
        return self._inner.sanity()

    def to_json(self) -> str:
        """The document tree as JSON (a run file ``granlift run --config x.json`` reads)."""
        return self._inner.to_json()

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Config) and self._inner == other._inner

    def __repr__(self) -> str:
        return f"granlift.Config.from_dict({self.to_dict()!r})"

    def __reduce__(self):
        return (Config.from_dict, (self.to_dict(),))


# The engine's Config::small() (crates/engine/src/config.rs), as overrides of the defaults.
_SMALL: Dict[str, Any] = json.loads(_granlift.small_config_json())


# ---------------------------------------------------------------------------------------------
# Tables and summaries


class Table(dict):
    """A table as a dict of equal-length numpy columns (those of the CSV file of the same
    name, docs/outputs.md; NaN where the file has an empty cell)."""

    def to_pandas(self):
        """The table as a ``pandas.DataFrame`` (pandas must be installed)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Table.to_pandas needs pandas: pip install pandas") from e
        return pd.DataFrame(dict(self))

    def __repr__(self) -> str:
        n = len(next(iter(self.values()))) if self else 0
        return f"granlift.Table({n} rows: {', '.join(self)})"


class Summary(dict):
    """summary.json as a dict (the same keys and numbers as the file ``granlift run``
    writes), shown as a table in Jupyter."""

    def _repr_html_(self) -> str:
        import html

        def est(e: Any) -> str:
            if not isinstance(e, dict) or e.get("mean") is None:
                return "n/a"
            sem = e.get("sem")
            return f"{e['mean']:.4g} ± {sem:.2g}" if sem is not None else f"{e['mean']:.4g}"

        rows = []
        for k in ("lift", "drag", "lift_normal", "lift_tangential", "drag_normal",
                  "drag_tangential"):
            if k in self:
                th = (self.get("theory") or {}).get(k)
                rows.append((k, est(self[k]), "" if th is None else f"{th:.4g}"))
        nu = self.get("upstream_area_fraction")
        rows.append(("upstream ν", "n/a" if nu is None else f"{nu:.4f}", ""))
        rows.append(("steps (measured)", f"{self.get('steps')} ({self.get('measured_steps')})", ""))
        rows.append(("valid", str(self.get("valid")), ""))
        if self.get("interrupted"):
            rows.append(("interrupted", "True", ""))
        body = "".join(
            f"<tr><td>{html.escape(a)}</td><td>{html.escape(b)}</td><td>{html.escape(c)}</td></tr>"
            for a, b, c in rows
        )
        note = self.get("theory_note")
        foot = f"<p><i>{html.escape(note)}</i></p>" if note else ""
        return (
            "<table><thead><tr><th>granlift run</th><th>measured (± s.e.m.)</th>"
            f"<th>theory at measured ν</th></tr></thead><tbody>{body}</tbody></table>{foot}"
        )


# ---------------------------------------------------------------------------------------------
# Observers

_KINDS = {"on_obstacle_contacts": 1, "on_pair_contacts": 2, "on_wall_contacts": 4}


class Observer:
    """Base class of a Python observer (subclassing is optional: any object with some of
    these methods works). Every hook receives batched numpy arrays, so a measurement costs
    one Python call per batch, not one per contact:

    - ``on_obstacle_contacts(c)``, ``on_pair_contacts(c)``, ``on_wall_contacts(c)``: a dict of
      equal-length arrays, one row per contact-step (columns in docs/python.md); delivered
      when a force block closes, every 65536 records, and at the end of each run call;
    - ``on_block(b)``: when a force block of ``run.block`` measured steps closes (its mean
      force, ``lift``, ``drag``, ``index``, ``end_step``);
    - ``on_step(s)``: every ``every`` steps (class or instance attribute, default 1), with the
      step, whether it is measured, the obstacle force and the grains (identity order).

    Define only the hooks you need: an undefined one costs nothing.
    """

    every: int = 1


class _Every:
    def __init__(self, k: int, fn: Callable[[dict], Any]) -> None:
        self.every = int(k)
        self._fn = fn

    def on_step(self, s: dict) -> None:
        self._fn(s)


class _OnBlock:
    def __init__(self, fn: Callable[[dict], Any]) -> None:
        self._fn = fn

    def on_block(self, b: dict) -> None:
        self._fn(b)


def every(k: int, fn: Callable[[dict], Any]) -> Any:
    """An observer calling ``fn(step)`` every ``k`` steps (``on_step``)."""
    if int(k) < 1:
        raise ValueError(f"every: k = {k}: must be at least 1")
    return _Every(k, fn)


def _spec(obs: Any) -> tuple:
    if not any(hasattr(obs, m) for m in ("on_step", "on_block", *_KINDS)) and callable(obs):
        obs = _OnBlock(obs)
    kinds = 0
    for m, bit in _KINDS.items():
        if callable(getattr(obs, m, None)):
            kinds |= bit
    has_step = callable(getattr(obs, "on_step", None))
    k = int(getattr(obs, "every", 1) or 0) if has_step else 0
    if k < 0:
        raise ValueError(f"observer every = {k}: must be at least 0")
    return (obs, k, kinds, callable(getattr(obs, "on_block", None)))


# ---------------------------------------------------------------------------------------------
# Simulation


class _Progress:
    """tqdm when installed, a plain line on standard error otherwise; the plain line only
    when standard error is a terminal (quiet in logs and pipes, as the binary is)."""

    def __init__(self, total: int, initial: int, show: bool) -> None:
        self._bar = None
        self._show = show
        self._total, self._n, self._last = total, initial, 0.0
        if not show:
            return
        try:
            from tqdm.auto import tqdm

            self._bar = tqdm(total=total, initial=initial, unit="step", unit_scale=True)
        except ImportError:
            self._bar = None
            isatty = getattr(sys.stderr, "isatty", None)
            self._show = bool(isatty and isatty())

    def update(self, k: int) -> None:
        self._n += k
        if not self._show:
            return
        if self._bar is not None:
            self._bar.update(k)
            return
        now = time.monotonic()
        if now - self._last >= 0.5:
            self._last = now
            sys.stderr.write(f"\rgranlift: {self._n}/{self._total} steps")
            sys.stderr.flush()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        elif self._show and self._last:
            sys.stderr.write(f"\rgranlift: {self._n}/{self._total} steps\n")
            sys.stderr.flush()


class Simulation:
    """One run of a configuration: ``Simulation(config)`` places the grains (refused past a
    hard sanity limit unless ``allow_unphysical=True``; warnings go to :mod:`warnings`).

    ``run()`` does the configured run (``run.thermal_steps`` unmeasured, then
    ``run.measure_steps`` measured) from where it stands, with the GIL released; ``step(n)``
    takes ``n`` steps of it. A Ctrl-C stops after the current step with ``KeyboardInterrupt``,
    the state whole: ``run()`` again continues to the bits of an uninterrupted run.
    """

    def __init__(self, config: Union[Config, Mapping[str, Any]], *,
                 allow_unphysical: bool = False) -> None:
        if isinstance(config, Mapping):
            config = Config.from_dict(config)
        if not isinstance(config, Config):
            raise TypeError("Simulation(config) takes a granlift.Config or a dict")
        for sev, code, msg in config.sanity():
            warnings.warn(f"granlift: {sev} ({code}): {msg}", RuntimeWarning, stacklevel=2)
        self._sim = _granlift.Simulation(config._inner, allow_unphysical)

    @classmethod
    def _of(cls, inner: Any) -> "Simulation":
        self = cls.__new__(cls)
        self._sim = inner
        return self

    # -- stepping --------------------------------------------------------------------------

    def _go(self, steps: Optional[int], progress: bool, observers: Sequence[Any]) -> int:
        specs = [_spec(o) for o in observers]
        if steps is not None and steps < 0:
            raise ValueError(f"steps = {steps}: must be at least 0")
        total = self._sim.total_steps
        done0 = self._sim.steps
        want = (total - done0) if steps is None else steps
        bar = _Progress(total if steps is None else done0 + want, done0, progress)
        left = steps
        taken = 0
        try:
            while left is None or left > 0:
                k, finished = self._sim.advance(left, 0.1, specs)
                taken += k
                bar.update(k)
                if left is not None:
                    left -= k
                elif finished:
                    break
                if k == 0:
                    break
        finally:
            bar.close()
        return taken

    def run(self, steps: Optional[int] = None, progress: bool = True,
            observers: Iterable[Any] = ()) -> "Simulation":
        """Runs the configured run to its end (``steps=None``) or ``steps`` more steps of it
        (past its end the grains move on, unmeasured), with ``observers`` watching and a
        progress bar on standard error (tqdm when installed) unless ``progress=False``.
        Returns the simulation."""
        self._go(steps, progress, list(observers))
        return self

    def step(self, n: int = 1, observers: Iterable[Any] = ()) -> "Simulation":
        """Takes ``n`` steps of the configured run (as ``run(steps=n, progress=False)``)."""
        self._go(int(n), False, list(observers))
        return self

    @property
    def steps(self) -> int:
        """Steps taken."""
        return self._sim.steps

    @property
    def total_steps(self) -> int:
        """Steps of the configured run (``run.thermal_steps + run.measure_steps``)."""
        return self._sim.total_steps

    @property
    def finished(self) -> bool:
        """Whether the configured run is complete."""
        return self._sim.finished

    @property
    def config(self) -> Config:
        """The configuration (the one given, validated)."""
        c = Config.__new__(Config)
        c._inner = self._sim.config()
        c._doc = json.loads(c._inner.to_json())
        return c

    # -- results ---------------------------------------------------------------------------

    def summary(self) -> Summary:
        """summary.json as a dict: the keys and numbers of the file ``granlift run`` writes
        for the same configuration (the wall-time keys aside), the theory beside it."""
        text, warning = self._sim.summary_json()
        if warning:
            warnings.warn(f"granlift: summary has no theory block: {warning}", RuntimeWarning,
                          stacklevel=2)
        return Summary(json.loads(text))

    def forces(self) -> Table:
        """The force blocks: the columns of forces.csv (``step``, ``lift``, ``drag``, …)."""
        return Table(self._sim.forces())

    def fields(self) -> Table:
        """The coarse-grained fields: the columns of fields.csv."""
        return Table(self._sim.fields())

    def profiles(self) -> Table:
        """The contact profiles along the obstacle: the columns of profiles.csv."""
        return Table(self._sim.profiles())

    def sanity(self) -> list:
        """The sanity checks of the run so far: ``(severity, code, message)``."""
        return self._sim.sanity()

    @property
    def obstacle_force(self) -> Dict[str, float]:
        """The force on the obstacle at the last force evaluation."""
        return self._sim.obstacle_force()

    # -- state -----------------------------------------------------------------------------

    def state(self) -> Dict[str, np.ndarray]:
        """The grains as copies in identity order (row ``i`` is grain ``i``), full-step
        velocities: ``positions``, ``velocities``, ``forces`` (N, 2), ``omega``, ``torque``."""
        return self._sim.state()

    @property
    def positions(self) -> np.ndarray:
        """Positions (N, 2), a copy, in identity order: row ``i`` is grain ``i``."""
        return self._sim.state()["positions"]

    @property
    def velocities(self) -> np.ndarray:
        """Full-step velocities (N, 2), a copy, in identity order."""
        return self._sim.state()["velocities"]

    @property
    def omega(self) -> np.ndarray:
        """Full-step angular velocities (N,), a copy, in identity order."""
        return self._sim.state()["omega"]

    @property
    def ids(self) -> np.ndarray:
        """The identity of each row of :attr:`positions`, :attr:`velocities` and
        :attr:`omega`: ``0 … N−1``, since the copies are in identity order (the storage order
        changes at rebuilds; ``view().ids`` gives it)."""
        return np.arange(self._sim.state()["omega"].shape[0], dtype=np.uint32)

    def view(self) -> "View":
        """A zero-copy, read-only view of the grains in storage order, valid only inside
        ``with sim.view() as s:`` (``s.x``, ``s.y``, ``s.vx``, ``s.vy``, ``s.omega``, ``s.fx``,
        ``s.fy``, ``s.torque``, ``s.ids``; velocities as stored: half-step). Reading a field
        after the block raises ``RuntimeError``; while arrays taken from it are alive the
        simulation refuses to step."""
        return View(_granlift.View(self._sim))

    # -- checkpoints -----------------------------------------------------------------------

    def save(self, path: PathLike) -> None:
        """Writes a checkpoint: the file ``granlift run --resume DIR`` reads as
        ``DIR/checkpoint.bin`` (the engine's checkpoint with the stepping time and the output
        switches). A directory ``path`` gets ``path/checkpoint.bin``. Written atomically."""
        p = os.fspath(path)
        if os.path.isdir(p):
            p = os.path.join(p, "checkpoint.bin")
        data = self._sim.save_bytes()
        # Named as the binary's temporaries (`.NAME.PID.tmp`), which a resume clears away.
        d, name = os.path.split(p)
        tmp = os.path.join(d, f".{name}.{os.getpid()}.tmp")
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, p)

    @classmethod
    def restore(cls, path: PathLike) -> "Simulation":
        """The simulation saved in ``path``: a file of :meth:`save`, a run directory's
        ``checkpoint.bin`` (or the directory itself), or the engine's bare checkpoint. It
        continues bit for bit."""
        p = os.fspath(path)
        if os.path.isdir(p):
            p = os.path.join(p, "checkpoint.bin")
        with open(p, "rb") as f:
            data = f.read()
        return cls._of(_granlift.Simulation.from_bytes(data, p))

    def __reduce__(self):
        return (_restore_bytes, (bytes(self._sim.save_bytes()),))

    # -- Jupyter ---------------------------------------------------------------------------

    def _repr_png_(self) -> Optional[bytes]:
        """A snapshot of the grains and the obstacle as PNG (matplotlib; None without it)."""
        try:
            import matplotlib

            matplotlib.use("Agg", force=False)
            import matplotlib.pyplot as plt
        except ImportError:
            return None
        import io

        return _snapshot_png(self, plt, io)

    def __repr__(self) -> str:
        return f"<granlift.Simulation at step {self.steps} of {self.total_steps}>"


def _restore_bytes(data: bytes) -> Simulation:
    return Simulation._of(_granlift.Simulation.from_bytes(data, "a pickled simulation"))


def _snapshot_png(sim: Simulation, plt: Any, io: Any) -> bytes:
    from matplotlib.collections import EllipseCollection

    lx, ly = sim._sim.box_size()
    pos = sim.positions
    v = sim.velocities
    fig, ax = plt.subplots(figsize=(6, 6 * ly / lx if lx else 6), dpi=100)
    speed = np.hypot(v[:, 0], v[:, 1])
    d = 2 * RADIUS
    col = EllipseCollection(d, d, 0, units="xy", offsets=pos, offset_transform=ax.transData,
                            array=speed, cmap="viridis")
    ax.add_collection(col)
    outline = sim._sim.obstacle_outline(256)
    if outline is not None:
        ax.fill(outline[:, 0], outline[:, 1], color="0.3")
    ax.set_xlim(0, lx)
    ax.set_ylim(0, ly)
    ax.set_aspect("equal")
    ax.set_title(f"step {sim.steps}")
    fig.colorbar(col, ax=ax, label="speed")
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


class View:
    """A zero-copy view of a simulation's grains (:meth:`Simulation.view`): use it as a
    context manager; its fields are read-only numpy arrays over the engine's own storage,
    in storage order (``ids`` beside them), valid only inside the ``with`` block."""

    __slots__ = ("_v",)
    _FIELDS = ("x", "y", "vx", "vy", "omega", "fx", "fy", "torque", "ids")

    def __init__(self, inner: Any) -> None:
        self._v = inner

    def __enter__(self) -> "View":
        return self

    def __exit__(self, *exc: Any) -> None:
        self._v.__exit__(*exc)

    @property
    def is_open(self) -> bool:
        """Whether the ``with`` block is still running."""
        return self._v.is_open

    def __getattr__(self, name: str) -> np.ndarray:
        if name in View._FIELDS:
            return self._v.field(name)
        raise AttributeError(name)

    def __dir__(self):
        return list(View._FIELDS) + ["is_open"]


# ---------------------------------------------------------------------------------------------
# Theory and collisions


def theory(*, a: float = 10.0, k: float = 0.8, phi: Any, nu: float = 0.196, e: float = 0.952,
           u: float = 10.0, m: float = 1.0, d: float = 1.0, enlarged: bool = False,
           model: str = "dilute", e_grains: Optional[float] = None,
           mu: Optional[float] = None) -> Dict[str, Any]:
    """The lift and drag of a theory at one tilt (docs/theory.md): the document of
    ``granlift theory --model MODEL --phi PHI --json`` (``model``, ``lift``, ``drag``,
    ``lift_ad``, ``lift_ac``, ``drag_ad``, ``drag_ac``, the points ``A``–``D``, and the
    inputs), the same keys and bits. ``model="dilute"`` (the default) is the dilute-stream
    theory; ``model="layer"`` the layer model, with the grains' restitution ``e_grains``
    (default 0.952) and the wall friction ``mu`` (default 0), which the dilute model refuses;
    its document adds ``e_grains``, ``mu``, the constants ``centrifugal``, ``escape``,
    ``packing`` and ``thin``, and
    ``separation_ad``/``separation_ac`` (``None`` where the layer stays attached). An array
    ``phi`` gives arrays."""
    if np.ndim(phi) == 0:
        return json.loads(_granlift.theory(
            a=float(a), k=float(k), phi=float(phi), nu=float(nu), e=float(e), u=float(u),
            m=float(m), d=float(d), enlarged=bool(enlarged), model=str(model),
            e_grains=None if e_grains is None else float(e_grains),
            mu=None if mu is None else float(mu)))
    phis = np.asarray(phi, dtype=float).ravel()
    rows = [theory(a=a, k=k, phi=p, nu=nu, e=e, u=u, m=m, d=d, enlarged=enlarged, model=model,
                   e_grains=e_grains, mu=mu) for p in phis]
    out: Dict[str, Any] = {}
    for key in rows[0] if rows else ():
        vals = [r[key] for r in rows]
        if key.startswith("separation_"):
            # Attached everywhere (None) or lifting off at an angle: a float array, NaN where
            # the layer stays attached.
            out[key] = np.asarray([np.nan if v is None else v for v in vals], dtype=float)
        elif isinstance(vals[0], (int, float, list)) and not isinstance(vals[0], bool):
            out[key] = np.asarray(vals)
        else:
            out[key] = vals[0]
    return out


def collide(*, gamma_n: Optional[float] = None, e: Optional[float] = None,
            kappa: float = 50_000.0, dt: float = 0.001, speed: float = 10.0,
            against: str = "disk", clip: bool = False, law: str = "hooke") -> Dict[str, Any]:
    """The restitution the engine's integrator delivers in a head-on collision: the
    document of ``granlift collide --json`` (``measured``, ``exact``, ``approx``, …)."""
    return json.loads(_granlift.collide(gamma_n=gamma_n, e=e, kappa=kappa, dt=dt, speed=speed,
                                        against=against, clip=clip, law=law))


from . import sweep  # noqa: E402  (uses the names above)
