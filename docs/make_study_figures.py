"""Regenerate the study figures of docs/analyses.md: ``python docs/make_study_figures.py``.

About a minute on 2 cores. The backlash oscillator is the one of the tests
(``tests/unit/study_systems.py``, benchmark B5 of docs/validation.md); the other studies use the ``paper`` preset.
The PNG files go to docs/figures/ at 90 dpi; the numbers quoted in the text are printed.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import gearrotor as gr
import tests.unit.study_systems as ks
from gearrotor.plot.sweeps import save_png
from gearrotor.studies import (
    BowTolerance,
    SweepOptions,
    Uniform,
    allowable_bow,
    bifurcation,
    bow_grid,
    bow_monte_carlo,
    frequency_sweep,
    run_up,
)

OUT = ROOT / "docs" / "figures"
DPI = 90


def main():
    # frequency sweep of the backlash oscillator (B5): the hysteresis
    omegas = np.round(np.arange(0.50, 0.9001, 0.01), 3)
    fr = frequency_sweep(ks.ks_system, [ks.ks_speed(o) for o in omegas], options=SweepOptions(settle_periods=150,
                         record_periods=30), workers=2)  # fmt: skip
    print(fr.jumps())
    for d in fr.directions:
        X = fr.metric("dte_p2p", d) / 2 / ks.B0
        print(d, " ".join(f"{o:.2f}:{x:.4f}" for o, x in zip(omegas, X)))
    fr.ds = fr.ds.assign_coords(Omega=("value", omegas, {"long_name": "Ω = ω_mesh / ω_n", "units": ""}))
    fig = fr.plot(x="Omega", title="Backlash oscillator (benchmark B5, docs/validation.md), swept up and down")
    save_png(fig, OUT / "study_frequency_sweep.png", dpi=DPI)

    # bifurcation diagram: the same oscillator, forced harder, period doubling to chaos
    ks.F_AH = 0.25  # module constant read by ks_system: one process (workers=1)
    om = np.round(np.arange(0.60, 1.2001, 0.01), 3)
    bd = bifurcation(ks.ks_system, "Omega", [ks.ks_speed(o) for o in om], options=SweepOptions(settle_periods=300,
                     record_periods=60, samples_per_period=32), workers=1)  # fmt: skip
    ks.F_AH = 0.1
    print("periods", dict(zip(om, bd.metric("poincare_period", "up").astype(int))))
    bd.ds = bd.ds.assign_coords(Omega=("value", om, {"long_name": "Ω", "units": ""}))
    ax = bd.plot(x="Omega", title="Backlash oscillator, F_ah = 0.25: Poincaré points, swept up", size=2.0)
    save_png(ax, OUT / "study_bifurcation.png", dpi=DPI)

    paper = gr.presets.paper(bow={"pinion_shaft": 0.03e-3})
    # run-up 1000 -> 7000 rpm in 0.6 s: f_m crosses the first elastic mode (2376 Hz) at 5700 rpm
    ru = run_up(paper, gr.rpm(1000), gr.rpm(7000), 0.6, transient=0.05, windows=60)
    df = ru.to_dataframe()
    k = int(np.argmax(df["order_1fm [m]"]))
    print("run-up: largest 1 f_m amplitude", df["order_1fm [m]"].iloc[k] * 1e6, "um at", df["speed [rpm]"].iloc[k],
          "rpm")  # fmt: skip
    ax = ru.plot(f_max=8000, db=True, title="Run-up 1000 -> 7000 rpm, pinion bow 0.03 mm: DTE spectra")
    save_png(ax, OUT / "study_runup.png", dpi=DPI)

    opts = gr.SimulationOptions(transient=0.1, duration=0.06)
    hunting = gr.SimulationOptions(transient=0.1, duration=0.09)  # one hunting period (150 mesh periods) at 2000 rpm
    grid = bow_grid(gr.presets.paper(bow={"gear_shaft": 0.03e-3}), np.linspace(0, 0.05e-3, 6), np.radians([0, 90, 180]),
                    [gr.rpm(2000), gr.rpm(4000)], shaft="pinion_shaft", options=hunting,
                    metrics=["dte_rms", "dte_p2p"], workers=2)  # fmt: skip
    print(grid.to_dataframe().head(8))
    save_png(grid.plot("dte_p2p"), OUT / "study_bow_grid.png", dpi=DPI)

    tol = [BowTolerance("pinion_shaft", Uniform(0.0, 0.03e-3)), BowTolerance("gear_shaft", Uniform(0.0, 0.03e-3))]
    mc = bow_monte_carlo(gr.presets.paper(), tol, 48, seed=2024, options=opts, metrics=["dte_p2p"], workers=2)
    print("Monte Carlo p2p quantiles 5/50/95 %", mc.quantile([0.05, 0.5, 0.95], "dte_p2p") * 1e6,
          "exceeding 40 um", mc.exceedance("dte_p2p", 40e-6))  # fmt: skip
    save_png(mc.plot("dte_p2p", limit=40e-6), OUT / "study_monte_carlo.png", dpi=DPI)

    ab = allowable_bow(gr.presets.paper(), "dte_p2p", 30e-6, [gr.rpm(v) for v in (1500, 2000, 3000, 4000)],
                       shaft="pinion_shaft", upper=0.1e-3, tolerance=0.5e-6, options=opts, workers=2)  # fmt: skip
    print("allowable bow", ab.value * 1e3, "mm, bracket", np.array(ab.bracket) * 1e3, "mm")
    print(ab.to_dataframe())
    save_png(ab.plot(), OUT / "study_allowable_bow.png", dpi=DPI)


if __name__ == "__main__":
    main()
