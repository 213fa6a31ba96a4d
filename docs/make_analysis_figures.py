"""Regenerate the figures of docs/analyses.md: ``python docs/make_analysis_figures.py``.

Short runs (a few seconds on one core); the PNG files go to docs/figures/ at 90 dpi.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

import gearrotor as gr  # noqa: E402
from gearrotor import analysis as an  # noqa: E402
from gearrotor.plot.study import save_png  # noqa: E402

OUT = Path(__file__).parent / "figures"
DPI = 90


def axes(n=1, width=8.0, height=3.4):
    fig = Figure(figsize=(width, height), layout="constrained")
    return fig, fig.subplots(1, n, squeeze=False)[0]


def main():
    system = gr.presets.paper(kinematics="linear")
    modes = an.modal_analysis(system)
    save_png(modes.plot(mode=[2, 6, 18]), OUT / "analysis_modes.png", dpi=DPI)

    camp = an.campbell_diagram(system, gr.rpm(1) * __import__("numpy").linspace(100, 6500, 129))
    fig, (ax,) = axes(height=4.2)
    camp.plot(ax=ax, f_max=7000)
    save_png(fig, OUT / "analysis_campbell.png", dpi=DPI)

    options = gr.SimulationOptions(transient=0.2, duration=0.06)
    bent = gr.simulate(gr.presets.paper(bow={"pinion_shaft": 0.05e-3}), options)
    healthy = gr.simulate(gr.presets.paper(), options)

    fig, (a1, a2) = axes(2, height=3.2)
    an.amplitude_spectrum(bent).plot(ax=a1, x_max=2900)
    a1.set_title("amplitude spectrum of δ (time)", fontsize=9)
    an.order_spectrum(bent).plot(ax=a2, x_max=87)
    a2.set_title("order spectrum of δ (angle of the pinion)", fontsize=9)
    save_png(fig, OUT / "analysis_spectra.png", dpi=DPI)

    base = gr.presets.paper()
    ramp = gr.rpm(6000.0) / 0.5  # 1000 -> 7000 rpm in 0.5 s
    runup = replace(base, drive=replace(base.drive, law="speed", input_speed=gr.rpm(1000.0), speed_ramp=ramp))
    run = gr.simulate(runup, gr.SimulationOptions(transient=0.0, duration=0.5))
    fig, (ax,) = axes(height=3.6)
    an.spectrogram(run, segment=0.01).plot(ax=ax, f_max=12000)
    save_png(fig, OUT / "analysis_spectrogram.png", dpi=DPI)

    fig, (a1, a2) = axes(2, height=3.4)
    an.orbit(bent, 6).plot(ax=a1)
    a1.set_title("orbit of the pinion (node 6)", fontsize=9)
    an.phase_portrait(bent).plot(ax=a2, color="0.6")
    a2.set_title("phase portrait of δ", fontsize=9)
    save_png(fig, OUT / "analysis_orbit_phase.png", dpi=DPI)

    fig, (a1, a2) = axes(2, height=3.4)
    an.poincare_section(healthy).plot(ax=a1)
    a1.set_title("healthy: one point (period 1)", fontsize=9)
    an.poincare_section(bent).plot(ax=a2)
    a2.set_title("pinion bow 0.05 mm: 25 points per revolution", fontsize=9)
    save_png(fig, OUT / "analysis_poincare.png", dpi=DPI)

    fig, (ax,) = axes(height=3.0)
    an.vibration_indicators(bent).plot(ax=ax)
    ax.set_xlim(bent.time[0], bent.time[0] + 0.03)
    save_png(fig, OUT / "analysis_indicators.png", dpi=DPI)


if __name__ == "__main__":
    main()
