"""The paper's qualitative claims, as assertions on the simulated data.

Periodicity is tested against the angle of the pinion (the actual one, phi = omega t + theta),
so that the small settled speed offset of the torque drive does not blur it: delta resampled
one period later in angle must repeat. The measure is the RMS of the difference over the RMS of
the fluctuation; linear resampling across the mesh-stiffness jumps leaves about 0.01 um RMS
(< 0.5 % of the fluctuation) when the speed is off nominal, while a wrong period gives > 15 %.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearrotor.model.presets import PAPER_CASES

Z_A, Z_B = 25, 30


def _repeat_error(result, revolutions_of_pinion: float) -> float:
    """RMS of delta(phi + 2 pi n) - delta(phi) over RMS of delta - mean, phi the pinion angle."""
    ds = result.ds
    phi = ds["nominal_speed"].sel(node=6).item() * ds["time"].values + ds["theta"].sel(node=6).values
    d = ds["dte"].isel(mesh=0).values
    shift = 2 * math.pi * revolutions_of_pinion
    sel = phi + shift <= phi[-1]
    later = np.interp(phi[sel] + shift, phi, d)
    return float(np.sqrt(np.mean((later - d[sel]) ** 2)) / np.std(d))


@pytest.mark.slow
def test_healthy_is_periodic_with_the_mesh_period(paper_results):
    r = paper_results("healthy", "involute")
    assert _repeat_error(r, 1 / Z_A) < 1e-6  # the speed stays nominal: exact to round-off


@pytest.mark.slow
def test_pinion_bow_is_periodic_with_one_pinion_revolution(paper_results):
    for case in ("pinion-0.01mm", "pinion-0.03mm", "pinion-0.05mm"):
        r = paper_results(case, "involute")
        assert _repeat_error(r, 1.0) < 1e-2, case  # z_a mesh periods
        assert _repeat_error(r, 1 / Z_A) > 0.15, case  # no longer periodic with one mesh period


@pytest.mark.slow
def test_both_bent_is_periodic_with_the_hunting_period(paper_results):
    r = paper_results("both-0.01mm", "involute")
    hunting = math.lcm(Z_A, Z_B) / Z_A  # 150 mesh periods = 6 pinion revolutions
    assert _repeat_error(r, hunting) < 1e-2
    assert _repeat_error(r, 1.0) > 0.15  # not periodic with a pinion revolution
    assert _repeat_error(r, Z_B / Z_A) > 0.15  # nor with a gear revolution


@pytest.mark.slow
@pytest.mark.parametrize("kinematics", ["involute", "paper"])
def test_rms_and_p2p_rise_monotonically_with_bow(paper_results, kinematics):
    cases = ["healthy", "pinion-0.01mm", "pinion-0.03mm", "pinion-0.05mm"]
    s = [paper_results(c, kinematics).summary() for c in cases]
    for key in ("dte_rms", "dte_p2p"):
        values = [x[key] for x in s]
        assert all(b > a for a, b in zip(values, values[1:])), (key, values)


@pytest.mark.slow
def test_double_bending_is_more_complex(paper_results):
    """Both shafts bent: both shaft orders appear, and the DTE fluctuates more than one bent shaft."""
    one = paper_results("pinion-0.01mm", "involute").summary()
    both = paper_results("both-0.01mm", "involute").summary()
    assert both["dte_amp_fb"] > 100 * one["dte_amp_fb"]
    assert both["dte_rms"] > one["dte_rms"] and both["dte_p2p"] > one["dte_p2p"]


def test_cases_are_the_papers():
    assert list(PAPER_CASES) == ["healthy", "pinion-0.01mm", "pinion-0.03mm", "pinion-0.05mm", "both-0.01mm"]


@pytest.mark.slow
@pytest.mark.parametrize("case", list(PAPER_CASES))
def test_recorded_window_is_steady(paper_results, case):
    """MODEL.md section 8: after the 0.2 s transient, both hunting periods of the window agree."""
    assert paper_results(case, "involute").is_steady(n_windows=2, tolerance=2e-3)
