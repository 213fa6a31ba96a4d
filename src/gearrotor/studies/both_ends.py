"""Continuation from both ends of a range: the branch from its start and, where that one does
not reach the end (it turns back and leaves past the start, or stops inside), the branch
from the end towards the start (docs/analyses.md, "Periodic orbits, their continuation and
stability"). The branches are those of :func:`gearrotor.studies.periodic_continuation.continue_orbits`;
what neither reaches is :func:`gearrotor.studies.branch.uncovered`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from .branch import Branch, BranchTurnedBackWarning, uncovered
from .periodic_continuation import ContinuationOptions, continue_orbits

if TYPE_CHECKING:  # pragma: no cover
    from ..model.system import System


def from_end_path(checkpoint: str | os.PathLike) -> Path:
    """The checkpoint of the branch from the end (:func:`continue_from_both_ends`) beside
    ``checkpoint``: ``<stem>_from_end<suffix>``."""
    path = Path(checkpoint)
    return path.with_name(f"{path.stem}_from_end{path.suffix}")


def continue_from_both_ends(system_of: Callable[[float], "System"], p0: float, p1: float, *,
                            parameter: str = "parameter", options: ContinuationOptions | None = None,
                            checkpoint: str | os.PathLike | None = None,
                            progress: bool = False) -> list[Branch]:  # fmt: skip
    """The branch from ``p0`` (:func:`continue_orbits`) and, where it does not reach ``p1``
    (it turned back and left past ``p0``, or stopped inside the range), the branch from ``p1``
    towards ``p0``: the orbits a continuation from one end does not reach (the upper branch of a
    softening resonance beyond the fold where the branch from below turns back).

    Parameters
    ----------
    system_of, p0, p1, parameter, options, progress
        As :func:`continue_orbits`.
    checkpoint : path, optional
        The first branch's checkpoint; the second's is :func:`from_end_path` of it. Both are
        resumed as :func:`continue_orbits` resumes one.

    Returns
    -------
    list of Branch
        The branch from ``p0``, and the one from ``p1`` where it was needed.

    Warns
    -----
    BranchTurnedBackWarning
        Where part of the range lies beyond the farthest points of both branches (e.g. an
        isolated branch between them, or the second stopped inside the range); its
        ``stacklevel`` points at the caller. The single branches' own turned-back warnings
        are not repeated (the second branch is their remedy); a :class:`BranchStoppedWarning`
        of either is.
    """
    import warnings

    def run(a: float, b: float, ck):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            branch = continue_orbits(system_of, a, b, parameter=parameter, options=options, checkpoint=ck,
                                     progress=progress)  # fmt: skip
        for w in caught:  # again, from the caller's line; the turned-back ones have their remedy here
            if not issubclass(w.category, BranchTurnedBackWarning):
                warnings.warn(w.message, w.category, stacklevel=3)
        return branch

    first = run(p0, p1, checkpoint)
    if first.ds.attrs["end"] == "p1":
        return [first]
    second = run(p1, p0, None if checkpoint is None else from_end_path(checkpoint))
    gap = uncovered([first, second], p0, p1)
    if gap is not None:
        why = ("orbits there, if any, lie on a branch that neither end reaches" if first.complete and second.complete
               else "see the warnings of the branch that stopped")  # fmt: skip
        warnings.warn(f"continuation in {parameter} from both ends: neither branch reached {gap[0]:.6g} .. "
                      f"{gap[1]:.6g} (the branch from {p0:.6g} {first.ds.attrs['end_reason']}, the one from "
                      f"{p1:.6g} {second.ds.attrs['end_reason']}); {why}", BranchTurnedBackWarning,
                      stacklevel=2)  # fmt: skip
    return [first, second]


__all__ = ["continue_from_both_ends", "from_end_path"]
