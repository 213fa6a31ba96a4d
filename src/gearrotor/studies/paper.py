"""The paper's study: the five bow cases of docs/model.md §11, their results, table and figures.

:func:`run_paper_study` simulates the cases of
:data:`~gearrotor.model.presets.PAPER_CASES` one after the other and writes into one folder

- ``<case>.nc`` for every case (:meth:`gearrotor.Result.save`);
- ``summary.csv``: one row per case, a column per metric with its unit
  (:func:`~gearrotor.studies.tables.summary_table`), rewritten after every case;
- the figures of :data:`FIGURES` (PNG), each as soon as the cases it shows are done.

Every file is written atomically, so an interrupted study leaves complete files only.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Sequence

from ..errors import ConfigError
from ..model.elements import KINEMATICS
from ..model.presets import PAPER_CASES, paper
from ..model.system import System
from ..results.io import atomic_path
from ..simulation import SimulationOptions, simulate
from .tables import summary_table

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from ..results.result import Result


@dataclass(frozen=True)
class StudyFigure:
    """A figure of the study: its file, the cases it shows (in order) and its builder.

    ``builder`` names a function of :mod:`gearrotor.plot.study` taking ``{label: Result}``;
    ``title`` is passed to it when given (the spectra).
    """

    filename: str
    cases: tuple[str, ...]
    builder: str
    title: str = ""


#: The figures of the study, in the manner of the paper's Figs. 3-5 and their spectra.
FIGURES: tuple[StudyFigure, ...] = (
    StudyFigure("fig3_healthy_vs_bent.png", ("healthy", "pinion-0.01mm"), "healthy_vs_bent"),
    StudyFigure("fig3_spectrum.png", ("healthy", "pinion-0.01mm"), "spectra",
                "DTE spectra: healthy and bent pinion shaft"),  # fmt: skip
    StudyFigure("fig4_bow_sizes.png", ("pinion-0.01mm", "pinion-0.03mm", "pinion-0.05mm"), "bow_sizes"),
    StudyFigure("fig4_spectrum.png", ("pinion-0.01mm", "pinion-0.03mm", "pinion-0.05mm"), "spectra",
                "DTE spectra: size of the pinion-shaft bow"),  # fmt: skip
    StudyFigure("fig5_double_bending.png", ("healthy", "both-0.01mm"), "double_bending"),
    StudyFigure("fig5_spectrum.png", ("healthy", "both-0.01mm"), "spectra", "DTE spectra: both shafts bent"),
)

SUMMARY_FILE = "summary.csv"


def case_file(case: str) -> str:
    """File name of the result of ``case``, e.g. ``"pinion-0.01mm.nc"``."""
    return f"{case}.nc"


def case_label(case: str) -> str:
    """Legend label of ``case``, e.g. ``"pinion shaft bow 0.01 mm"``."""
    bows = PAPER_CASES[case]
    if not bows:
        return "healthy"
    sizes = {rho for rho in bows.values()}
    if len(bows) > 1 and len(sizes) == 1:
        return f"both shafts bow {sizes.pop() * 1e3:g} mm"
    return ", ".join(f"{shaft.replace('_', ' ')} bow {rho * 1e3:g} mm" for shaft, rho in bows.items())


def paper_case(case: str, kinematics: str = "involute") -> System:
    """The validated system of ``case`` (a key of :data:`PAPER_CASES`), named ``"paper <case>"``."""
    if case not in PAPER_CASES:
        raise ConfigError("cases", f"unknown paper case {case!r}; expected some of {list(PAPER_CASES)}")
    if kinematics not in KINEMATICS:
        raise ConfigError("kinematics", f"unknown kinematics {kinematics!r}; expected one of {list(KINEMATICS)}")
    return replace(paper(kinematics=kinematics, bow=PAPER_CASES[case]), name=f"paper {case}").validate()


#: Output interval of the paper study (s): 5 us, to resolve the DTE peaks as the reference's
#: 2.5 us does (peak-to-peak within 0.1 %), with half its file size.
PAPER_SAMPLE_DT = 5e-6


def run_paper_study(
    out_dir: str | os.PathLike,
    *,
    kinematics: str = "involute",
    duration: float = 0.36,
    transient: float = 0.2,
    sample_dt: float = PAPER_SAMPLE_DT,
    progress: bool = False,
    cases: Sequence[str] | None = None,
    figures: bool = True,
    on_case: Callable[[str, "Result", float], None] | None = None,
) -> "pd.DataFrame":
    """Run the paper's bow cases and write their results, summary table and figures.

    Parameters
    ----------
    out_dir : path
        Folder for the files (created if missing).
    kinematics : str
        Mesh kinematics, ``"involute"`` (default), ``"paper"`` or ``"linear"``.
    duration, transient, sample_dt : float
        Recorded time, discarded transient and output interval of every case (s). The defaults
        record 300 mesh periods (2 hunting periods) after 0.2 s.
    progress : bool
        Show a progress bar per case (tqdm).
    cases : sequence of str, optional
        A subset of :data:`PAPER_CASES` (run in the order of ``PAPER_CASES``); default all.
        A figure is drawn only when all the cases it shows were run.
    figures : bool
        Draw the figures (needs matplotlib).
    on_case : callable, optional
        Called as ``on_case(case, result, wall_seconds)`` after each case and the files it
        completes are written (``wall_seconds`` counts both).

    Returns
    -------
    pandas.DataFrame
        One row per case (index ``case``), columns ``"<metric> [<unit>]"`` in SI, as written
        to ``summary.csv``.

    Raises
    ------
    ConfigError
        For an unknown case or kinematics, bad times, or an ``out_dir`` that is a file; raised
        before anything is simulated.
    SimulationError
        If a case diverges; the files of the cases before it are complete.
    """
    import time

    if isinstance(cases, str):
        cases = [cases]
    wanted = list(PAPER_CASES) if cases is None else list(dict.fromkeys(cases))
    if not wanted:
        raise ConfigError("cases", "no case to run")
    systems = {c: paper_case(c, kinematics) for c in wanted}  # validates names and kinematics
    order = [c for c in PAPER_CASES if c in systems]
    options = SimulationOptions(transient=transient, duration=duration, sample_dt=sample_dt)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ConfigError("out_dir", f"{out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)

    pending = [f for f in FIGURES if set(f.cases) <= set(order)] if figures else []
    held: dict[str, "Result"] = {}
    summaries: dict[str, dict[str, float]] = {}
    table = summary_table({})
    for case in order:
        t_start = time.perf_counter()
        result = simulate(systems[case], options, progress=progress)
        result.save(out / case_file(case))
        summaries[case] = result.summary()
        table = summary_table(summaries)
        with atomic_path(out / SUMMARY_FILE) as tmp:
            table.to_csv(tmp)
        held[case] = result
        pending = _draw_ready(pending, held, out)
        needed = {c for f in pending for c in f.cases}
        held = {c: r for c, r in held.items() if c in needed}
        if on_case is not None:
            on_case(case, result, time.perf_counter() - t_start)
    return table


def _draw_ready(pending: list[StudyFigure], held: dict[str, "Result"], out: Path) -> list[StudyFigure]:
    """Draw and write the pending figures whose cases are all done; return those still pending."""
    left = []
    for fig_spec in pending:
        if not all(c in held for c in fig_spec.cases):
            left.append(fig_spec)
            continue
        from ..plot import study as plots

        builder = getattr(plots, fig_spec.builder)
        results = {case_label(c): held[c] for c in fig_spec.cases}
        fig = builder(results, fig_spec.title) if fig_spec.title else builder(results)
        plots.save_png(fig, out / fig_spec.filename)
    return left


__all__ = ["run_paper_study", "paper_case", "case_file", "case_label", "FIGURES", "SUMMARY_FILE", "StudyFigure"]
