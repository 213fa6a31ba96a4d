"""Studies built on many simulations: the paper's bow cases and their summary tables."""

from .paper import FIGURES, PAPER_CASES, case_file, case_label, paper_case, run_paper_study
from .tables import column_name, format_summary, format_table, summary_table

__all__ = [
    "run_paper_study", "paper_case", "case_file", "case_label", "FIGURES", "PAPER_CASES",
    "summary_table", "format_table", "format_summary", "column_name",
]  # fmt: skip
