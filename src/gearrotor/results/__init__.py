"""Results of simulations: :class:`Result`, metrics and file output."""

from .metrics import METRICS, summary
from .result import Result, load

__all__ = ["Result", "load", "summary", "METRICS"]
