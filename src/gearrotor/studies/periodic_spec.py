"""Continuation studies in TOML: ``gearrotor continue STUDY.toml --out DIR``.

A study file names a base system, the continued parameter, its range and the metrics::

    name = "paper pair, speed"
    base = "paper"                       # a preset name, or a configuration file (relative to this file)
    parameter = "drive.input_speed"      # any config path with a scalar value
    start = "1500 rpm"
    stop = "2500 rpm"
    metrics = ["dte_p2p", "dte_rms"]     # names of gearrotor.results.metrics.METRICS
    both_ends = false                    # also from stop towards start where the branch does not reach stop

    [set]                                # fixed changes of the base: config path = value
    "mesh[0].backlash" = "20 um"

    [continuation]                       # ContinuationOptions and ShootingOptions (all optional)
    ds = 0.05
    dp_max = 0.02
    max_points = 400
    settle_periods = 20
    segments = 1

The branch is written to DIR/branch.nc and DIR/branch.csv, its figure to DIR/branch.png; the
continuation checkpoints DIR/branch.nc after every point, and a rerun of the same command
resumes from the last point. With ``both_ends = true``, where the branch turns back and leaves
past ``start`` (or stops inside the range), the branch from ``stop`` towards ``start``
(:func:`~gearrotor.studies.both_ends.continue_from_both_ends`) is written to
DIR/branch_from_end.nc and .csv (checkpointed and resumed the same way) and drawn in the same
figure.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

from ..analysis.periodic import ShootingOptions
from ..errors import ConfigError
from ..results.metrics import METRICS
from .parameters import apply, base_config, build, si_value
from .both_ends import continue_from_both_ends, from_end_path
from .periodic_continuation import Branch, ContinuationOptions, continue_orbits

_TOP = {"name", "base", "parameter", "start", "stop", "metrics", "set", "continuation", "both_ends"}
_SHOOT = {f.name for f in fields(ShootingOptions)}
_CONT = {f.name for f in fields(ContinuationOptions)} - {"shooting", "metrics"}


@dataclass(frozen=True)
class SystemAt:
    """The base configuration with ``path`` set to a value (SI): a picklable p -> System."""

    config: Mapping[str, Any]
    path: str

    def __call__(self, value: float):
        return build(self.config, {self.path: float(value)})[0]


@dataclass(frozen=True)
class ContinuationSpec:
    """A parsed continuation study (see the module docstring)."""

    name: str
    system_at: SystemAt
    parameter: str
    start: float
    stop: float
    options: ContinuationOptions
    both_ends: bool = False


def load_continuation(path: str | Path) -> ContinuationSpec:
    """Read and check a continuation study file."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(str(path), "no such study file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(str(path), f"not valid TOML: {exc}") from None
    return continuation_from_dict(data, path.parent)


def continuation_from_dict(data: Mapping, base_dir: str | Path = ".") -> ContinuationSpec:
    """The :class:`ContinuationSpec` of a study dict (every key checked)."""
    unknown = set(data) - _TOP
    if unknown:
        raise ConfigError(sorted(unknown)[0], f"unknown key; expected some of {sorted(_TOP)}")
    for key in ("base", "parameter", "start", "stop"):
        if key not in data:
            raise ConfigError(key, "missing")
    config = base_config(data["base"], relative_to=base_dir)
    if data.get("set"):
        config = apply(config, dict(data["set"]))
        build(config)
    path = str(data["parameter"])
    start, stop = (si_value(config, path, data[k]) for k in ("start", "stop"))
    for k, v in (("start", start), ("stop", stop)):
        if not isinstance(v, float):
            raise ConfigError(k, f"expected a number at {path!r}, got {v!r}")
    if start == stop:
        raise ConfigError("stop", "the range is empty (start = stop)")
    metrics = tuple(data.get("metrics", ContinuationOptions().metrics))
    for m in metrics:
        if m not in METRICS:
            raise ConfigError("metrics", f"unknown metric {m!r}; expected names of gearrotor.results.metrics.METRICS")
    raw = dict(data.get("continuation", {}))
    bad = set(raw) - _SHOOT - _CONT
    if bad:
        raise ConfigError(f"continuation.{sorted(bad)[0]}", f"unknown key; expected some of {sorted(_SHOOT | _CONT)}")
    shoot = ShootingOptions(**{k: v for k, v in raw.items() if k in _SHOOT})
    opts = ContinuationOptions(**{k: v for k, v in raw.items() if k in _CONT}, shooting=shoot, metrics=metrics)
    both = data.get("both_ends", False)
    if not isinstance(both, bool):
        raise ConfigError("both_ends", f"expected true or false, got {both!r}")
    return ContinuationSpec(str(data.get("name", "")), SystemAt(config, path), path, start, stop, opts, both)


def run_continuation_study(spec: ContinuationSpec, out: str | Path, progress: bool = False) -> list[Branch]:
    """Run ``spec`` into the folder ``out`` (resuming from DIR/branch.nc, and
    DIR/branch_from_end.nc with ``both_ends``, where they are there); returns the branch, and
    with ``both_ends`` the one from the end where it was needed (module docstring)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    nc = out / "branch.nc"
    kw = dict(parameter=spec.parameter, options=spec.options, checkpoint=nc, progress=progress)
    if spec.both_ends:
        branches = continue_from_both_ends(spec.system_at, spec.start, spec.stop, **kw)
    else:
        branches = [continue_orbits(spec.system_at, spec.start, spec.stop, **kw)]
    for branch, path in zip(branches, (nc, from_end_path(nc))):
        branch.save(path)
    metric = spec.options.metrics[0] if spec.options.metrics else "dte_p2p"
    ax = None
    for i, branch in enumerate(branches):
        label = None if len(branches) == 1 else ("from start", "from end")[i]
        ax = branch.plot(metric=metric, ax=ax, color=f"C{i}", label=label)
    ax.set_title(spec.name or spec.parameter)
    ax.figure.savefig(out / "branch.png", dpi=90)
    return branches


__all__ = ["ContinuationSpec", "SystemAt", "load_continuation", "continuation_from_dict", "run_continuation_study"]
