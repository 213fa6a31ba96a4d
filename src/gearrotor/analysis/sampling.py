"""Sampling helpers for the signal analyses: signal selection, actual shaft angles, and local
cubic interpolation of sampled signals (values and rates) at arbitrary times.

The actual angle of node i is phi_i(t) = omega_i t + alpha_i t^2 / 2 + theta_i(t) (docs/model.md
§2; alpha the nominal angular acceleration of a speed ramp); here it is measured in the
node's direction of rotation, sigma_i phi_i with sigma_i = sign(omega_i), so that it grows.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np
import xarray as xr

from ..errors import ConfigError
from ..results.metrics import mean_speed

if TYPE_CHECKING:  # pragma: no cover
    from ..results.result import Result


def series(result: "Result", variable: str = "dte", mesh: int = 0,
           node: int | None = None) -> tuple[np.ndarray, np.ndarray, str, str]:  # fmt: skip
    """A recorded signal: (time (s), values (SI), unit, label).

    Parameters
    ----------
    result : Result
        A simulation result.
    variable : str
        A variable of ``result.ds`` with dim ``time``: a mesh variable (``"dte"``, ``"te"``,
        ``"mesh_force"``, ...), a node variable (``"x"``, ``"y"``, ``"theta"``, ...) or a bearing
        load (``"bearing_fx"``, ``"bearing_fy"``).
    mesh : int
        Index of the mesh, for a mesh variable.
    node : int, optional
        Global node number for a node variable, or the bearing's node for a bearing load.
    """
    ds = result.ds
    if variable not in ds or "time" not in ds[variable].dims:
        names = sorted(v for v in ds.data_vars if "time" in ds[v].dims)
        raise ConfigError("variable", f"unknown signal {variable!r}; expected one of {names}")
    da = ds[variable]
    label = variable
    if "mesh" in da.dims:
        if not 0 <= mesh < ds.sizes["mesh"]:
            raise ConfigError("mesh", f"mesh index {mesh!r} is out of range 0..{ds.sizes['mesh'] - 1}")
        da = da.isel(mesh=mesh)
        label = variable if ds.sizes["mesh"] == 1 else f"{variable} ({ds['mesh'].values[mesh]})"
    for dim in ("node", "bearing"):
        if dim in da.dims:
            if node is None or node not in ds[dim].values:
                raise ConfigError("node", f"the signal {variable!r} needs a node: one of {list(ds[dim].values)}")
            da = da.sel({dim: node})
            label = f"{variable} (node {node})"
    return ds["time"].values, np.asarray(da.values, dtype=float), da.attrs.get("units", ""), label


def gear_nodes(result: "Result", mesh: int = 0) -> tuple[int, int, int]:
    """Nodes of gears a and b of mesh ``mesh`` and the teeth z_a."""
    ds = result.ds
    sel = {"mesh": mesh}
    return int(ds["mesh_node_a"].isel(sel)), int(ds["mesh_node_b"].isel(sel)), int(ds["mesh_teeth_a"].isel(sel))


def shaft_angle(result: "Result", node: int) -> np.ndarray:
    """Actual angle of ``node`` in its direction of rotation at every sample (rad, unwrapped)."""
    ds = result.ds
    t = ds["time"].values
    w0, a0 = _nominal(ds, node)
    sigma = 1.0 if w0 >= 0 else -1.0
    return sigma * (w0 * t + 0.5 * a0 * t * t + ds["theta"].sel(node=node).values)


def _nominal(ds, node: int) -> tuple[float, float]:
    w0 = float(ds["nominal_speed"].sel(node=node))
    a0 = float(ds["nominal_acceleration"].sel(node=node)) if "nominal_acceleration" in ds else 0.0
    return w0, a0


def frequencies(result: "Result", mesh: int = 0) -> dict[str, float]:
    """Actual mean rotation frequencies of the shafts of gears a, b and the mesh frequency (Hz)."""
    na, nb, za = gear_nodes(result, mesh)
    fa = abs(mean_speed(result.ds, na)) / (2 * math.pi)
    fb = abs(mean_speed(result.ds, nb)) / (2 * math.pi)
    return {"f_a": fa, "f_b": fb, "f_m": za * fa}


def _stencil(t: np.ndarray, tq: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Four-point Lagrange stencil on a uniform grid: first index, weights, weight rates (1/s)."""
    dt = float(t[1] - t[0])
    n = len(t)
    if n < 4:
        raise ConfigError("duration", "a signal of at least 4 samples is needed")
    i = np.clip(np.floor((tq - t[0]) / dt).astype(np.int64), 1, n - 3)
    u = (tq - t[i]) / dt
    w = np.stack([-u * (u - 1) * (u - 2) / 6, (u + 1) * (u - 1) * (u - 2) / 2,
                  -(u + 1) * u * (u - 2) / 2, (u + 1) * u * (u - 1) / 6])  # fmt: skip
    dw = np.stack([-(3 * u * u - 6 * u + 2) / 6, (3 * u * u - 4 * u - 1) / 2,
                   -(3 * u * u - 2 * u - 2) / 2, (3 * u * u - 1) / 6]) / dt  # fmt: skip
    return i - 1, w, dw, dt


