"""Signal analysis of a simulation :class:`~gearrotor.results.Result`.

Each function takes a result (and the signal to analyse: ``variable``, with ``mesh`` or
``node``; see :func:`~gearrotor.analysis.sampling.series`) and returns an object with
``.plot()``, ``.to_dataframe()``, ``.save()`` (netCDF) and ``.to_csv()``:

- :func:`amplitude_spectrum` -- single-sided amplitude against frequency;
- :func:`order_spectrum` -- amplitude against shaft order, the signal resampled uniformly in
  the *actual* angle of a shaft (nominal angle, speed ramp included, plus theta);
- :func:`spectrogram` -- amplitude against time and frequency (run-ups), order lines drawn;
- :func:`orbit` -- the path (x, y) of a node;
- :func:`phase_portrait` -- a signal against its rate;
- :func:`poincare_section` -- the state when gear a's actual angle crosses multiples of
  2 pi / z_a (once per mesh period) or 2 pi (once per revolution);
- :func:`vibration_indicators` (and :func:`indicators` on plain arrays) -- RMS, peak-to-peak,
  crest factor, kurtosis, sideband energy ratio, separated fraction.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np
import xarray as xr

from ..errors import ConfigError
from ..results import signal as rsig
from .base import AnalysisResult
from .sampling import frequencies, gear_nodes, interpolate, rate, series, shaft_angle, sine_amplitudes, times_at_angles

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from ..results.result import Result


def _attrs(result: "Result", **extra) -> dict:
    src = result.ds.attrs
    attrs = {"source": src.get("title", ""), "gearrotor_version": src.get("gearrotor_version", "")}
    attrs.update({k: v for k, v in extra.items() if v is not None})
    return attrs


def _markers(names: Sequence[str], values: Sequence[float]) -> dict:
    return {"marker_value": (("marker",), np.asarray(values, dtype=float)),
            "marker_label": (("marker",), np.asarray(list(names), dtype=object))}  # fmt: skip


# ---------------------------------------------------------------------- spectra
class _LineSpectrum(AnalysisResult):
    """A spectrum along one axis (``axis``: the coordinate name, ``column``: its table name)."""

    plotter = "line_spectrum"
    axis = ""
    column = ""

    def to_dataframe(self) -> "pd.DataFrame":
        """Columns: the axis (``frequency_hz`` or ``order``) and ``amplitude``."""
        import pandas as pd

        return pd.DataFrame({self.column: self.ds[self.axis].values, "amplitude": self.ds["amplitude"].values})

    def amplitude_at(self, value: float) -> float:
        """Amplitude of the bin nearest to ``value`` (Hz, or order)."""
        return float(self.ds["amplitude"].sel({self.axis: value}, method="nearest"))


class SpectrumResult(_LineSpectrum):
    """Amplitude spectrum: ``amplitude`` (frequency) in the signal's unit; markers at f_m, its
    harmonics and the shaft frequencies (``marker_value`` (Hz), ``marker_label``)."""

    kind = "spectrum"
    axis = "frequency"
    column = "frequency_hz"


class OrderSpectrumResult(_LineSpectrum):
    """Order spectrum: ``amplitude`` (order), orders in cycles per revolution of the reference
    node; markers at the mesh order, its harmonics and the shaft orders."""

    kind = "order_spectrum"
    axis = "order"
    column = "order"


def _mesh_markers(result: "Result", mesh: int, scale: float, n_harmonics: int = 3) -> dict:
    f = frequencies(result, mesh)
    names = [f"{k}f_m" if k > 1 else "f_m" for k in range(1, n_harmonics + 1)] + ["f_a", "f_b"]
    values = [k * f["f_m"] for k in range(1, n_harmonics + 1)] + [f["f_a"], f["f_b"]]
    return _markers(names, np.asarray(values) / scale)


def amplitude_spectrum(result: "Result", variable: str = "dte", *, mesh: int = 0, node: int | None = None,
                       window: str = "boxcar") -> SpectrumResult:  # fmt: skip
    """Single-sided amplitude spectrum of a signal of ``result``.

    Parameters
    ----------
    result : Result
        A simulation result.
    variable, mesh, node
        The signal (see :func:`~gearrotor.analysis.sampling.series`).
    window : str
        ``"boxcar"`` (exact over whole periods) or ``"hann"`` (amplitude-corrected).

    Returns
    -------
    SpectrumResult
        Amplitude (unit of the signal) against frequency (Hz).
    """
    t, x, unit, label = series(result, variable, mesh, node)
    f, a = rsig.amplitude_spectrum(t, x, window)
    data = {"amplitude": (("frequency",), a, {"units": unit, "long_name": f"amplitude of {label}"})}
    data.update(_mesh_markers(result, mesh, 1.0))
    ds = xr.Dataset(data, coords={"frequency": ("frequency", f, {"units": "Hz"})},
                    attrs=_attrs(result, variable=variable, label=label, window=window, axis="frequency"))  # fmt: skip
    return SpectrumResult(ds)


def order_spectrum(result: "Result", variable: str = "dte", *, mesh: int = 0, node: int | None = None,
                   reference_node: int | None = None, samples_per_revolution: int | None = None,
                   window: str = "boxcar") -> OrderSpectrumResult:  # fmt: skip
    """Amplitude spectrum of a signal against the orders of a shaft's actual rotation.

    The signal is resampled (local cubic interpolation) at equal steps of the actual angle of
    ``reference_node``, phi = omega t + alpha t^2/2 + theta, over the whole revolutions of the
    record, and Fourier transformed: order k is k cycles per revolution, whatever the speed did
    (a run-up, or the small speed offset of the ``torque`` drive law).

    Parameters
    ----------
    result : Result
        A simulation result.
    variable, mesh, node
        The signal (see :func:`~gearrotor.analysis.sampling.series`).
    reference_node : int, optional
        Node whose angle is the reference; default gear a of mesh ``mesh`` (the pinion).
    samples_per_revolution : int, optional
        Resampling density; default the fewest time samples in any revolution of the record.
    window : str
        ``"boxcar"`` or ``"hann"``.

    Returns
    -------
    OrderSpectrumResult
        Amplitude (unit of the signal) against order (cycles per revolution).
    """
    t, x, unit, label = series(result, variable, mesh, node)
    na, nb, za = gear_nodes(result, mesh)
    ref = na if reference_node is None else int(reference_node)
    if ref not in result.ds["node"].values:
        raise ConfigError("reference_node", f"no node {ref!r} in the result")
    phi = shaft_angle(result, ref)
    n_rev = int(math.floor((phi[-1] - phi[0]) / (2 * math.pi) + 1e-9))
    if n_rev < 1:
        raise ConfigError("duration", f"the record holds less than one revolution of node {ref}")
    if samples_per_revolution is None:
        rate_max = np.max(np.diff(phi)) / (t[1] - t[0])  # rad/s, fastest
        samples_per_revolution = max(8, int(2 * math.pi / (rate_max * (t[1] - t[0]))))
    spr = int(samples_per_revolution)
    if spr < 4:
        raise ConfigError("samples_per_revolution", f"must be >= 4, got {spr!r}")
    levels = phi[0] + 2 * math.pi * np.arange(n_rev * spr) / spr
    xr_ = interpolate(t, x, times_at_angles(result, ref, levels))
    orders, amp = rsig.amplitude_spectrum(levels / (2 * math.pi), xr_, window)
    w = {n: abs(float(result.ds["nominal_speed"].sel(node=n))) for n in (na, nb, ref)}
    names = [f"{k}z_a" if k > 1 else "z_a" for k in (1, 2, 3)] + ["1x a", "1x b"]
    values = [k * za * w[na] / w[ref] for k in (1, 2, 3)] + [w[na] / w[ref], w[nb] / w[ref]]
    data = {"amplitude": (("order",), amp, {"units": unit, "long_name": f"amplitude of {label}"})}
    data.update(_markers(names, values))
    attrs = _attrs(result, variable=variable, label=label, window=window, axis="order", reference_node=ref,
                   n_revolutions=n_rev, samples_per_revolution=spr)  # fmt: skip
    ds = xr.Dataset(data, coords={"order": ("order", orders, {"units": "1", "long_name": f"order of node {ref}"})},
                    attrs=attrs)  # fmt: skip
    return OrderSpectrumResult(ds)


class SpectrogramResult(AnalysisResult):
    """Short-time amplitude spectra: ``amplitude`` (frequency, time) in the signal's unit;
    ``reference_frequency`` (time) the nominal rotation frequency of gear a (Hz) and
    ``order_value`` / ``order_label`` the orders drawn on it."""

    kind = "spectrogram"
    plotter = "spectrogram"

    def to_dataframe(self) -> "pd.DataFrame":
        """Long table: ``time_s``, ``frequency_hz``, ``amplitude``."""
        import pandas as pd

        a = self.ds["amplitude"]
        f, t = np.meshgrid(a["frequency"].values, a["time"].values, indexing="ij")
        return pd.DataFrame({"time_s": t.ravel(), "frequency_hz": f.ravel(), "amplitude": a.values.ravel()})


def spectrogram(result: "Result", variable: str = "dte", *, mesh: int = 0, node: int | None = None,
                segment: float | None = None, overlap: float = 0.5,
                window: str = "hann") -> SpectrogramResult:  # fmt: skip
    """Spectrogram (:func:`scipy.signal.spectrogram`) of a signal, as amplitudes.

    Parameters
    ----------
    result : Result
        A simulation result, e.g. a run-up (``drive.speed_ramp``).
    variable, mesh, node
        The signal (see :func:`~gearrotor.analysis.sampling.series`).
    segment : float, optional
        Length of each segment (s); default 1/16 of the record.
    overlap : float
        Overlap of successive segments, a fraction in [0, 1).
    window : str
        A window name of :func:`scipy.signal.get_window`.

    Returns
    -------
    SpectrogramResult
        Amplitude (unit of the signal) of a sinusoid, against frequency (Hz) and the time of
        each segment's centre (s); the orders of gear a's shaft and the mesh drawn on it.
    """
    import scipy.signal

    t, x, unit, label = series(result, variable, mesh, node)
    dt = float(t[1] - t[0])
    n = len(t)
    nper = int(round((segment if segment is not None else (t[-1] - t[0]) / 16) / dt))
    if not 8 <= nper <= n:
        raise ConfigError("segment", f"must hold between 8 samples and the record ({n} samples), got {nper}")
    if not 0 <= overlap < 1:
        raise ConfigError("overlap", f"must lie in [0, 1), got {overlap!r}")
    f, ts, S = scipy.signal.spectrogram(x, 1 / dt, window=window, nperseg=nper, noverlap=int(overlap * nper),
                                        detrend="constant", scaling="spectrum", mode="magnitude")  # fmt: skip
    S = 2 * S
    S[0] /= 2
    if nper % 2 == 0:
        S[-1] /= 2
    times = t[0] + ts
    na, nb, za = gear_nodes(result, mesh)
    w0 = float(result.ds["nominal_speed"].sel(node=na))
    a0 = float(result.ds["nominal_acceleration"].sel(node=na)) if "nominal_acceleration" in result.ds else 0.0
    f_ref = np.abs(w0 + a0 * times) / (2 * math.pi)
    wb = abs(float(result.ds["nominal_speed"].sel(node=nb)) / w0)
    data = {
        "amplitude": (("frequency", "time"), S, {"units": unit, "long_name": f"amplitude of {label}"}),
        "reference_frequency": (("time",), f_ref,
                                {"units": "Hz", "long_name": f"nominal rotation frequency of node {na}"}),  # fmt: skip
        "order_value": (("order",), np.array([za, 2 * za, 1.0, wb])),
        "order_label": (("order",), np.array(["f_m", "2f_m", "f_a", "f_b"], dtype=object)),
    }
    coords = {"frequency": ("frequency", f, {"units": "Hz"}), "time": ("time", times, {"units": "s"})}
    ds = xr.Dataset(data, coords=coords, attrs=_attrs(result, variable=variable, label=label, window=window,
                                                      segment=nper * dt, overlap=overlap))  # fmt: skip
    return SpectrogramResult(ds)


# ---------------------------------------------------------------------- trajectories
class OrbitResult(AnalysisResult):
    """Orbit of a node: ``x``, ``y`` (time) (m)."""

    kind = "orbit"
    plotter = "node_orbit"

    def to_dataframe(self) -> "pd.DataFrame":
        """Columns ``time_s``, ``x_m``, ``y_m``."""
        import pandas as pd

        return pd.DataFrame({"time_s": self.ds["time"].values, "x_m": self.ds["x"].values, "y_m": self.ds["y"].values})

    @property
    def peak_to_peak(self) -> tuple[float, float]:
        """Peak-to-peak of x and of y (m)."""
        return float(np.ptp(self.ds["x"].values)), float(np.ptp(self.ds["y"].values))

    @property
    def radius(self) -> float:
        """Largest distance from the mean position (m)."""
        x, y = self.ds["x"].values, self.ds["y"].values
        return float(np.max(np.hypot(x - x.mean(), y - y.mean())))


def orbit(result: "Result", node: int) -> OrbitResult:
    """Orbit (x(t), y(t)) of the geometric centre of ``node`` (m)."""
    t, x, _, _ = series(result, "x", node=node)
    _, y, _, _ = series(result, "y", node=node)
    data = {"x": (("time",), x, {"units": "m"}), "y": (("time",), y, {"units": "m"})}
    return OrbitResult(xr.Dataset(data, coords={"time": ("time", t, {"units": "s"})}, attrs=_attrs(result, node=node)))


class PhasePortraitResult(AnalysisResult):
    """A signal and its rate: ``value`` (time), ``rate`` (time), SI."""

    kind = "phase_portrait"
    plotter = "phase_portrait"

    def to_dataframe(self) -> "pd.DataFrame":
        """Columns ``time_s``, ``value``, ``rate``."""
        import pandas as pd

        ds = self.ds
        return pd.DataFrame({"time_s": ds["time"].values, "value": ds["value"].values, "rate": ds["rate"].values})


def phase_portrait(result: "Result", variable: str = "dte", *, mesh: int = 0, node: int | None = None,
                   method: str = "central") -> PhasePortraitResult:  # fmt: skip
    """A signal against its time derivative (e.g. delta against delta_dot).

    Parameters
    ----------
    result : Result
        A simulation result.
    variable, mesh, node
        The signal (see :func:`~gearrotor.analysis.sampling.series`).
    method : str
        How the rate is obtained: ``"central"`` (central differences), ``"spectral"``
        (Fourier differentiation, see :func:`~gearrotor.analysis.sampling.rate`) or
        ``"recorded"`` (the recorded velocity ``xdot``, ``ydot``, ``thetadot`` of a node
        variable, when the run had ``with_velocity=True``).
    """
    t, x, unit, label = series(result, variable, mesh, node)
    if method == "recorded":
        if variable + "dot" not in result.ds:
            raise ConfigError("method", f"no recorded rate of {variable!r} (simulate with with_velocity=True)")
        _, v, _, _ = series(result, variable + "dot", mesh, node)
    else:
        v = rate(t, x, method)
    data = {"value": (("time",), x, {"units": unit, "long_name": label}),
            "rate": (("time",), v, {"units": f"{unit}/s", "long_name": f"rate of {label}"})}  # fmt: skip
    ds = xr.Dataset(data, coords={"time": ("time", t, {"units": "s"})},
                    attrs=_attrs(result, variable=variable, label=label, method=method))  # fmt: skip
    return PhasePortraitResult(ds)


# ---------------------------------------------------------------------- Poincaré
class PoincareResult(AnalysisResult):
    """The state at the section crossings (dim ``point``): ``time`` (s), ``revolution`` (the
    number of whole turns of gear a since its angle was ``angle``), ``index`` (the crossing's
    place within the revolution, 0 .. z_a - 1 once per mesh period, so the same tooth position
    in every revolution and every result), the mesh variables ``dte``, ``te``,
    ``mesh_force`` and the node variables ``x``, ``y``, ``theta`` (point, node), each with its
    rate ``<name>_rate``. The ``scale_<name>`` attributes hold each signal's peak-to-peak over
    the record, used to compare points."""

    kind = "poincare"
    plotter = "poincare"

    def to_dataframe(self) -> "pd.DataFrame":
        """One row per point: ``time_s``, ``revolution``, ``index``, and the mesh variables with rates."""
        import pandas as pd

        ds = self.ds
        cols = {"time_s": ds["time"].values, "revolution": ds["revolution"].values, "index": ds["index"].values}
        for v in ("dte", "te", "mesh_force"):
            cols[v] = ds[v].values
            cols[v + "_rate"] = ds[v + "_rate"].values
        return pd.DataFrame(cols)

    def _points(self, variables: Sequence[str]) -> np.ndarray:
        cols = []
        for v in variables:
            scale = float(self.ds.attrs.get(f"scale_{v}", 0.0)) or 1.0
            cols.append(self.ds[v].values / scale)
        return np.column_stack(cols)

    def distinct_points(self, variables: Sequence[str] = ("dte", "dte_rate"), tolerance: float = 1e-3) -> int:
        """Number of distinct points: clusters closer than ``tolerance`` (a fraction of each
        signal's peak-to-peak over the record) in every variable."""
        P = self._points(variables)
        centres: list[np.ndarray] = []
        for p in P:
            if not any(np.max(np.abs(p - c)) <= tolerance for c in centres):
                centres.append(p)
        return len(centres)

    def period(self, variables: Sequence[str] = ("dte", "dte_rate"), tolerance: float = 1e-3) -> int:
        """Smallest p such that point k + p repeats point k for every k (within ``tolerance``, as in
        :meth:`distinct_points`); 0 if no p up to half the number of points does."""
        P = self._points(variables)
        for p in range(1, len(P) // 2 + 1):
            if np.max(np.abs(P[p:] - P[:-p])) <= tolerance:
                return p
        return 0


def poincare_section(result: "Result", per: str = "mesh", *, mesh: int = 0,
                     angle: float | None = None) -> PoincareResult:  # fmt: skip
    """Poincaré section: the state whenever the actual angle of gear a crosses a section.

    The sections lie at phi_a = angle + 2 pi k / z_a (``per="mesh"``, once per mesh period) or
    phi_a = angle + 2 pi k (``per="revolution"``), phi_a the actual angle of gear a of mesh
    ``mesh`` in its direction of rotation (see
    :func:`~gearrotor.analysis.sampling.shaft_angle`); the crossing times are found on the
    interpolated angle and the state is interpolated there (local cubic; rates from its
    derivative).

    Parameters
    ----------
    result : Result
        A simulation result.
    per : str
        ``"mesh"`` or ``"revolution"``.
    mesh : int
        The mesh whose gear a gives the angle.
    angle : float, optional
        Angle of the section (rad). Default: where the mesh position is in the middle of the
        longer of its two stiffness intervals, so that no section falls on a stiffness switch
        (where the acceleration jumps and interpolated rates are least accurate).

    Returns
    -------
    PoincareResult
        The points; a period-1 response gives one distinct point per mesh period.
    """
    if per not in ("mesh", "revolution"):
        raise ConfigError("per", f"expected 'mesh' or 'revolution', got {per!r}")
    ds = result.ds
    t = ds["time"].values
    na, _, za = gear_nodes(result, mesh)
    phi = shaft_angle(result, na)
    if angle is None:
        angle = _mid_interval_angle(result, mesh, phi)
    step = 2 * math.pi / (za if per == "mesh" else 1)
    k0 = math.ceil((phi[0] - angle) / step + 1e-12)
    k1 = math.floor((phi[-1] - angle) / step - 1e-12)
    if k1 < k0:
        raise ConfigError("duration", f"the record crosses no section (one every {step:.4g} rad of node {na})")
    k = np.arange(k0, k1 + 1)
    tk = times_at_angles(result, na, angle + step * k)
    per_rev = za if per == "mesh" else 1
    data: dict = {"time": (("point",), tk, {"units": "s"}),
                  "revolution": (("point",), (k // per_rev).astype(np.int64)),
                  "index": (("point",), (k % per_rev).astype(np.int64))}  # fmt: skip
    attrs = _attrs(result, per=per, mesh=mesh, angle=float(angle), node=na)
    for v in ("dte", "te", "mesh_force"):
        y = ds[v].isel(mesh=mesh).values
        val, vd = interpolate(t, y, tk, rate=True)
        unit = ds[v].attrs.get("units", "")
        data[v] = (("point",), val, {"units": unit})
        data[v + "_rate"] = (("point",), vd, {"units": f"{unit}/s"})
        attrs[f"scale_{v}"] = float(np.ptp(y))
        attrs[f"scale_{v}_rate"] = float(np.ptp(rate(t, y)))
    for v in ("x", "y", "theta"):
        Y = ds[v].values
        val, vd = interpolate(t, Y, tk, rate=True)
        unit = ds[v].attrs.get("units", "")
        data[v] = (("point", "node"), val, {"units": unit})
        data[v + "_rate"] = (("point", "node"), vd, {"units": f"{unit}/s"})
    coords = {"point": ("point", np.arange(len(k))), "node": ("node", ds["node"].values)}
    return PoincareResult(xr.Dataset(data, coords=coords, attrs=attrs))


def _mid_interval_angle(result: "Result", mesh: int, phi: np.ndarray) -> float:
    """Angle of gear a (mod 2 pi / z_a) at which the mesh position is mid-way in its longer
    stiffness interval ([0, eps - 1) double contact, [eps - 1, 1) single)."""
    ds = result.ds
    za = int(ds["mesh_teeth_a"].isel(mesh=mesh))
    eps = float(ds["contact_ratio"].isel(mesh=mesh))
    s = float(ds["mesh_position"].isel(mesh=mesh).values[0])
    s0 = (s - za * phi[0] / (2 * math.pi)) % 1.0  # s = frac(z_a phi_a / 2 pi + s0)
    edge = eps - 1.0
    target = edge / 2 if edge >= 1 - edge else (edge + 1) / 2
    return float(((target - s0) % 1.0) * 2 * math.pi / za)


# ---------------------------------------------------------------------- indicators
#: The vibration indicators, their units and meanings.
INDICATORS: dict[str, tuple[str, str]] = {
    "mean": ("signal", "mean"),
    "rms": ("signal", "RMS of the signal minus its mean"),
    "peak_to_peak": ("signal", "peak-to-peak"),
    "peak": ("signal", "largest |signal - mean|"),
    "crest_factor": ("1", "peak / RMS (sqrt 2 for a sine)"),
    "kurtosis": ("1", "fourth central moment / variance^2 (1.5 for a sine, 3 for Gaussian noise)"),
    "amplitude_fm": ("signal", "amplitude at the mesh frequency"),
    "sideband_energy_ratio": ("1", "sum of the amplitudes of the first n sidebands f_m +- k f_shaft over A(f_m)"),
}


def indicators(t: np.ndarray, x: np.ndarray, f_m: float | None = None, f_shaft: float | None = None,
               n_sidebands: int = 6) -> dict[str, float]:  # fmt: skip
    """Vibration indicators of a sampled signal (see :data:`INDICATORS`).

    Parameters
    ----------
    t, x : ndarray
        Sample times (s) and values.
    f_m : float, optional
        Mesh frequency (Hz); gives ``amplitude_fm``.
    f_shaft : float, optional
        Sideband spacing (Hz), a shaft frequency; with ``f_m`` gives the sideband energy ratio
        SER = sum_{k=1..n} (A(f_m - k f_shaft) + A(f_m + k f_shaft)) / A(f_m), all amplitudes
        fitted together by least squares with the harmonics 2 f_m .. 10 f_m (sidebands at or
        below 0 Hz are left out). Over whole revolutions of the shaft the fit is the Fourier
        amplitude; over other windows the joint fit keeps neighbouring lines from leaking.
    n_sidebands : int
        Sidebands on each side.
    """
    x = np.asarray(x, dtype=float)
    r = x - np.mean(x)
    rms = float(np.sqrt(np.mean(r * r)))
    peak = float(np.max(np.abs(r)))
    out = {"mean": float(np.mean(x)), "rms": rms, "peak_to_peak": float(np.ptp(x)), "peak": peak,
           "crest_factor": peak / rms if rms > 0 else math.nan,
           "kurtosis": float(np.mean(r**4) / rms**4) if rms > 0 else math.nan,
           "amplitude_fm": math.nan, "sideband_energy_ratio": math.nan}  # fmt: skip
    if f_m is not None and f_m > 0:
        side = []
        if f_shaft is not None and f_shaft > 0:
            side = [f for k in range(1, n_sidebands + 1) for f in (f_m - k * f_shaft, f_m + k * f_shaft) if f > 0]
        # the harmonics 2 f_m .. 10 f_m below Nyquist are fitted too (and not reported), so that a
        # window of no whole shaft revolutions does not leak them into the sidebands
        nyquist = 0.5 / float(t[1] - t[0])
        harmonics = [h * f_m for h in range(2, 11) if h * f_m < nyquist]
        amp = sine_amplitudes(t, x, [f_m, *side, *harmonics])
        out["amplitude_fm"] = float(amp[0])
        if side:
            out["sideband_energy_ratio"] = float(np.sum(amp[1 : 1 + len(side)]) / amp[0]) if amp[0] > 0 else math.nan
    return out


class IndicatorResult(AnalysisResult):
    """Vibration indicators of one signal (scalars, see :data:`INDICATORS`) and the signal
    itself (``signal`` (time)) for the plot."""

    kind = "indicators"
    plotter = "indicators"

    def to_dataframe(self) -> "pd.DataFrame":
        """One row: ``variable`` and every indicator (SI)."""
        import pandas as pd

        row = {"variable": self.ds.attrs.get("label", "")}
        row.update({k: float(self.ds[k]) for k in self.names})
        return pd.DataFrame([row])

    @property
    def names(self) -> list[str]:
        """Names of the indicators held."""
        return [k for k in self.ds.data_vars if k != "signal"]

    def as_dict(self) -> dict[str, float]:
        """The indicators as a dict (SI)."""
        return {k: float(self.ds[k]) for k in self.names}


def vibration_indicators(result: "Result", variable: str = "dte", *, mesh: int = 0, node: int | None = None,
                         n_sidebands: int = 6) -> IndicatorResult:  # fmt: skip
    """Vibration indicators of a signal of ``result``.

    Parameters
    ----------
    result : Result
        A simulation result.
    variable, mesh, node
        The signal (see :func:`~gearrotor.analysis.sampling.series`).
    n_sidebands : int
        Sidebands on each side of f_m in the sideband energy ratios.

    Returns
    -------
    IndicatorResult
        RMS, peak-to-peak, peak, crest factor, kurtosis, the amplitude at f_m, the sideband
        energy ratios with the spacing of gear a's shaft (``sideband_energy_ratio``) and of gear
        b's (``sideband_energy_ratio_b``), all with the actual mean speeds; and the fraction
        of time the teeth of mesh ``mesh`` are separated (``separated_fraction``).
    """
    t, x, unit, label = series(result, variable, mesh, node)
    f = frequencies(result, mesh)
    ind = indicators(t, x, f["f_m"], f["f_a"], n_sidebands)
    ind["sideband_energy_ratio_b"] = indicators(t, x, f["f_m"], f["f_b"], n_sidebands)["sideband_energy_ratio"]
    ind["separated_fraction"] = float(np.mean(result.ds["contact"].isel(mesh=mesh).values == 0))
    units = {k: (unit if INDICATORS.get(k, ("1",))[0] == "signal" else "1") for k in ind}
    data = {k: ((), v, {"units": units[k], "long_name": INDICATORS.get(k, ("", k))[1]}) for k, v in ind.items()}
    data["sideband_energy_ratio_b"][2]["long_name"] = "sideband energy ratio with the spacing of gear b's shaft"
    data["separated_fraction"][2]["long_name"] = "fraction of samples with the teeth separated"
    data["signal"] = (("time",), x, {"units": unit, "long_name": label})
    ds = xr.Dataset(data, coords={"time": ("time", t, {"units": "s"})},
                    attrs=_attrs(result, variable=variable, label=label, n_sidebands=n_sidebands, **f))  # fmt: skip
    return IndicatorResult(ds)


__all__ = [
    "SpectrumResult", "OrderSpectrumResult", "SpectrogramResult", "OrbitResult", "PhasePortraitResult",
    "PoincareResult", "IndicatorResult", "amplitude_spectrum", "order_spectrum", "spectrogram", "orbit",
    "phase_portrait", "poincare_section", "indicators", "vibration_indicators", "INDICATORS",
]  # fmt: skip
