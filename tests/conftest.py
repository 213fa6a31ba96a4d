"""Shared fixtures: the paper's five cases, simulated once per test session."""

from __future__ import annotations

import functools

import pytest

import gearrotor as gr
from gearrotor.model.presets import PAPER_CASES

#: The reference's window and sampling (REFERENCE.md): statistics over [0.20, 0.56) s, 2.5 us.
REFERENCE_OPTIONS = gr.SimulationOptions(transient=0.2, duration=0.36, sample_dt=2.5e-6)


@functools.lru_cache(maxsize=None)
def paper_result(case: str, kinematics: str = "involute") -> gr.Result:
    """The paper case ``case`` under ``kinematics`` (cached for the whole session)."""
    return gr.simulate(gr.presets.paper(kinematics=kinematics, bow=PAPER_CASES[case]), REFERENCE_OPTIONS)


@pytest.fixture(scope="session")
def paper_results():
    """Callable (case, kinematics) -> Result, cached."""
    return paper_result