def interpolate(t: np.ndarray, y: np.ndarray, tq: np.ndarray, rate: bool = False):
    """Local cubic (4-point Lagrange) interpolation of uniformly sampled ``y`` at times ``tq``.

    ``y`` may have more dims after time (axis 0). Returns the values, and with ``rate=True``
    also the time derivative of the interpolant.
    """
    i0, w, dw, _ = _stencil(t, np.asarray(tq, dtype=float))
    idx = i0[None, :] + np.arange(4)[:, None]
    yy = y[idx]  # (4, nq, ...)
    shape = (4, len(i0)) + (1,) * (y.ndim - 1)
    val = np.sum(w.reshape(shape) * yy, axis=0)
    if not rate:
        return val
    return val, np.sum(dw.reshape(shape) * yy, axis=0)


def times_at_angles(result: "Result", node: int, levels: np.ndarray) -> np.ndarray:
    """Times (s) at which the actual angle of ``node`` (see :func:`shaft_angle`) equals ``levels``.

    Linear interpolation, then Newton steps on the local cubic interpolant of theta. The angle
    must grow monotonically over the record (the shaft must not turn backwards).
    """
    ds = result.ds
    t = ds["time"].values
    phi = shaft_angle(result, node)
    if np.any(np.diff(phi) <= 0):
        raise ConfigError("node", f"the angle of node {node} does not grow monotonically over the record")
    w0, a0 = _nominal(ds, node)
    sigma = 1.0 if w0 >= 0 else -1.0
    theta = ds["theta"].sel(node=node).values
    levels = np.asarray(levels, dtype=float)
    tq = np.interp(levels, phi, t)
    for _ in range(3):
        th, thd = interpolate(t, theta, tq, rate=True)
        f = sigma * (w0 * tq + 0.5 * a0 * tq * tq + th) - levels
        fd = sigma * (w0 + a0 * tq + thd)
        tq = np.clip(tq - f / fd, t[0], t[-1])
    return tq


def rate(t: np.ndarray, x: np.ndarray, method: str = "central") -> np.ndarray:
    """Time derivative of a uniformly sampled signal (unit of x per s).

    ``"central"``: second-order central differences (one-sided at the ends);
    ``"spectral"``: differentiation in the Fourier domain, which takes the record as one period
    of a periodic signal: exact for a band-limited signal over whole periods, it rings near the
    ends otherwise.
    """
    if method == "central":
        return np.gradient(x, t, edge_order=2)
    if method == "spectral":
        n = len(x)
        k = 2j * np.pi * np.fft.rfftfreq(n, float(t[1] - t[0]))
        if n % 2 == 0:
            k[-1] = 0.0  # the Nyquist bin has no well-defined derivative
        return np.fft.irfft(k * np.fft.rfft(x), n)
    raise ConfigError("method", f"unknown derivative method {method!r}; expected 'central' or 'spectral'")


def sine_amplitudes(t: np.ndarray, x: np.ndarray, freqs) -> np.ndarray:
    """Amplitudes of sinusoids at ``freqs`` (Hz) fitted together to x(t) with a constant (least squares).

    Fitting them together keeps neighbouring frequencies (sidebands) from leaking into each
    other when the window does not hold whole periods of all of them.
    """
    t = np.asarray(t, dtype=float)
    freqs = np.atleast_1d(np.asarray(freqs, dtype=float))
    w = 2 * np.pi * freqs[None, :] * (t - t[0])[:, None]
    A = np.column_stack([np.ones_like(t), np.cos(w), np.sin(w)])
    coef, *_ = np.linalg.lstsq(A, np.asarray(x, dtype=float), rcond=None)
    n = len(freqs)
    return np.hypot(coef[1 : 1 + n], coef[1 + n :])


def signal_attrs(result: "Result", **extra) -> dict:
    """Attributes of a signal analysis of ``result``: its source and version, and ``extra``
    (those not None)."""
    src = result.ds.attrs
    attrs = {"source": src.get("title", ""), "gearrotor_version": src.get("gearrotor_version", "")}
    attrs.update({k: v for k, v in extra.items() if v is not None})
    return attrs


def time_dataset(result: "Result", data: dict, t: np.ndarray, **attrs) -> xr.Dataset:
    """A dataset of ``data`` along the time axis ``t`` (s), with :func:`signal_attrs` of ``result``."""
    return xr.Dataset(data, coords={"time": ("time", t, {"units": "s"})}, attrs=signal_attrs(result, **attrs))


def markers(names: Sequence[str], values: Sequence[float]) -> dict:
    """Data variables ``marker_value`` and ``marker_label`` (dim ``marker``) of a spectrum."""
    return {"marker_value": (("marker",), np.asarray(values, dtype=float)),
            "marker_label": (("marker",), np.asarray(list(names), dtype=object))}  # fmt: skip


__all__ = ["series", "gear_nodes", "shaft_angle", "frequencies", "interpolate", "times_at_angles", "rate",
           "sine_amplitudes", "signal_attrs", "time_dataset", "markers"]  # fmt: skip
