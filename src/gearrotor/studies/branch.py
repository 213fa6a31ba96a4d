"""A branch of periodic orbits as a result (:class:`Branch`), built from the continuation's
records, and its checkpoint file (docs/analyses.md, "Continuation").
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.base import AnalysisResult
from .bifurcations import detect

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from .periodic_continuation import ContinuationOptions, _Problem


class Branch(AnalysisResult):
    """A branch of periodic orbits: parameter, norm, metrics, multipliers, stability, bifurcations.

    ``ds`` has the dimension ``point`` (the continuation points in order) with ``parameter``,
    ``arclength``, ``norm``, the metrics, ``stable``, ``spectral_radius``, ``multiplier_re`` /
    ``multiplier_im`` (dimension ``multiplier``) and ``y0``; and the dimension ``bifurcation``
    with ``bif_label``, ``bif_parameter``, ``bif_arclength`` and the metrics there
    (``bif_<metric>``).
    """

    kind = "periodic_branch"
    plotter = "periodic_branch"

    @property
    def parameter(self) -> np.ndarray:
        return self.ds["parameter"].values

    def metric(self, name: str) -> np.ndarray:
        return self.ds[name].values

    @property
    def stable(self) -> np.ndarray:
        return self.ds["stable"].values.astype(bool)

    @property
    def complete(self) -> bool:
        """Whether the branch left the parameter range (past its end, or turned back past its
        start) rather than stopping inside it (``ds.attrs["end"]``, :data:`END_REASONS`; a
        branch saved without it counts as complete)."""
        return self.ds.attrs.get("end", "p1") in ("p1", "p0")

    def end_note(self) -> str:
        """"" where the branch left the range past its end; else what a reader of its plot must
        know: that it stopped inside the range (``INCOMPLETE`` and why), or that it turned back
        and left past its start with the part of the range it did not reach (``NOT REACHED``)."""
        end = self.ds.attrs.get("end", "p1")
        if not self.complete:
            return f"INCOMPLETE: the branch {self.ds.attrs['end_reason']}"
        if end == "p0" and "unreached" in self.ds.attrs:
            a, b = (float(v) for v in np.atleast_1d(self.ds.attrs["unreached"]))
            return (f"the branch turned back and left the range past its start: {a:.6g} .. {b:.6g} NOT REACHED "
                    f"(its orbits lie on other branches: continue from {b:.6g} to reach them)")  # fmt: skip
        return ""

    def bifurcations(self, label: str | None = None) -> list[dict]:
        """The detected bifurcations (dicts: label, parameter, arclength, metrics), in order."""
        out = []
        if "bifurcation" not in self.ds.dims:
            return out
        names = [v for v in self.ds.data_vars if v.startswith("bif_")]
        for i in range(self.ds.sizes["bifurcation"]):
            d = {k[4:]: self.ds[k].values[i].item() for k in names}
            if label is None or d["label"] == label:
                out.append(d)
        return out

    def to_dataframe(self) -> "pd.DataFrame":
        """One row per point: parameter, arclength, norm, the metrics, stability, spectral radius."""
        keep = [v for v in self.ds.data_vars if self.ds[v].dims == ("point",)]
        return self.ds[keep].to_dataframe()

    def save(self, path: str | os.PathLike) -> Path:
        """Write the branch to netCDF (atomically) and its table beside it as CSV (same stem)."""
        from ..results.io import write_netcdf

        path = Path(path)
        ds = self.ds.copy()
        for v in list(ds.data_vars):
            if ds[v].dtype == bool:
                ds[v] = ds[v].astype("int8")
        write_netcdf(ds, path)
        self.to_csv(path.with_suffix(".csv"))
        return path

    def to_csv(self, path: str | os.PathLike) -> Path:
        from ..results.io import atomic_path

        path = Path(path)
        with atomic_path(path) as tmp:
            self.to_dataframe().to_csv(tmp)
        return path

    def plot(self, metric: str = "dte_p2p", ax=None, scale: float = 1.0, **kwargs):
        """The branch: ``metric`` (times ``scale``) against the parameter; stable solid, unstable
        dashed, bifurcations marked (fold o, period doubling s, Neimark-Sacker ^)."""
        from ..plot.periodic import plot_branch

        return plot_branch(self, metric=metric, ax=ax, scale=scale, **kwargs)


class BranchStoppedWarning(UserWarning):
    """A continuation ended before its branch left the parameter range (:attr:`Branch.complete`)."""


class BranchTurnedBackWarning(UserWarning):
    """A branch turned back and left the range past its start: complete as a branch, but the
    part of the range beyond its farthest point holds none of its points (the orbits there
    lie on other branches, which a continuation started from the end of the range reaches)."""


#: Why a branch ends (``Branch.ds.attrs["end"]``): it left the range past its end or, having
#: turned back, past its start (both complete), or it stopped inside the range.
END_REASONS = {
    "p1": "left the range past its end",
    "p0": "turned back and left the range past its start",
    "ds_min": "stopped inside the range: the corrector failed down to the smallest step ds_min",
    "max_points": "stopped inside the range: max_points reached",
}


def _mark_end(branch: "Branch", end: str, parameter: str, p0: float, p1: float, opts: "ContinuationOptions") -> None:
    """Record why ``branch`` ends; warn (:class:`BranchStoppedWarning`) where it stopped inside
    the range, and (:class:`BranchTurnedBackWarning`) where it turned back short of ``p1``."""
    import warnings

    branch.ds.attrs["end"] = end
    branch.ds.attrs["end_reason"] = END_REASONS[end]
    if end == "p0":  # it never reached p1 (it would have ended there): the rest of the range is not covered
        far = (uncovered([branch], p0, p1) or (float(p1),))[0]
        branch.ds.attrs["unreached"] = [far, float(p1)]
        warnings.warn(f"continuation in {parameter}: the branch turned back at {parameter} = {far:.6g} and left "
                      f"the range past its start {p0:.6g}: none of its points lies in {far:.6g} .. {p1:.6g}; the "
                      f"orbits there lie on other branches (a continuation from {p1:.6g} towards {p0:.6g} reaches "
                      "them)", BranchTurnedBackWarning, stacklevel=3)  # fmt: skip
    if not branch.complete:
        p = float(branch.parameter[-1])
        hint = (f"ds_min = {opts.ds_min:g}: a turning point or a contact change it cannot step over; a smaller "
                "ds_max or dp_max, or a start from the other end, may pass it") if end == "ds_min" else (
                f"max_points = {opts.max_points}: raise it")  # fmt: skip
        warnings.warn(f"continuation in {parameter}: the branch stopped at {parameter} = {p:.6g}, inside the "
                      f"range {p0:.6g} .. {p1:.6g}, after {branch.ds.sizes['point']} points ({hint}); the branch "
                      "covers only part of the range", BranchStoppedWarning, stacklevel=3)  # fmt: skip


def uncovered(branches: "list[Branch]", p0: float, p1: float) -> tuple[float, float] | None:
    """The part (from, to) of the range p0 .. p1 that none of ``branches`` reaches: beyond the
    first one's (from ``p0``) farthest point towards ``p1``, and, where there is a second
    (from ``p1`` towards ``p0``), short of its farthest point towards ``p0``; None where they
    cover the range."""
    sign = 1.0 if p1 >= p0 else -1.0
    reach = float(np.max(sign * np.asarray(branches[0].parameter, dtype=float))) * sign
    back = float(p1) if len(branches) < 2 else float(np.min(sign * np.asarray(branches[1].parameter))) * sign
    return None if sign * (back - reach) <= 0 else (reach, back)


def _branch(records: list[dict], parameter: str, opts: "ContinuationOptions", prob: "_Problem") -> Branch:
    import xarray as xr

    n = len(records)
    nmu = max(len(r["mu"]) for r in records)
    mu = np.full((n, nmu), np.nan + 0j)
    for i, r in enumerate(records):
        mu[i, : len(r["mu"])] = r["mu"]
    data = {
        "parameter": ("point", np.array([r["p"] for r in records]), {"long_name": parameter}),
        "arclength": ("point", np.array([r["s"] for r in records]), {"units": "1"}),
        "norm": ("point", np.array([r["norm"] for r in records]), {"units": "1", "long_name": "RMS scaled orbit norm"}),
        "period": ("point", np.array([r["period"] for r in records]), {"units": "s"}),
        "stable": ("point", np.array([bool(r["stable"]) for r in records])),
        "checked": ("point", np.array([bool(r.get("checked", True)) for r in records]),
                    {"long_name": "Floquet multipliers computed at this point (else stability carried)"}),
        "spectral_radius": ("point", np.array([r["rho"] for r in records]), {"units": "1"}),
        "tangent_parameter": ("point", np.array([r.get("tau_p", math.nan) for r in records]), {"units": "1"}),
        "tangent_turn": ("point", np.array([r.get("turn", math.nan) for r in records]),
                         {"units": "rad", "long_name": "turn of the tangent from the previous point"}),
        "multiplier_re": (("point", "multiplier"), mu.real),
        "multiplier_im": (("point", "multiplier"), mu.imag),
        "y0": (("point", "state"), np.array([r["y0"] for r in records]), {"long_name": "state [q, qd] at t0 (SI)"}),
    }
    for m in opts.metrics:
        data[m] = ("point", np.array([r["metrics"][m] for r in records]))
    if prob.krylov:
        data["multiplier_residual"] = ("point", np.array([r.get("mu_residual", math.nan) for r in records]),
                                       {"units": "1", "long_name": "bound of the recycled multipliers' Ritz residual"})
    if any("mu_check" in r for r in records):
        chk = np.full((n, nmu), np.nan + 0j)
        for i, r in enumerate(records):
            m = r.get("mu_check", np.empty(0, complex))[:nmu]
            chk[i, : len(m)] = m
        data["multiplier_check_re"] = (("point", "multiplier"), chk.real)
        data["multiplier_check_im"] = (("point", "multiplier"), chk.imag)
    bifs = detect(records, opts.shooting.stability_tol, opts.metrics)
    if bifs:
        data["bif_label"] = ("bifurcation", np.array([b["label"] for b in bifs], dtype=object).astype(str))
        data["bif_parameter"] = ("bifurcation", np.array([b["parameter"] for b in bifs]))
        data["bif_arclength"] = ("bifurcation", np.array([b["arclength"] for b in bifs]))
        for m in opts.metrics:
            data[f"bif_{m}"] = ("bifurcation", np.array([b[m] for b in bifs]))
    ds = xr.Dataset(data, attrs={"parameter": parameter, "t0": prob.t0, "steps_per_period": prob.steps,
                                 "periods": prob.periods,
                                 "p0": prob.p0, "width": prob.width})  # fmt: skip
    ds["scale"] = ("state", prob.D / prob.weight)
    # what a resumed continuation needs: the unknowns, the last tangent and step
    ds["x"] = (("point", "unknown"), np.array([r["x"] for r in records]))
    tau, step = getattr(prob, "last", (np.full(ds.sizes["unknown"] + 1, np.nan), math.nan))
    ds["last_tangent"] = ("tangent", tau)
    ds.attrs["ds"] = step
    return Branch(ds)


# ---------------------------------------------------------------------- checkpoints
def _save_checkpoint(path, records, tau, ds, parameter, prob) -> None:
    prob.last = (np.asarray(tau), float(ds))
    if path is None:
        return
    _branch(records, parameter, prob.opts, prob).save(path)


def _load_checkpoint(path):
    if path is None or not Path(path).exists():
        return None
    import xarray as xr

    with xr.open_dataset(path) as d:
        d = d.load()
    mu = d["multiplier_re"].values + 1j * d["multiplier_im"].values
    metric_names = [v for v in d.data_vars if d[v].dims == ("point",) and v not in (
        "parameter", "arclength", "norm", "period", "stable", "spectral_radius", "tangent_parameter", "checked",
        "multiplier_residual", "tangent_turn")]
    records = []
    for i in range(d.sizes["point"]):
        m = mu[i]
        records.append({"p": float(d["parameter"][i]), "s": float(d["arclength"][i]), "x": d["x"].values[i],
                        "y0": d["y0"].values[i], "mu": m[np.isfinite(m)], "stable": bool(d["stable"][i]),
                        "rho": float(d["spectral_radius"][i]), "norm": float(d["norm"][i]),
                        "period": float(d["period"][i]), "tau_p": float(d["tangent_parameter"][i]),
                        "checked": bool(d["checked"][i]) if "checked" in d else True,
                        "turn": float(d["tangent_turn"][i]) if "tangent_turn" in d else math.nan,
                        "metrics": {k: float(d[k][i]) for k in metric_names}})  # fmt: skip
    return {"records": records, "tau": d["last_tangent"].values, "ds": d.attrs["ds"], "scale": d["scale"].values,
            "t0": float(d.attrs["t0"])}


__all__ = ["Branch", "BranchStoppedWarning", "BranchTurnedBackWarning", "END_REASONS", "uncovered"]
