"""Accuracy and speed of the reduced-order models against the full model (docs/performance.md,
"Reduced-order models"; the method in docs/reduction.md).

- :func:`accuracy_table`: DTE RMS, A(f_m), A(f_p) (the amplitude at the pinion's rotation
  frequency) and peak-to-peak of the reduced model against the full one, for the five
  paper cases (preset ``paper``) and the 0.05 mm case of ``paper-fe``, for several cutoffs and
  both boundary choices.
- :func:`speed`: mesh periods per wall second of the full and the reduced (default) model of
  the single cases of :mod:`gearrotor.benchmarks.suite` (``paper`` and ``paper-fe``), with the
  reduced model's errors.

Run as ``python -m gearrotor.benchmarks.reduced [--quick]`` to print both.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

from ..dynamics.reduction import Reduction
from ..model.presets import PAPER_CASES, paper, paper_fe
from ..simulation import Simulation, SimulationOptions, simulate

#: The metrics compared (keys of :meth:`gearrotor.Result.summary`) and their names in the table.
METRICS = {"dte_rms": "rms", "dte_amp_fm": "a_fm", "dte_amp_fa": "a_fp", "dte_p2p": "p2p"}
#: (transient, duration) (s): the paper study's window for ``paper``; a shorter one for
#: ``paper-fe`` (its full model steps at 2.5 us); quick versions for tests.
SPANS = {False: {"paper": (0.2, 0.36), "paper-fe": (0.1, 0.06)}, True: {"paper": (0.06, 0.03), "paper-fe": (0.03, 0.03)}}
#: The cutoffs of the table (Hz; None: the default) and both boundary choices.
CUTOFFS = (None, 12e3)
BOUNDARIES = ("nonlinear", "forces")
BOW = 0.05e-3


def _systems(cases=None) -> list[tuple[str, str, object]]:
    out = [("paper", name, paper(bow=bow)) for name, bow in PAPER_CASES.items() if cases is None or name in cases]
    out.append(("paper-fe", "0.05 mm", paper_fe(bow={"pinion_shaft": BOW})))
    return out


def _summary(res) -> dict:
    s = res.summary()
    return {v: float(s[k]) for k, v in METRICS.items()}


def _run(system, opts: SimulationOptions) -> tuple[dict, float, float]:
    t0 = time.perf_counter()
    res = simulate(system, opts)
    return _summary(res), time.perf_counter() - t0, float(res.ds.attrs["dt"])


#: The output interval of the comparisons (s): a multiple of the full models' automatic steps
#: (10 us for ``paper``, 3 us for ``paper-fe``) and of the reduced ones (15 us at 2000 rpm),
#: so that each runs at its own automatic step (the step must divide the interval until the
#: solvers have dense output); both runs are sampled at the same times.
SAMPLE_DT = 30e-6


def accuracy_table(cutoffs=CUTOFFS, cases=None, boundaries=BOUNDARIES, quick: bool = False,
                   sample_dt: float = SAMPLE_DT, log=None) -> list[dict]:  # fmt: skip
    """Rows comparing reduced runs with full runs at the same output interval.

    Parameters
    ----------
    cutoffs : iterable of float or None
        Cutoffs (Hz); None is the default (``Reduction.harmonics`` times the mesh frequency).
    cases : iterable of str, optional
        Names of :data:`gearrotor.model.presets.PAPER_CASES` (default all five); the
        ``paper-fe`` 0.05 mm case is always added.
    boundaries : iterable of str
        Boundary choices (``Reduction.boundary``).
    quick : bool
        Short spans (:data:`SPANS`).
    sample_dt : float
        Output interval (s) of both runs (:data:`SAMPLE_DT`); each model's automatic step
        is reduced to divide it.
    log : callable, optional
        Called with each row as it is done.

    Returns
    -------
    list of dict
        Per (preset, case, boundary, cutoff): ``preset``, ``case``, ``boundary``,
        ``cutoff_hz``, ``n_r``, ``n_full``, ``f_max_hz`` (fastest rate of the reduced
        linearised system / 2 pi), ``dt_s``, ``sample_dt_s``, the full values ``rms``,
        ``a_fm``, ``a_fp``, ``p2p`` (m) and the relative errors ``rms_err``, ``a_fm_err``,
        ``a_fp_err``, ``p2p_err`` (reduced / full - 1).
    """
    rows = []
    for preset, case, system in _systems(cases):
        transient, duration = SPANS[quick][preset]
        fulls: dict[float, dict] = {}
        for boundary in boundaries:
            for cutoff in cutoffs:
                red = Reduction(cutoff=cutoff, boundary=boundary)
                sdt = sample_dt
                opts = SimulationOptions(transient=transient, duration=duration, sample_dt=sdt)
                if sdt not in fulls:
                    fulls[sdt] = _run(system, opts)[0]
                full = fulls[sdt]
                sim = Simulation(system, replace(opts, reduction=red))
                r, wall, dt = _run(system, replace(opts, reduction=red))
                row = {"preset": preset, "case": case, "boundary": boundary, "cutoff_hz": sim.basis.cutoff,
                       "n_r": sim.basis.n_r, "n_full": sim.assembly.n_dof, "f_max_hz": sim.largest_rate / (2 * math.pi),
                       "dt_s": dt, "sample_dt_s": sdt, **full}  # fmt: skip
                for k in METRICS.values():
                    row[f"{k}_err"] = r[k] / full[k] - 1.0
                rows.append(row)
                if log is not None:
                    log(row)
    return rows


def _speed_case(system, transient: float, duration: float, sample_dt: float) -> dict:
    fm = max(system.mesh_geometry(m).mesh_frequency for m in system.meshes)
    opts = SimulationOptions(transient=transient, duration=duration, sample_dt=sample_dt)
    out = {}
    for name, red in (("full", None), ("reduced", Reduction())):
        o = replace(opts, reduction=red)
        simulate(system, replace(o, transient=0.0, duration=max(0.001, 2 * sample_dt)))  # load the compiled kernels
        summary, wall, dt = _run(system, o)
        out[name] = {"wall_s": wall, "mesh_periods_per_s": (transient + duration) * fm / wall, "dt_s": dt, **summary}
    f, r = out["full"], out["reduced"]
    return {
        "full_mesh_periods_per_s": f["mesh_periods_per_s"], "reduced_mesh_periods_per_s": r["mesh_periods_per_s"],
        "ratio": r["mesh_periods_per_s"] / f["mesh_periods_per_s"], "full_dt_s": f["dt_s"], "reduced_dt_s": r["dt_s"],
        "sample_dt_s": sample_dt, "full_wall_s": f["wall_s"], "reduced_wall_s": r["wall_s"],
        **{f"{k}_err": r[k] / f[k] - 1.0 for k in METRICS.values()},
    }  # fmt: skip


def speed(quick: bool = False) -> dict:
    """Throughput of the full and the default reduced model on the single cases of the suite.

    ``paper``: pinion bow 0.05 mm, 1.0 s after a 0.2 s transient (quick: 0.05 s after 0.05 s),
    as :func:`gearrotor.benchmarks.suite.single_case`; ``paper-fe``: the same bow, 0.05 s after
    0.05 s (quick: 0.005 s after 0.005 s), as ``single_case_fe``. Both models are sampled at
    :data:`SAMPLE_DT` (30 us), so that each runs at its own automatic step.

    Returns
    -------
    dict
        ``{"paper": {...}, "paper-fe": {...}}``, each with ``full_mesh_periods_per_s``,
        ``reduced_mesh_periods_per_s``, ``ratio`` (reduced / full), ``full_dt_s``,
        ``reduced_dt_s``, ``sample_dt_s``, ``full_wall_s``, ``reduced_wall_s`` and the
        reduced model's relative errors ``rms_err``, ``a_fm_err``, ``a_fp_err``, ``p2p_err``.
    """
    from .suite import SPANS as SUITE_SPANS, SPANS_FE

    duration, transient = SUITE_SPANS[quick]["single"]
    out = {}
    s = paper(bow={"pinion_shaft": BOW})
    out["paper"] = _speed_case(s, transient, duration, SAMPLE_DT)
    duration, transient = SPANS_FE[quick]
    s = paper_fe(bow={"pinion_shaft": BOW})
    out["paper-fe"] = _speed_case(s, transient, duration, SAMPLE_DT)
    return out


def _fmt(row: dict) -> str:
    cut = f"{row['cutoff_hz'] / 1e3:.1f} kHz"
    errs = "  ".join(f"{k} {row[k + '_err'] * 100:+.3f}%" for k in METRICS.values())
    return (f"{row['preset']:8s} {row['case']:10s} {row['boundary']:9s} {cut:>9s} n_r {row['n_r']:3d}/{row['n_full']}"
            f" f_max {row['f_max_hz'] / 1e3:5.1f} kHz dt {row['dt_s'] * 1e6:5.1f} us  {errs}")  # fmt: skip


def main(argv=None) -> None:  # pragma: no cover - a command-line entry
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--speed-only", action="store_true")
    a = ap.parse_args(argv)
    if not a.speed_only:
        accuracy_table(quick=a.quick, log=lambda r: print(_fmt(r), flush=True))
    for k, v in speed(a.quick).items():
        print(k, {kk: (f"{vv:.4g}" if isinstance(vv, float) else vv) for kk, vv in v.items()}, flush=True)


if __name__ == "__main__":  # pragma: no cover
    main()
