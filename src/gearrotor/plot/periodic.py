"""Branches of periodic orbits (:class:`~gearrotor.studies.branch.Branch`).

Built on :class:`matplotlib.figure.Figure` directly, like :mod:`gearrotor.plot.sweeps`; pass
``ax`` to draw into existing axes (``ax.figure.savefig(...)`` writes the figure).
"""

from __future__ import annotations

import numpy as np

#: Markers of the bifurcation labels.
MARKERS = {"fold": ("o", "fold"), "period_doubling": ("s", "period doubling"),
           "neimark_sacker": ("^", "Neimark-Sacker")}  # fmt: skip


def plot_branch(branch, metric: str = "dte_p2p", ax=None, scale: float = 1.0, xscale: float = 1.0,
                xlabel: str | None = None, ylabel: str | None = None, color: str = "C0", label: str | None = None):  # fmt: skip
    """``metric`` (times ``scale``) against the parameter (times ``xscale``): stable stretches
    solid, unstable ones dashed, bifurcations marked. Returns the axes."""
    if ax is None:
        from .sweeps import new_figure

        _, axes = new_figure(1, 1, width=6.4, row_height=3.6)
        ax = np.atleast_1d(axes)[0]
    p = branch.parameter * xscale
    y = branch.metric(metric) * scale
    st = branch.stable
    start = 0
    first = {True: True, False: True}
    for k in range(1, len(p) + 1):
        if k == len(p) or st[k] != st[start]:
            end = min(k + 1, len(p))  # join the stretches
            s = bool(st[start])
            lab = None
            if first[s]:
                lab = f"{label + ': ' if label else ''}{'stable' if s else 'unstable'}"
                first[s] = False
            ax.plot(p[start:end], y[start:end], "-" if s else "--", color=color, label=lab)
            start = k
    seen = set(ax.get_legend_handles_labels()[1])  # a marker already in the legend (another branch's) once
    for b in branch.bifurcations():
        mk, name = MARKERS.get(b["label"], ("x", b["label"]))
        ax.plot(b["parameter"] * xscale, b[metric] * scale, mk, color="k", mfc="none",
                label=None if name in seen else name)  # fmt: skip
        seen.add(name)
    ax.set_xlabel(xlabel or str(branch.ds.attrs.get("parameter", "parameter")))
    ax.set_ylabel(ylabel or metric)
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    return ax


__all__ = ["plot_branch", "MARKERS"]
