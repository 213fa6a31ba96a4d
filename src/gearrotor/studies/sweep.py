"""Frequency response sweeps and bifurcation diagrams, by continuation (see :mod:`.continuation`).

:func:`frequency_sweep` runs steady states at a list of input speeds, swept up and down, each
started from the previous steady state, and collects the RMS and peak-to-peak of the DTE and
its Poincaré points (once per mesh period): jumps and coexisting branches appear as the
difference between the two directions. :func:`bifurcation` does the same along any
configuration parameter (a config path such as ``"mesh[0].backlash"``) and draws the
Poincaré points against it.

Both return a :class:`ContinuationResult` (:class:`FrequencyResponse` or
:class:`BifurcationDiagram`): an :class:`xarray.Dataset` with dims ``direction`` (``up``,
``down``), ``value`` (the parameter, ascending) and ``point`` (Poincaré points, NaN-padded),
every metric of :data:`~gearrotor.results.metrics.METRICS` per direction and value, with
``.to_dataframe()``, ``.to_csv()``, ``.save()`` (netCDF), ``.jumps()`` and ``.plot()``.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING, Any, Callable, Sequence

import numpy as np
import xarray as xr

from ..analysis.base import AnalysisResult
from ..errors import ConfigError
from ..results.metrics import METRICS
from .continuation import STEP_METRICS, ChainStep, SweepOptions, mesh_period, run_continuation
from .parameters import build, config_of, si_value
from .store import CaseStore

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from ..model.system import System

SPEED_PATH = "drive.input_speed"
_STEP_UNITS = {"poincare_period": "1", "poincare_spread": "m", "mesh_period": "s"}


class ContinuationResult(AnalysisResult):
    """Steady states along a parameter, in both sweep directions (see the module docstring)."""

    kind = "continuation"

    @property
    def parameter(self) -> str:
        """The config path swept."""
        return self.ds.attrs.get("parameter", "")

    @property
    def values(self) -> np.ndarray:
        """The parameter values, ascending (SI)."""
        return self.ds["value"].values

    @property
    def directions(self) -> list[str]:
        """The directions swept."""
        return [str(d) for d in self.ds["direction"].values]

    def metric(self, name: str, direction: str) -> np.ndarray:
        """Metric ``name`` along the parameter for ``direction`` (NaN where a step failed)."""
        return self.ds[name].sel(direction=direction).values

    def poincare(self, direction: str, value: float) -> np.ndarray:
        """The Poincaré points (m) at the parameter value nearest ``value`` in ``direction``."""
        p = self.ds["poincare"].sel(direction=direction).sel(value=value, method="nearest").values
        return p[np.isfinite(p)]

    def to_dataframe(self) -> "pd.DataFrame":
        """One row per direction and value: the parameter, every metric (SI, unit in the name), status."""
        import pandas as pd

        rows = []
        extra = [v for v in ("speed_rpm", "mesh_frequency") if v in self.ds]
        for d in self.directions:
            order = range(len(self.values)) if d == "up" else range(len(self.values) - 1, -1, -1)
            for i in order:
                row = {"direction": d, f"{self.parameter} [{self.ds['value'].attrs.get('units', '')}]": self.values[i]}
                for v in extra:
                    row[f"{v} [{self.ds[v].attrs.get('units', '')}]"] = float(self.ds[v].values[i])
                for name in _metric_names(self.ds):
                    row[f"{name} [{self.ds[name].attrs.get('units', '')}]"] = float(self.ds[name].sel(direction=d).values[i])
                row["status"] = str(self.ds["status"].sel(direction=d).values[i])
                row["error"] = str(self.ds["error"].sel(direction=d).values[i])
                rows.append(row)
        return pd.DataFrame(rows)

    def jumps(self, metric: str = "dte_p2p", ratio: float = 2.0) -> "pd.DataFrame":
        """Jumps along each sweep: successive steps whose ``metric`` changes by more than ``ratio``.

        Returns one row per jump: direction, the parameter before and after, the metric before
        and after (SI), in the order swept.
        """
        import pandas as pd

        rows = []
        for d in self.directions:
            y = self.metric(metric, d)
            x = self.values
            order = np.arange(len(x)) if d == "up" else np.arange(len(x))[::-1]
            for a, b in zip(order[:-1], order[1:]):
                ya, yb = y[a], y[b]
                if not (np.isfinite(ya) and np.isfinite(yb)) or min(ya, yb) <= 0:
                    continue
                if max(ya, yb) / min(ya, yb) > ratio:
                    rows.append({"direction": d, "from": x[a], "to": x[b], f"{metric} before": ya, f"{metric} after": yb})
        return pd.DataFrame(rows, columns=["direction", "from", "to", f"{metric} before", f"{metric} after"])

    def plot_response(self, metrics: Sequence[str] = ("dte_rms", "dte_p2p"), **kwargs):
        """``metrics`` against the parameter, both directions (see :func:`gearrotor.plot.sweeps.response`)."""
        from ..plot import sweeps

        return sweeps.response(self, metrics, **kwargs)

    def plot_poincare(self, **kwargs):
        """Poincaré points against the parameter (see :func:`gearrotor.plot.sweeps.poincare`)."""
        from ..plot import sweeps

        return sweeps.poincare(self, **kwargs)

    def plot(self, **kwargs):
        """The response curves (:meth:`plot_response`)."""
        return self.plot_response(**kwargs)

    @classmethod
    def from_steps(cls, steps: Sequence[ChainStep], parameter: str, units: str = "", extra: dict | None = None):
        """Collect the steps of :func:`~gearrotor.studies.continuation.run_continuation`."""
        values = np.array(sorted({s.value for s in steps}))
        directions = list(dict.fromkeys(s.direction for s in steps))
        nv, nd = len(values), len(directions)
        where = {v: i for i, v in enumerate(values)}
        names = list(METRICS) + list(STEP_METRICS)
        arr = {n: np.full((nd, nv), math.nan) for n in names}
        status = np.full((nd, nv), "", dtype=object)
        error = np.full((nd, nv), "", dtype=object)
        start = np.full((nd, nv), "", dtype=object)
        points: dict[tuple[int, int], np.ndarray] = {}
        for s in steps:
            di, vi = directions.index(s.direction), where[s.value]
            for n in names:
                arr[n][di, vi] = s.metrics.get(n, math.nan)
            status[di, vi], error[di, vi] = s.status, s.error
            if s.data is not None:
                points[di, vi] = s.data["poincare"].values
                start[di, vi] = s.data.attrs.get("start", "")
        n_pts = max((len(p) for p in points.values()), default=0)
        poincare = np.full((nd, nv, n_pts), math.nan)
        for (di, vi), p in points.items():
            poincare[di, vi, : len(p)] = p
        dims = ("direction", "value")
        data = {n: (dims, arr[n], {"units": METRICS[n][0] if n in METRICS else _STEP_UNITS[n],
                                   "long_name": METRICS[n][1] if n in METRICS else n.replace("_", " ")})
                for n in names}  # fmt: skip
        data["poincare"] = (dims + ("point",), poincare, {"units": "m", "long_name": "DTE once per mesh period"})
        data["status"] = (dims, status.astype(str))
        data["error"] = (dims, error.astype(str))
        data["start"] = (dims, start.astype(str), {"long_name": "continued from the previous step, or from equilibrium"})
        coords: dict[str, Any] = {"direction": directions, "value": ("value", values, {"units": units, "long_name": parameter})}
        for k, (vals, attrs) in (extra or {}).items():
            coords[k] = ("value", np.asarray(vals, dtype=float), attrs)
        return cls(xr.Dataset(data, coords=coords, attrs={"parameter": parameter}))


class FrequencyResponse(ContinuationResult):
    """Steady states against the input speed, swept up and down (:func:`frequency_sweep`).

    The parameter is ``drive.input_speed`` (rad/s); coordinates ``speed_rpm`` and
    ``mesh_frequency`` (Hz, nominal) go with it.
    """

    kind = "frequency_response"

    @property
    def speeds(self) -> np.ndarray:
        """Input speeds (rad/s), ascending."""
        return self.values


class BifurcationDiagram(ContinuationResult):
    """Poincaré points against a parameter (:func:`bifurcation`); ``.plot()`` draws them."""

    kind = "bifurcation"

    def plot(self, **kwargs):
        """The Poincaré points against the parameter (:meth:`plot_poincare`)."""
        return self.plot_poincare(**kwargs)


def frequency_sweep(system: "System | Callable[[float], System]", speeds: Sequence[float], *,
                    directions: Sequence[str] = ("up", "down"), options: SweepOptions | None = None,
                    store: CaseStore | str | None = None, workers: int | None = None, scheduler: Any = None,
                    progress: bool = False) -> FrequencyResponse:  # fmt: skip
    """Steady-state response at ``speeds``, swept up and down by continuation.

    Parameters
    ----------
    system : System or callable
        The system; its input speed is replaced by each speed. Or a function ``speed ->
        System`` for systems whose other parameters follow the speed (it must pickle to run in
        parallel: a module-level function).
    speeds : sequence of float
        Input speeds (rad/s; ``gearrotor.rpm(2000)`` converts from rpm), in any order.
    directions : sequence of str
        ``"up"`` (increasing speed), ``"down"``, or both (run in parallel).
    options : SweepOptions
        Settling and recorded mesh periods per step, sampling, solver.
    store : CaseStore or path, optional
        Where each step is written as it finishes (a folder makes the sweep resumable).
    workers, scheduler : optional
        As for :func:`~gearrotor.studies.runner.run_cases`; at most one worker per direction
        is used.
    progress : bool
        Show a progress bar.
    """
    speeds = [float(v) for v in speeds]
    systems = [_at_speed(system, v) for v in speeds]
    opts = options or SweepOptions()
    steps = run_continuation(systems, speeds, parameter=SPEED_PATH, directions=directions, options=opts, store=store,
                             workers=workers, scheduler=scheduler, progress=progress)  # fmt: skip
    order = np.argsort(speeds)
    sorted_systems = [systems[i] for i in order]
    extra = {
        "speed_rpm": (np.sort(speeds) * 30.0 / math.pi, {"units": "rpm", "long_name": "input speed"}),
        "mesh_frequency": ([1.0 / mesh_period(s, opts.mesh) for s in sorted_systems],
                           {"units": "Hz", "long_name": "nominal mesh frequency"}),
    }  # fmt: skip
    return FrequencyResponse.from_steps(steps, SPEED_PATH, "rad/s", extra)


def bifurcation(system: "System | Callable[[float], System]", parameter: str, values: Sequence[Any], *,
                directions: Sequence[str] = ("up",), options: SweepOptions | None = None,
                store: CaseStore | str | None = None, workers: int | None = None, scheduler: Any = None,
                progress: bool = False) -> BifurcationDiagram:  # fmt: skip
    """Poincaré points of the DTE against a parameter, by continuation.

    Parameters
    ----------
    system : System or callable
        The base system, or a function ``value -> System`` (then ``parameter`` is only a label).
    parameter : str
        A config path (``"drive.input_speed"``, ``"mesh[0].backlash"``, ``"bow[0].magnitude"``,
        ...; see :mod:`.parameters`) set to each value in the base system.
    values : sequence
        The parameter's values: SI numbers, or strings with units (``"40 um"``). Each changed
        system is validated before anything runs.
    directions, options, store, workers, scheduler, progress
        As for :func:`frequency_sweep`; by default one direction, ``"up"``.
    """
    if callable(system):
        si = [float(v) for v in values]
        systems = [system(v).validate() for v in si]
    else:
        config = config_of(system)
        si = [si_value(config, parameter, v) if isinstance(v, str) else float(v) for v in values]
        for v in si:
            if not isinstance(v, float):
                raise ConfigError(parameter, f"a bifurcation parameter must be a number, got {v!r}")
        systems = [build(config, {parameter: v})[0] for v in si]
    steps = run_continuation(systems, si, parameter=parameter, directions=directions, options=options, store=store,
                             workers=workers, scheduler=scheduler, progress=progress)  # fmt: skip
    units = "rad/s" if parameter == SPEED_PATH else ""
    return BifurcationDiagram.from_steps(steps, parameter, units)


def _at_speed(system, speed: float) -> "System":
    if callable(system):
        return system(speed).validate()
    if not speed > 0:
        raise ConfigError(SPEED_PATH, f"must be a positive speed in rad/s, got {speed!r}")
    return replace(system, drive=replace(system.drive, input_speed=speed)).validate()


def _metric_names(ds: xr.Dataset) -> list[str]:
    return [n for n in list(METRICS) + list(STEP_METRICS) if n in ds]


__all__ = ["frequency_sweep", "bifurcation", "ContinuationResult", "FrequencyResponse", "BifurcationDiagram",
           "SweepOptions"]  # fmt: skip
