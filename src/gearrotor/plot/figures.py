"""Figures of results: DTE time history, amplitude spectrum with orders marked, node orbit."""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np

from ..results.metrics import mean_speed
from ..results.signal import amplitude_spectrum

if TYPE_CHECKING:  # pragma: no cover
    from ..results.result import Result


def _axes(ax):
    import matplotlib  # noqa: F401

    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(8, 3.5), layout="constrained")
    return ax


def envelope(t: np.ndarray, y: np.ndarray, columns: int, span: Sequence[float] | None = None) -> np.ndarray:
    """Indices of the samples that draw the same line as all of ``(t, y)`` on ``columns`` columns.

    The interval ``span`` = (t0, t1) (default the first and last time) is cut into
    ``columns`` equal columns (e.g. the pixel columns of the axes); of the samples in each
    column the first, the last, the smallest and the largest are kept, in time order (the
    "M4" reduction). Every column keeps exactly its minimum and maximum, so peaks show, and
    the line enters and leaves each column where the full line does. A record with at most
    4 samples per column is kept whole.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times (s), non-decreasing.
    y : numpy.ndarray
        Values, same length (no NaN).
    columns : int
        Number of columns (>= 1).
    span : (float, float), optional
        Time interval the columns cover (s); samples outside it go to the first/last column.

    Returns
    -------
    numpy.ndarray
        Increasing sample indices.
    """
    t = np.asarray(t, dtype=float)
    n = len(t)
    if columns < 1:
        raise ValueError(f"columns must be >= 1, not {columns}")
    if n <= 4 * columns:
        return np.arange(n)
    t0, t1 = (float(t[0]), float(t[-1])) if span is None else (float(span[0]), float(span[1]))
    width = (t1 - t0) / columns
    if not width > 0:
        return np.arange(n)
    col = np.clip(np.floor((t - t0) / width), 0, columns - 1).astype(np.int64)
    starts = np.flatnonzero(np.r_[True, col[1:] != col[:-1]])
    ends = np.r_[starts[1:], n] - 1
    order = np.lexsort((np.asarray(y), col))  # by column, then by value: the blocks of ``col``
    keep = np.concatenate([starts, ends, order[starts], order[ends]])
    return np.unique(keep)


def dte(result: "Result", ax=None, mesh: int = 0, t_span: Sequence[float] | None = None, label: str | None = None,
        columns: int | None = None, **kw):  # fmt: skip
    """Plot the DTE (um) against time (s); ``t_span`` = (t0, t1) limits the window.

    ``columns`` (e.g. the pixel columns of the axes) draws the line through the samples of
    :func:`envelope` only: the same picture at that resolution, with every column's
    extremes, from a few thousand points however long the record. Default: every sample.
    """
    ax = _axes(ax)
    t = result.time
    d = result.ds["dte"].isel(mesh=mesh).values
    if t_span is not None:
        lo, hi = np.searchsorted(t, t_span[0], "left"), np.searchsorted(t, t_span[1], "right")
        t, d = t[lo:hi], d[lo:hi]
    if columns is not None and len(t):
        keep = envelope(t, d, columns, t_span)
        t, d = t[keep], d[keep]
    ax.plot(t, d * 1e6, label=label, lw=0.8, **kw)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("DTE δ [µm]")
    if label:
        ax.legend(loc="best", fontsize=8, framealpha=0.7)
    return ax


def spectrum(result: "Result", ax=None, mesh: int = 0, variable: str = "dte", f_max: float | None = None,
             label: str | None = None, orders: bool = True, **kw):  # fmt: skip
    """Amplitude spectrum (um) of ``variable`` with f_m, its harmonics and the shaft frequencies marked."""
    ax = _axes(ax)
    ds = result.ds
    f, a = amplitude_spectrum(result.time, ds[variable].isel(mesh=mesh).values)
    fa = abs(mean_speed(ds, int(ds["mesh_node_a"].isel(mesh=mesh)))) / (2 * np.pi)
    fb = abs(mean_speed(ds, int(ds["mesh_node_b"].isel(mesh=mesh)))) / (2 * np.pi)
    fm = int(ds["mesh_teeth_a"].isel(mesh=mesh)) * fa
    f_max = f_max or 3.5 * fm
    sel = f <= f_max
    ax.plot(f[sel], a[sel] * 1e6, lw=0.8, label=label, **kw)
    if orders:
        for k in range(1, int(f_max // fm) + 1):
            ax.axvline(k * fm, color="0.6", ls="--", lw=0.6)
            ax.annotate(f"{k}f_m" if k > 1 else "f_m", (k * fm, 0.97), xycoords=("data", "axes fraction"),
                        ha="left", va="top", fontsize=7, xytext=(2, 0), textcoords="offset points")  # fmt: skip
        for fr, name, height in ((fa, "f_a", 0.97), (fb, "f_b", 0.87)):
            ax.axvline(fr, color="tab:red", ls=":", lw=0.6)
            ax.annotate(name, (fr, height), xycoords=("data", "axes fraction"), ha="left", va="top", fontsize=7,
                        color="tab:red", xytext=(2, 0), textcoords="offset points")  # fmt: skip
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"amplitude of {variable} [µm]")
    if label:
        ax.legend(loc="upper right")
    return ax


def orbit(result: "Result", node: int, ax=None, label: str | None = None, **kw):
    """Orbit of ``node``: y against x (um)."""
    ax = _axes(ax)
    x = result.ds["x"].sel(node=node).values
    y = result.ds["y"].sel(node=node).values
    ax.plot(x * 1e6, y * 1e6, lw=0.6, label=label or f"node {node}", **kw)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [µm]")
    ax.set_ylabel("y [µm]")
    ax.legend(loc="upper right")
    return ax
