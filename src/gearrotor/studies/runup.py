"""Run-up and run-down: the input speed ramped under the ``speed`` drive law, and the waterfall.

:func:`run_up` holds the input at a nominal speed that changes linearly with time
(:attr:`~gearrotor.model.drive.Drive.speed_ramp`): it starts below ``start`` so that the
discarded transient ends exactly when the record reaches ``start``, and the record ends at
``stop`` (a run-down if ``stop < start``). The :class:`RunUp` result holds the DTE against
time and speed; :meth:`RunUp.waterfall` cuts it into successive windows (Hann) and gives their
amplitude spectra against the mean speed of each window, :meth:`RunUp.to_dataframe` the RMS,
peak-to-peak and mesh-order amplitudes per window.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING, Sequence

import numpy as np
import xarray as xr

from ..analysis.base import AnalysisResult
from ..errors import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from ..model.system import System
    from ..results.result import Result
    from ..solvers.base import SolverOptions


class RunUp(AnalysisResult):
    """The DTE of a speed ramp and its windowed analysis (:func:`run_up`).

    ``ds`` holds ``dte`` (m) against ``time`` with the input ``speed`` (rad/s) at each sample,
    and the windows: ``window_time`` (centre, s), ``window_speed`` (mean, rad/s),
    ``window_rms``, ``window_p2p`` (m), ``spectrum`` (window, frequency) (m) and
    ``order_amplitude`` (window, order) (m) at multiples of the mesh frequency.
    """

    kind = "run_up"

    def waterfall(self) -> xr.DataArray:
        """Amplitude spectra (m) of the windows: dims (window, frequency), with coordinates
        ``speed_rpm`` and ``mesh_frequency`` (Hz) per window."""
        return self.ds["spectrum"]

    def to_dataframe(self) -> "pd.DataFrame":
        """One row per window: centre time, mean speed (rad/s, rpm), mesh frequency, DTE RMS,
        peak-to-peak and the amplitude at each mesh order (SI)."""
        import pandas as pd

        ds = self.ds
        df = pd.DataFrame({
            "time [s]": ds["window_time"].values,
            "speed [rad/s]": ds["window_speed"].values,
            "speed [rpm]": ds["speed_rpm"].values,
            "mesh_frequency [Hz]": ds["mesh_frequency"].values,
            "dte_rms [m]": ds["window_rms"].values,
            "dte_p2p [m]": ds["window_p2p"].values,
        })  # fmt: skip
        for k, order in enumerate(ds["order"].values):
            df[f"order_{order:g}fm [m]"] = ds["order_amplitude"].values[:, k]
        return df

    def plot(self, **kwargs):
        """The waterfall (see :func:`gearrotor.plot.sweeps.waterfall`)."""
        from ..plot import sweeps

        return sweeps.waterfall(self, **kwargs)

    def plot_orders(self, **kwargs):
        """RMS and mesh-order amplitudes against speed (see :func:`gearrotor.plot.sweeps.runup_orders`)."""
        from ..plot import sweeps

        return sweeps.runup_orders(self, **kwargs)


def ramped(system: "System", start: float, stop: float, duration: float, transient: float = 0.0) -> "System":
    """``system`` under the ``speed`` law, its nominal input speed going from ``start`` at
    t = ``transient`` to ``stop`` at t = ``transient + duration`` (rad/s, s)."""
    if not (start > 0 and stop > 0):
        raise ConfigError("drive.input_speed", f"run-up speeds must be positive (rad/s), got {start!r} and {stop!r}")
    if not duration > 0:
        raise ConfigError("duration", f"must be a positive time in s, got {duration!r}")
    ramp = (stop - start) / duration
    speed0 = start - ramp * transient
    if speed0 <= 0:
        raise ConfigError("transient", f"with this ramp the speed at t = 0 would be {speed0:.4g} rad/s: shorten the "
                                       "transient or start higher")  # fmt: skip
    return replace(system, drive=replace(system.drive, law="speed", input_speed=speed0, speed_ramp=ramp)).validate()


def run_up(system: "System", start: float, stop: float, duration: float, *, transient: float = 0.05,
           sample_dt: float | None = None, windows: int = 40, orders: Sequence[float] = (1.0, 2.0, 3.0),
           solver: "SolverOptions | None" = None, mesh: int = 0, progress: bool = False) -> RunUp:  # fmt: skip
    """Ramp the input speed from ``start`` to ``stop`` over ``duration`` and analyse the DTE.

    Parameters
    ----------
    system : System
        The system; its drive law becomes ``speed`` (the input follows the ramp exactly).
    start, stop : float
        Input speeds at the start and end of the record (rad/s); ``stop < start`` is a run-down.
    duration : float
        Recorded time of the ramp (s).
    transient : float
        Time simulated before the record, on the same ramp (s).
    sample_dt : float, optional
        Output interval (s); default 1/40 of the shortest mesh period of the ramp.
    windows : int
        Number of successive analysis windows (equal, without overlap) over the record.
    orders : sequence of float
        Multiples of the mesh frequency whose amplitude is tracked in each window.
    solver : SolverOptions, optional
        Integrator (default rk4, step from the model).
    mesh : int
        The mesh analysed.
    progress : bool
        Show a progress bar.
    """
    from ..simulation import SimulationOptions, simulate
    from ..solvers.base import SolverOptions

    s = ramped(system, start, stop, duration, transient)
    z = s.gear(s.meshes[mesh].gear_a).teeth
    f_top = z * max(start, stop) / (2 * math.pi)
    sample_dt = sample_dt or 1.0 / (40.0 * f_top)
    opts = SimulationOptions(transient=transient, duration=duration, sample_dt=sample_dt,
                             solver=solver or SolverOptions())  # fmt: skip
    result = simulate(s, opts, progress=progress)
    return analyse_run_up(result, windows=windows, orders=orders, mesh=mesh)


def analyse_run_up(result: "Result", windows: int = 40, orders: Sequence[float] = (1.0, 2.0, 3.0), mesh: int = 0) -> RunUp:
    """The windowed analysis of a ramped run (the speed law's nominal speed gives the speed)."""
    if isinstance(windows, bool) or not isinstance(windows, int) or windows < 1:
        raise ConfigError("windows", f"expected a number of windows >= 1, got {windows!r}")
    ds = result.ds
    t = ds["time"].values
    d = ds["dte"].isel(mesh=mesh).values
    na = int(ds["mesh_node_a"].isel(mesh=mesh))
    node_in = _input_node(ds)
    w0 = float(ds["nominal_speed"].sel(node=node_in))
    acc = float(ds["nominal_acceleration"].sel(node=node_in))
    ratio_a = abs(float(ds["nominal_speed"].sel(node=na)) / w0)
    za = int(ds["mesh_teeth_a"].isel(mesh=mesh))
    speed = w0 + acc * t
    n = len(t) // windows
    if n < 8:
        raise ConfigError("windows", f"{windows} windows leave {n} samples each; expected at least 8: use fewer "
                                     "windows or a longer record")  # fmt: skip
    dt = float(t[1] - t[0])
    freq = np.fft.rfftfreq(n, dt)
    hann = np.hanning(n)
    spec = np.empty((windows, len(freq)))
    rows = {k: np.empty(windows) for k in ("time", "speed", "rms", "p2p", "fm")}
    order_amp = np.empty((windows, len(orders)))
    for k in range(windows):
        sl = slice(k * n, (k + 1) * n)
        tw, dw = t[sl], d[sl]
        x = dw - dw.mean()
        spec[k] = 2.0 * np.abs(np.fft.rfft(x * hann)) / hann.sum()
        spec[k, 0] /= 2.0
        w_mean = float(np.mean(speed[sl]))
        fm = za * ratio_a * w_mean / (2 * math.pi)
        rows["time"][k], rows["speed"][k], rows["fm"][k] = float(np.mean(tw)), w_mean, fm
        rows["rms"][k], rows["p2p"][k] = float(np.std(dw)), float(np.ptp(dw))
        for j, order in enumerate(orders):
            order_amp[k, j] = _tracked_amplitude(tw, dw, za * ratio_a, w0, acc, order)
    coords = {
        "time": ("time", t, {"units": "s"}),
        "window": ("window", np.arange(windows)),
        "frequency": ("frequency", freq, {"units": "Hz"}),
        "order": ("order", np.asarray(orders, dtype=float), {"long_name": "multiple of the mesh frequency"}),
        "speed_rpm": ("window", rows["speed"] * 30 / math.pi, {"units": "rpm", "long_name": "mean input speed"}),
        "mesh_frequency": ("window", rows["fm"], {"units": "Hz", "long_name": "mean mesh frequency"}),
    }
    data = {
        "dte": ("time", d, {"units": "m", "long_name": "dynamic transmission error"}),
        "speed": ("time", speed, {"units": "rad/s", "long_name": "nominal input speed"}),
        "window_time": ("window", rows["time"], {"units": "s"}),
        "window_speed": ("window", rows["speed"], {"units": "rad/s"}),
        "window_rms": ("window", rows["rms"], {"units": "m", "long_name": "RMS of the DTE in the window"}),
        "window_p2p": ("window", rows["p2p"], {"units": "m", "long_name": "peak-to-peak of the DTE in the window"}),
        "spectrum": (("window", "frequency"), spec, {"units": "m", "long_name": "DTE amplitude spectrum (Hann)"}),
        "order_amplitude": (("window", "order"), order_amp, {"units": "m", "long_name": "DTE amplitude at the order"}),
    }
    attrs = {"config": ds.attrs.get("config", ""), "samples_per_window": n}
    return RunUp(xr.Dataset(data, coords=coords, attrs=attrs))


def _input_node(ds: xr.Dataset) -> int:
    import tomllib

    try:
        return int(tomllib.loads(ds.attrs["config"])["drive"]["input_node"])
    except (KeyError, ValueError, tomllib.TOMLDecodeError):  # pragma: no cover - every result has its config
        return int(ds["node"].values[0])


def _tracked_amplitude(t: np.ndarray, x: np.ndarray, teeth_ratio: float, w0: float, acc: float, order: float) -> float:
    """Amplitude of the component of x at ``order`` times the (changing) mesh phase, by least squares."""
    phase = order * teeth_ratio * (w0 * t + 0.5 * acc * t * t)
    A = np.column_stack([np.ones_like(t), np.cos(phase), np.sin(phase)])
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    return float(np.hypot(coef[1], coef[2]))


__all__ = ["RunUp", "run_up", "ramped", "analyse_run_up"]
