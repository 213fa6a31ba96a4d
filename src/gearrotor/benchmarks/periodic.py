"""Benchmark: a frequency-response curve by continuation against the up/down sweep (issue 10).

The paper preset (docs/model.md §11, rectangular mesh stiffness, ``torque`` law) at a reduced
input torque (:data:`TORQUE`) over a speed range around the primary mesh resonance, where the
mesh loses contact (``separated_fraction`` > 0 on the curve):

(a) the time-domain sweep (:func:`gearrotor.studies.frequency_sweep`, default
    :class:`~gearrotor.studies.SweepOptions`: 200 settling and 50 recorded mesh periods per
    speed, twice the settling from the static equilibrium), up and down, on one worker;
(b) the pseudo-arclength continuation (:func:`gearrotor.studies.continue_orbits`,
    Newton-Krylov shooting, the Floquet multipliers at every point from the recycled model of
    the monodromy, :mod:`gearrotor.analysis.floquet_recycling`) over the same range, its parameter step at
    most the sweep's speed spacing (``dp_max``), the orbits sampled as the sweep samples
    (64 per mesh period). Where the branch does not reach the end (it turns back and leaves
    the range past its start, :class:`~gearrotor.studies.BranchTurnedBackWarning`, or stops
    inside it), a second continuation from the end towards the start covers the rest
    (:func:`~gearrotor.studies.continue_from_both_ends`); the costs are those of both.

Accuracy: at every sweep speed and direction whose steady state is period-1 (the sweep's own
Poincaré criterion), the DTE RMS and peak-to-peak of the stable branch, interpolated at that
speed by the cubic through the four nearest points of a stable stretch that spans it (the
nearest in value where several do), against the sweep's. Cost: wall time (noisy on a shared machine) and integrated mesh periods
(machine-independent: each sweep step integrates its settling and recorded periods; the
continuation counts every period its maps integrate, the first orbit's settling included).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

#: Input torque (N m), the preset's.
TORQUE = 50.0
#: Amplitude (m) of the first harmonic of the static transmission error (0 in the preset).
STATIC_TE = 3e-6
#: Periods integrated from the static equilibrium before the first orbit's shooting.
SETTLE = 100
#: GMRES tolerance of the continuation's Newton steps and tangents (inexact Newton: the
#: corrector's residual is measured on the period map itself).
KRYLOV_TOL = 1e-3
#: Floquet multipliers computed at each continuation point (the largest; the ShootingOptions
#: default, 8).
MULTIPLIERS = 8
#: Speed range (rpm) around the primary mesh resonance (about 20 000 rpm, the mesh loses
#: contact from about 19 000 to 21 000 rpm) and number of sweep speeds; full and quick.
RANGES = {False: (18500.0, 22500.0, 21), True: (19000.0, 19400.0, 3)}


def system_at(speed: float, torque: float = TORQUE, te: float = STATIC_TE):
    """The paper preset at input speed ``speed`` (rad/s) and input torque ``torque`` (N m),
    with a first-harmonic static transmission error of amplitude ``te`` (m)."""
    from ..model.presets import paper

    s = paper()
    mesh = replace(s.meshes[0], static_te=((float(te), 0.0),)) if te else s.meshes[0]
    return replace(s, meshes=(mesh,), drive=replace(s.drive, input_speed=float(speed), input_torque=float(torque)))


def frequency_response(quick: bool = False, rpm_range: tuple[float, float, int] | None = None,
                       torque: float = TORQUE, stability_every: int = 1, multipliers: str = "recycled",
                       check: bool = False, count: int = MULTIPLIERS) -> dict:  # fmt: skip
    """Run (a) and (b) of the module docstring; return costs, accuracy and the curves.

    Parameters
    ----------
    quick : bool
        The short range of :data:`RANGES` (for the tests).
    rpm_range : (float, float, int), optional
        (first rpm, last rpm, number of sweep speeds) instead of :data:`RANGES`.
    torque : float
        Input torque (N m).
    stability_every : int
        Floquet multipliers at every n-th continuation point (and after folds), see
        :class:`~gearrotor.studies.ContinuationOptions`.
    multipliers : str
        ``"recycled"`` (from the recycled model of the monodromy) or ``"arnoldi"`` (from
        scratch at every point), :class:`~gearrotor.studies.ContinuationOptions`.
    count : int
        Floquet multipliers computed at each point (``krylov_multipliers``, the largest).
    check : bool
        Also the multipliers of the dense monodromy at every point (not counted in the cost;
        ``multiplier_check``): the result's ``multiplier_max_diff`` is the largest distance
        from one of the leading ``krylov_multipliers`` to the nearest of those, over those
        whose modulus exceeds the smallest of the check's by 1e-4 (a tie at the edge of the
        set may rank outside it).

    A branch that does not reach the end of the range (stopped inside it,
    :attr:`~gearrotor.studies.Branch.complete` false, or turned back out past its start) gets
    NaN cost ratios, and :func:`report` says so.
    """
    from functools import partial

    from ..analysis.periodic import ShootingOptions
    from ..studies.both_ends import continue_from_both_ends
    from ..studies.branch import uncovered
    from ..studies.periodic_continuation import ContinuationOptions
    from ..studies.sweep import SweepOptions, frequency_sweep
    from ..model.elements import rpm

    lo, hi, n = rpm_range or RANGES[quick]
    speeds = np.linspace(rpm(lo), rpm(hi), n)
    of = partial(system_at, torque=torque)
    sopts = SweepOptions()
    of(speeds[0]).validate()
    t = time.perf_counter()
    sweep = frequency_sweep(of, speeds, options=sopts, workers=1)
    sweep_wall = time.perf_counter() - t
    first = sopts.first_settle_periods if sopts.first_settle_periods is not None else 2 * sopts.settle_periods
    sweep_periods = 2 * (n * (sopts.settle_periods + sopts.record_periods) + first - sopts.settle_periods)

    copts = ContinuationOptions(dp_max=1.0 / (n - 1), ds=0.02, max_points=40 * n, stability_every=stability_every,
                                multipliers=multipliers, multiplier_check=check,
                                shooting=ShootingOptions(jacobian="krylov", settle_periods=SETTLE, krylov_tol=KRYLOV_TOL,
                                                         krylov_multipliers=count, min_samples=sopts.samples_per_period))  # fmt: skip
    import warnings

    from ..studies.periodic_continuation import BranchStoppedWarning, BranchTurnedBackWarning

    t = time.perf_counter()
    with warnings.catch_warnings():  # an incomplete branch is reported below, its ratios refused
        warnings.simplefilter("ignore", BranchStoppedWarning)
        warnings.simplefilter("ignore", BranchTurnedBackWarning)
        # where the branch does not reach the end, the rest from the other end
        branches = continue_from_both_ends(of, float(speeds[0]), float(speeds[-1]), parameter="input_speed",
                                           options=copts)  # fmt: skip
        branch = branches[0]
    cont_wall = time.perf_counter() - t
    cont_periods = sum(float(b.ds.attrs["integrated_periods"]) for b in branches)
    stab_periods = sum(float(b.ds.attrs.get("stability_periods", 0.0)) for b in branches)

    cmp = compare(sweep, branches)
    # the branches cover what the sweep covers where no part of the range lies beyond them (the
    # first left the range past its end, or the second came back past the first's farthest
    # point) and the last one left the range: else their costs compare nothing
    covers = uncovered(branches, float(speeds[0]), float(speeds[-1])) is None and branches[-1].complete
    whole = 1.0 if covers else math.nan
    end = branch.ds.attrs["end_reason"]
    if len(branches) == 2:
        end = (f"{end} (farthest point {np.max(branch.parameter) * 30 / math.pi:.0f} rpm); the continuation from "
               f"the end {branches[1].ds.attrs['end_reason']}")  # fmt: skip
    diff = math.nan
    if check:
        diff = 0.0
        for b_ in branches:
            z = b_.ds["multiplier_re"].values + 1j * b_.ds["multiplier_im"].values
            zc = b_.ds["multiplier_check_re"].values + 1j * b_.ds["multiplier_check_im"].values
            for a, b in zip(z, zc):
                a, b = a[np.isfinite(a)], b[np.isfinite(b)]
                # ours inside the check's set: a multiplier whose modulus ties with the check's
                # smallest kept one (within 1e-4) may rank just outside it (at 20 860 rpm, 60 N m,
                # the fourth pair -0.8853 +- 0.4110i, modulus 0.97606, against -0.1400 +- 0.9660i,
                # 0.97609: both are eigenvalues of the dense monodromy)
                a = a[np.abs(a) > np.min(np.abs(b)) + 1e-4] if b.size else a
                if a.size and b.size:
                    diff = max(diff, max(float(np.min(np.abs(b - m))) for m in a))
    return {
        "torque_Nm": torque, "rpm": [lo, hi], "speeds": n,
        "sweep": {"wall_s": sweep_wall, "periods": float(sweep_periods),
                  "settle_periods": sopts.settle_periods, "record_periods": sopts.record_periods},
        "continuation": {"wall_s": cont_wall, "periods": cont_periods, "branches": len(branches),
                         "points": sum(int(b.ds.sizes["point"]) for b in branches),
                         "folds": sum(len(b.bifurcations("fold")) for b in branches),
                         "unstable_points": sum(int(np.sum(~b.stable)) for b in branches),
                         "complete": covers,
                         "end": end, "last_rpm": float(branches[-1].parameter[-1] * 30 / math.pi)},
        "ratio_periods": whole * sweep_periods / cont_periods, "ratio_wall": whole * sweep_wall / cont_wall,
        "stability_periods": stab_periods,
        "ratio_periods_curve": whole * sweep_periods / (cont_periods - stab_periods),
        "stability_every": copts.stability_every, "multipliers": multipliers, "multiplier_max_diff": diff,
        "multiplier_checked_points": sum(int(np.sum(b.ds["checked"].values)) for b in branches),
        "max_separated_fraction": max(float(np.nanmax(b.metric("separated_fraction"))) for b in branches),
        "max_separated_fraction_sweep": float(np.nanmax(sweep.ds["separated_fraction"].values)),
        "compared": cmp["compared"], "rms_max_rel_diff": cmp["rms"], "p2p_max_rel_diff": cmp["p2p"],
        "not_compared": cmp["skipped"],
        "curves": {"sweep_speed_rpm": list(speeds * 30 / math.pi),
                   "sweep_up_dte_rms": list(sweep.metric("dte_rms", "up")),
                   "sweep_down_dte_rms": list(sweep.metric("dte_rms", "down")),
                   "branch_speed_rpm": list(branch.parameter * 30 / math.pi),
                   "branch_dte_rms": list(branch.metric("dte_rms")), "branch_stable": [bool(b) for b in branch.stable],
                   "branches": [{"speed_rpm": list(b.parameter * 30 / math.pi), "dte_rms": list(b.metric("dte_rms")),
                                 "stable": [bool(v) for v in b.stable]} for b in branches]},
    }  # fmt: skip


def compare(sweep, branches) -> dict:
    """Largest relative differences of the DTE RMS and p2p between the sweep's period-1 steps
    and the stable stretches of the branch (or of any of a sequence of branches) at the same
    speeds (module docstring)."""
    if not isinstance(branches, (list, tuple)):
        branches = [branches]
    out = {"rms": 0.0, "p2p": 0.0, "compared": 0, "skipped": 0}
    for d in sweep.directions:
        per = sweep.metric("poincare_period", d)
        for i, w in enumerate(sweep.values):
            if per[i] != 1:
                out["skipped"] += 1
                continue
            best = None
            for branch in branches:
                p, st = branch.parameter, branch.stable
                for k in range(len(p) - 1):  # stable stretches of the branch that span w
                    if not (st[k] and st[k + 1]) or not min(p[k], p[k + 1]) <= w <= max(p[k], p[k + 1]):
                        continue
                    vals = {m: _local_cubic(p, branch.metric(m), st, k, w) for m in ("dte_rms", "dte_p2p")}
                    dev = abs(vals["dte_rms"] / sweep.metric("dte_rms", d)[i] - 1)
                    if best is None or dev < best[0]:
                        best = (dev, abs(vals["dte_p2p"] / sweep.metric("dte_p2p", d)[i] - 1))
            if best is None:
                out["skipped"] += 1
                continue
            out["compared"] += 1
            out["rms"], out["p2p"] = max(out["rms"], best[0]), max(out["p2p"], best[1])
    return out


def _local_cubic(p: np.ndarray, y: np.ndarray, stable: np.ndarray, k: int, w: float) -> float:
    """y at parameter w between points k and k + 1: the cubic through the (up to) four points
    k - 1 .. k + 2 of the same stable stretch, monotone in p (linear where fewer than four)."""
    sign = np.sign(p[k + 1] - p[k])
    lo, hi = k, k + 1
    while lo > 0 and hi - lo < 3 and stable[lo - 1] and np.sign(p[lo] - p[lo - 1]) == sign:
        lo -= 1
    while hi < len(p) - 1 and hi - lo < 3 and stable[hi + 1] and np.sign(p[hi + 1] - p[hi]) == sign:
        hi += 1
    x, v = p[lo : hi + 1], y[lo : hi + 1]
    if len(x) < 4:
        f = 0.0 if p[k + 1] == p[k] else (w - p[k]) / (p[k + 1] - p[k])
        return float((1 - f) * y[k] + f * y[k + 1])
    x0, sx = x.mean(), np.ptp(x)
    return float(np.polyval(np.polyfit((x - x0) / sx, v, 3), (w - x0) / sx))


def report(res: dict) -> str:
    """One paragraph of :func:`frequency_response`'s result."""
    s, c = res["sweep"], res["continuation"]
    if not c["complete"]:
        return (f"frequency response, paper preset at {res['torque_Nm']:g} N m, {res['rpm'][0]:g}-{res['rpm'][1]:g} "
                f"rpm: does not cover the range, the branch {c['end']} at {c['last_rpm']:.0f} rpm after {c['points']} points and "
                f"{c['periods']:.0f} periods; no cost ratio (the sweep covers the whole range)")  # fmt: skip
    return (f"frequency response, paper preset at {res['torque_Nm']:g} N m, {res['rpm'][0]:g}-{res['rpm'][1]:g} rpm, "
            f"{res['speeds']} speeds: sweep up+down {s['periods']:.0f} mesh periods, {s['wall_s']:.1f} s; "
            f"continuation {c['points']} points ({c['folds']} folds, {c['unstable_points']} unstable"
            + (f"; two branches: the first {c['end']}" if c.get("branches", 1) > 1 else "") + ") "
            f"{c['periods']:.0f} periods ({res['stability_periods']:.0f} of them for the {res['multipliers']} "
            f"multipliers at {res['multiplier_checked_points']} of the points), {c['wall_s']:.1f} s; "
            f"ratio {res['ratio_periods']:.1f}x in periods ({res['ratio_periods_curve']:.1f}x without the multipliers), "
            f"{res['ratio_wall']:.1f}x in wall time; max separated fraction {res['max_separated_fraction']:.3f}; "
            f"{res['compared']} sweep steps compared: DTE RMS within {res['rms_max_rel_diff']:.2%}, "
            f"p2p within {res['p2p_max_rel_diff']:.2%} ({res['not_compared']} not period-1 or off the stable branch)"
            + ("" if not math.isfinite(res["multiplier_max_diff"]) else
               f"; multipliers within {res['multiplier_max_diff']:.1e} of the dense monodromy's"))


__all__ = ["frequency_response", "compare", "report", "system_at", "TORQUE", "RANGES"]
