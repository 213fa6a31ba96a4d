"""The paper's five cases against REFERENCE.md, under `involute` and `paper` kinematics.

Tolerances are the issue's: RMS and spectral amplitudes within 1 %, mean within 0.05 um,
peak-to-peak within 3 %.

Components that vanish by the periodicity of a case (every order but f_m when healthy; f_g and
f_m - f_g when only the pinion is bent: f_g = 5/6 f_p is no harmonic of a signal that repeats
every pinion revolution) are numerical leakage of the large 1x component: the window holds 12
revolutions at the nominal speed, 12.02 at the settled speed (offset 0.34 rad/s, which
REFERENCE.md calls start-up dependent). They are 0.004-0.03 um in both implementations and are
held to an absolute 0.001 um (< 0.01 % of A(f_p)) instead of 1 % of themselves.
"""

from __future__ import annotations

import numpy as np
import pytest

import gearrotor as gr
from gearrotor.dynamics.assembly import assemble
from gearrotor.dynamics.linear import natural_frequencies
from gearrotor.model.presets import PAPER_CASES
from tests.validation.reference_values import COLUMNS, FREQUENCIES, HIGHEST_FREQUENCY, REFERENCE

UM = 1e6
AMPLITUDES = [c for c in COLUMNS if "amp" in c]


@pytest.mark.slow
@pytest.mark.parametrize("kinematics", ["involute", "paper"])
@pytest.mark.parametrize("case", list(PAPER_CASES))
def test_case_matches_reference(paper_results, case, kinematics):
    s = paper_results(case, kinematics).summary()
    ref = dict(zip(COLUMNS, REFERENCE[kinematics][case]))
    assert s["dte_mean"] * UM == pytest.approx(ref["dte_mean"], abs=0.05)
    assert s["dte_rms"] * UM == pytest.approx(ref["dte_rms"], rel=0.01)
    assert s["te_rms"] * UM == pytest.approx(ref["te_rms"], rel=0.01)
    assert s["dte_p2p"] * UM == pytest.approx(ref["dte_p2p"], rel=0.03)
    vanishing = set(AMPLITUDES) - {"dte_amp_fm", "te_amp_fm"} if case == "healthy" else set()
    if case.startswith("pinion"):
        vanishing = {"dte_amp_fb", "dte_amp_fm_minus_fb"}
    for key in AMPLITUDES:
        r = ref[key]
        tol = 1e-3 if key in vanishing else 0.01 * r
        assert abs(s[key] * UM - r) <= tol, f"{key}: {s[key] * UM:.5f} um, reference {r} um"
    # the reference gives the speed offset for information: it must at least have the same sign and size
    assert s["speed_offset_a"] == pytest.approx(ref["speed_offset_a"], abs=0.02)
    # no tooth separation in the paper's cases (REFERENCE.md: force stays above 760 N)
    assert s["separated_fraction"] == 0.0
    assert s["mesh_force_min"] > 700.0


def test_te_carries_the_runout():
    """REFERENCE.md: A_TE(f_p) = rho6 (involute) and sqrt(4 sin^2 a0 + cos^2 a0) rho6 (paper)."""
    a0 = np.radians(20.0)
    for kin, factor in (("involute", 1.0), ("paper", np.sqrt(4 * np.sin(a0) ** 2 + np.cos(a0) ** 2))):
        for rho in (0.01e-3, 0.05e-3):
            ref = REFERENCE[kin][f"pinion-{rho * 1e3:.2f}mm"]
            assert ref[COLUMNS.index("te_amp_fa")] == pytest.approx(factor * rho * UM, rel=2e-3)


@pytest.mark.slow
def test_dte_first_order_is_runout_times_sin_alpha(paper_results):
    """The 1x component of delta is about rho6 sin(alpha0) (REFERENCE.md), from our own runs."""
    for rho in (0.01e-3, 0.03e-3, 0.05e-3):
        s = paper_results(f"pinion-{rho * 1e3:.2f}mm", "involute").summary()
        assert s["dte_amp_fa"] == pytest.approx(rho * np.sin(np.radians(20.0)), rel=0.01)
        assert s["te_amp_fa"] == pytest.approx(rho, rel=0.002)


def test_natural_frequencies_match_reference():
    """Linearised healthy system, mean mesh stiffness (REFERENCE.md last paragraph).

    The reference linearises the mesh as the classical fixed line of action, which is the
    `linear` kinematics; `involute` linearised at the loaded equilibrium adds the small
    geometric stiffness of the preloaded mesh (F/L terms), moving modes 2 and 4 by 0.03 %.
    """
    f_lin = natural_frequencies(assemble(gr.presets.paper(kinematics="linear")))
    assert f_lin[0] < 1.0  # free rigid-body rotation under the torque drive
    np.testing.assert_allclose(f_lin[1:9], FREQUENCIES, rtol=1e-4)
    assert f_lin[-1] == pytest.approx(HIGHEST_FREQUENCY, rel=1e-4)
    f_inv = natural_frequencies(assemble(gr.presets.paper(kinematics="involute")))
    np.testing.assert_allclose(f_inv[1:9], FREQUENCIES, rtol=5e-4)
