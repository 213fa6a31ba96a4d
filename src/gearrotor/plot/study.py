"""Figures of the paper study: DTE of several runs over chosen windows, and their spectra.

The figures are built on :class:`matplotlib.figure.Figure` directly, not through pyplot, so
that they need no GUI backend and leave pyplot's state alone. Every builder takes an ordered
mapping ``label -> Result`` and returns the Figure; :func:`save_png` writes it atomically.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Sequence

from ..results.io import atomic_path
from .figures import dte, spectrum

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from ..results.result import Result

#: Mesh periods in the short window of the DTE figures.
SHORT_WINDOW_MESH_PERIODS = 5


def periods(result: "Result", mesh: int = 0) -> dict[str, float]:
    """Nominal periods of mesh ``mesh`` (s): ``mesh``, ``revolution`` (of gear a) and ``hunting``.

    The hunting period, after which the same pair of teeth meets again, is lcm(z_a, z_b) mesh
    periods (150 for the paper's 25/30 pair).
    """
    ds = result.ds
    t_mesh = 1.0 / float(ds["mesh_frequency"].isel(mesh=mesh))
    za = int(ds["mesh_teeth_a"].isel(mesh=mesh))
    zb = int(ds["mesh_teeth_b"].isel(mesh=mesh))
    return {"mesh": t_mesh, "revolution": za * t_mesh, "hunting": math.lcm(za, zb) * t_mesh}


def _figure(rows: int, row_height: float = 2.6, width: float = 8.0):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, 0.5 + row_height * rows), layout="constrained")
    return fig, fig.subplots(rows, 1, squeeze=False)[:, 0]


def dte_windows(results: Mapping[str, "Result"], windows: Sequence[tuple[str, float]], title: str = "") -> "Figure":
    """DTE of every run against time, one panel per window.

    Parameters
    ----------
    results : mapping
        Label -> Result, drawn in this order.
    windows : sequence of (str, float)
        Panel title and window length (s); each window starts at the first recorded sample.
        A window longer than the record shows the whole record.
    title : str
        Figure title.
    """
    fig, axes = _figure(len(windows))
    first = next(iter(results.values()))
    t0, t_end = float(first.time[0]), float(first.time[-1])
    for ax, (name, length) in zip(axes, windows):
        for i, (label, res) in enumerate(results.items()):
            dte(res, ax=ax, t_span=(t0, t0 + length), label=label, color=f"C{i}")
        shown = min(length, t_end - t0)
        note = "" if shown >= length * (1 - 1e-9) else f", record only {shown * 1e3:.3g} ms"
        ax.set_title(f"{name} ({length * 1e3:.4g} ms{note})", fontsize=9)
        ax.set_xlim(t0, t0 + shown)
    if title:
        fig.suptitle(title)
    return fig


def _mesh_and_revolution(results: Mapping[str, "Result"], title: str) -> "Figure":
    p = periods(next(iter(results.values())))
    n = SHORT_WINDOW_MESH_PERIODS
    return dte_windows(results, [(f"{n} mesh periods", n * p["mesh"]), ("one pinion revolution", p["revolution"])], title)


def healthy_vs_bent(results: Mapping[str, "Result"]) -> "Figure":
    """The paper's Fig. 3: a healthy and a bent pinion shaft, a few mesh periods and one revolution."""
    return _mesh_and_revolution(results, "DTE: healthy and bent pinion shaft")


def bow_sizes(results: Mapping[str, "Result"]) -> "Figure":
    """The paper's Fig. 4: DTE for several bow sizes, a few mesh periods and one revolution."""
    return _mesh_and_revolution(results, "DTE: size of the pinion-shaft bow")


def double_bending(results: Mapping[str, "Result"]) -> "Figure":
    """The paper's Fig. 5: both shafts bent against healthy, a few mesh periods and one hunting period."""
    first = next(iter(results.values()))
    p = periods(first)
    n = SHORT_WINDOW_MESH_PERIODS
    n_hunt = round(p["hunting"] / p["mesh"])
    return dte_windows(results, [(f"{n} mesh periods", n * p["mesh"]),
                                 (f"one hunting period = {n_hunt} mesh periods", p["hunting"])],
                       "DTE: both shafts bent")  # fmt: skip


def spectra(results: Mapping[str, "Result"], title: str = "", f_max: float | None = None) -> "Figure":
    """Amplitude spectra of the DTE, one panel per run, f_m and the shaft frequencies marked."""
    fig, axes = _figure(len(results), row_height=2.2)
    for i, (ax, (label, res)) in enumerate(zip(axes, results.items())):
        spectrum(res, ax=ax, f_max=f_max, label=label, color=f"C{i}")
        if i < len(axes) - 1:
            ax.set_xlabel("")
    for ax in axes[1:]:
        ax.sharex(axes[0])
    if title:
        fig.suptitle(title)
    return fig


def save_png(fig: "Figure", path: str | os.PathLike, dpi: int = 150) -> Path:
    """Write ``fig`` as PNG atomically (temporary file in the same folder, then rename)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi)
    return path


__all__ = ["periods", "dte_windows", "healthy_vs_bent", "bow_sizes", "double_bending", "spectra", "save_png"]
