"""Studies built on many simulations.

- :mod:`.paper`: the paper's bow cases and their summary tables (:mod:`.tables`);
- :mod:`.runner` and :mod:`.store`: run cases in parallel (local processes or Dask), store each
  as it finishes, resume an interrupted study;
- :mod:`.sweep` (on :mod:`.continuation`): frequency response sweeps up and down, bifurcation
  diagrams;
- :mod:`.periodic_continuation`: pseudo-arclength continuation of periodic orbits, Floquet
  stability (``gearrotor continue``, :mod:`.periodic_spec`; its dense and Newton-Krylov
  predictor-correctors in :mod:`.continuation_dense` and :mod:`.continuation_krylov`), its
  result and checkpoint (:mod:`.branch`) and the folds, period doublings and Neimark-Sacker
  points along it (:mod:`.bifurcations`);
- :mod:`.runup`: run-up / run-down and the waterfall;
- :mod:`.bow`: bow grids, Monte Carlo over a bow tolerance, the allowable bow;
- :mod:`.spec`: studies described in TOML (``gearrotor sweep``), on :mod:`.parameters`
  (config paths, ranges, distributions).
"""

from .bow import AllowableBow, BowGrid, BowTolerance, MonteCarlo, allowable_bow, bow_grid, bow_monte_carlo, with_bow
from .continuation import SweepOptions, continue_state, poincare_points
from .paper import FIGURES, PAPER_CASES, case_file, case_label, paper_case, run_paper_study
from .parameters import Normal, Uniform
from .both_ends import continue_from_both_ends
from .periodic_continuation import (Branch, BranchStoppedWarning, BranchTurnedBackWarning, ContinuationOptions,
                                    continue_orbits)
from .runner import Case, CaseOutput, Runner, run_cases
from .runup import RunUp, run_up
from .spec import GridStudy, StudySpec, load_study, loads_study, run_study
from .store import CaseRecord, CaseStore
from .sweep import BifurcationDiagram, FrequencyResponse, bifurcation, frequency_sweep
from .tables import column_name, format_summary, format_table, summary_table

__all__ = [
    "run_paper_study", "paper_case", "case_file", "case_label", "FIGURES", "PAPER_CASES",
    "summary_table", "format_table", "format_summary", "column_name",
    "Case", "CaseOutput", "Runner", "run_cases", "CaseStore", "CaseRecord",
    "SweepOptions", "continue_state", "poincare_points", "frequency_sweep", "bifurcation", "FrequencyResponse",
    "BifurcationDiagram", "RunUp", "run_up",
    "bow_grid", "BowGrid", "bow_monte_carlo", "MonteCarlo", "BowTolerance", "allowable_bow", "AllowableBow", "with_bow",
    "Branch", "BranchStoppedWarning", "BranchTurnedBackWarning", "ContinuationOptions", "continue_orbits",
    "continue_from_both_ends",
    "Uniform", "Normal", "StudySpec", "GridStudy", "load_study", "loads_study", "run_study",
]  # fmt: skip
