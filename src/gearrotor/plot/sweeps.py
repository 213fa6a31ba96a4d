"""Figures of the continuation and run-up studies: response curves, Poincaré points, waterfalls.

Built on :class:`matplotlib.figure.Figure` directly (no pyplot state, no GUI backend needed),
like :mod:`gearrotor.plot.study`; pass ``ax`` (or ``axes``) to draw into existing axes.
Lengths are shown in µm.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..studies.runup import RunUp
    from ..studies.sweep import ContinuationResult

#: Line style of each sweep direction: (marker, line style, label).
DIRECTION_STYLE = {"up": ("^", "-", "sweep up"), "down": ("v", "--", "sweep down")}
_LENGTH = 1e6  # m -> µm


def new_figure(rows: int = 1, cols: int = 1, width: float = 7.0, row_height: float = 3.0):
    """A constrained-layout Figure and its axes array (rows x cols, squeezed to 1-D)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, 0.4 + row_height * rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False).ravel())
    return fig, axes


def _x(result: "ContinuationResult", x: str | None) -> tuple[np.ndarray, str]:
    ds = result.ds
    if x is None:
        x = "speed_rpm" if "speed_rpm" in ds.coords else "value"
    arr = ds[x].values
    units = ds[x].attrs.get("units", "")
    label = ds[x].attrs.get("long_name", x) if x != "value" else result.parameter
    return arr, f"{label} [{units}]" if units else label


def _scaled(units: str) -> tuple[float, str]:
    return (_LENGTH, "µm") if units == "m" else (1.0, units or "-")


def response(result: "ContinuationResult", metrics: Sequence[str] = ("dte_rms", "dte_p2p"), x: str | None = None,
             axes: Sequence["Axes"] | None = None, title: str = "") -> "Figure":  # fmt: skip
    """``metrics`` against the swept parameter, one panel per metric, both directions.

    ``x`` names the coordinate on the horizontal axis (``"speed_rpm"``, ``"mesh_frequency"`` or
    ``"value"``; default rpm for a frequency sweep).
    """
    if axes is None:
        fig, axes = new_figure(len(metrics), 1, row_height=2.6)
    else:
        fig = axes[0].figure
    xs, xlabel = _x(result, x)
    for ax, name in zip(axes, metrics):
        da = result.ds[name]
        factor, unit = _scaled(da.attrs.get("units", ""))
        for i, d in enumerate(result.directions):
            marker, ls, label = DIRECTION_STYLE.get(d, ("o", "-", d))
            ax.plot(xs, da.sel(direction=d).values * factor, marker=marker, ls=ls, ms=4, lw=1.0, color=f"C{i}",
                    label=label)  # fmt: skip
        ax.set_ylabel(f"{name.replace('_', ' ')} [{unit}]")
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.legend(loc="best", fontsize=8)
    axes[len(metrics) - 1].set_xlabel(xlabel)
    if title:
        fig.suptitle(title)
    return fig


def poincare(result: "ContinuationResult", ax: "Axes | None" = None, x: str | None = None, title: str = "",
             size: float = 4.0) -> "Axes":  # fmt: skip
    """The Poincaré points of the DTE (µm, once per mesh period) against the swept parameter."""
    if ax is None:
        _, axs = new_figure(1, 1, row_height=3.6)
        ax = axs[0]
    xs, xlabel = _x(result, x)
    ds = result.ds
    for i, d in enumerate(result.directions):
        pts = ds["poincare"].sel(direction=d).values  # (value, point)
        xx = np.repeat(xs[:, None], pts.shape[1], axis=1)
        ok = np.isfinite(pts)
        marker, _, label = DIRECTION_STYLE.get(d, ("o", "-", d))
        ax.scatter(xx[ok], pts[ok] * _LENGTH, s=size, marker=marker, color=f"C{i}", label=label, alpha=0.7,
                   linewidths=0)  # fmt: skip
    ax.set_xlabel(xlabel)
    ax.set_ylabel("DTE at the mesh section [µm]")
    ax.grid(True, lw=0.3, alpha=0.5)
    if len(result.directions) > 1:
        ax.legend(loc="best", fontsize=8, markerscale=2)
    if title:
        ax.set_title(title)
    return ax


def waterfall(runup: "RunUp", ax: "Axes | None" = None, f_max: float | None = None, db: bool = False,
              orders: Sequence[float] = (1.0, 2.0, 3.0), title: str = "") -> "Axes":  # fmt: skip
    """Waterfall of a run-up: DTE amplitude spectra of successive windows (colour) against the
    input speed (rpm) and frequency, with mesh orders (multiples of f_m) drawn as lines."""
    if ax is None:
        _, axs = new_figure(1, 1, row_height=4.0)
        ax = axs[0]
    wf = runup.waterfall()
    f = wf["frequency"].values
    rpm = wf["speed_rpm"].values
    amp = wf.values * _LENGTH
    fm = wf["mesh_frequency"].values
    f_max = f_max or 1.2 * max(orders) * float(np.max(fm))
    sel = f <= f_max
    z = 20 * np.log10(np.maximum(amp[:, sel], 1e-12)) if db else amp[:, sel]
    mesh = ax.pcolormesh(f[sel], rpm, z, shading="nearest", cmap="viridis")
    ax.figure.colorbar(mesh, ax=ax, label="amplitude [dB re 1 µm]" if db else "DTE amplitude [µm]")
    for k in orders:
        ax.plot(k * fm, rpm, color="w", lw=0.8, ls="--")
        inside = np.nonzero(k * fm <= f_max)[0]
        if len(inside):
            i = inside[np.argmax(rpm[inside])]
            ax.annotate(f"{k:g} f_m", (k * fm[i], rpm[i]), color="w", fontsize=7, ha="right", va="top",
                        xytext=(-3, -3), textcoords="offset points")  # fmt: skip
    ax.set_xlim(0, f_max)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("input speed [rpm]")
    if title:
        ax.set_title(title)
    return ax


def runup_orders(runup: "RunUp", ax: "Axes | None" = None, orders: Sequence[float] = (1.0, 2.0)) -> "Axes":
    """Order tracks of a run-up: the DTE amplitude at multiples of the mesh frequency against speed."""
    if ax is None:
        _, axs = new_figure(1, 1)
        ax = axs[0]
    df = runup.to_dataframe()
    rpm = df["speed [rpm]"].values
    ax.plot(rpm, df["dte_rms [m]"].values * _LENGTH, color="k", lw=1.0, label="RMS")
    for i, k in enumerate(orders):
        col = f"order_{k:g}fm [m]"
        if col in df:
            ax.plot(rpm, df[col].values * _LENGTH, lw=1.0, color=f"C{i}", label=f"{k:g} f_m")
    ax.set_xlabel("input speed [rpm]")
    ax.set_ylabel("DTE [µm]")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(loc="best", fontsize=8)
    return ax


def save_png(fig, path, dpi: int = 120):
    """Write a Figure (or the Figure of an Axes) as PNG atomically."""
    from .study import save_png as _save

    return _save(getattr(fig, "figure", fig), path, dpi=dpi)


__all__ = ["response", "poincare", "waterfall", "runup_orders", "save_png", "new_figure", "DIRECTION_STYLE"]
