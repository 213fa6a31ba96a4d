"""The saltation-corrected monodromy applied matrix-free (gearrotor.analysis.saltation.
SaltationOperator), on the Newton-Krylov path of find_periodic_orbit (docs/analyses.md).

The damped light gear pair of tests/validation/test_periodic_contact.py (xi = 0.07, 3 um static
transmission error, 16 500 rpm, the mesh separated 56 % of the period, 34 unknowns): the jump of
the damper's force at the contact changes moves one pair of multipliers (modulus 0.82, about
the 17th by modulus) by 6e-2, which the plain differences of the stepped-over map miss.

- Against the dense saltation-corrected monodromy (``saltation_multipliers``: central
  differences column by column over the arcs between the contact changes, a dense eigensolver):
  the 18 multipliers above 0.5 in modulus of the matrix-free products (forward differences
  along the carried vector, arc by arc, and Arnoldi for the 20 largest) within 1e-6 (5e-8
  found).
- Against the located reference (central differences of the period map by DOP853 at rtol
  1e-10, ``reference_multipliers`` of test_periodic_contact, which resolves the jumps): the
  leading multipliers within 4e-2 (the bound test_periodic_contact asks of the dense
  correction at the default step; 2.3e-2 found, as the dense correction's), while the plain
  Krylov ones are off by more than 3e-2 (8.3e-2 found; the pair moved by 6.0e-2).
About 12 s.
"""

from __future__ import annotations

import numpy as np
import pytest

from gearrotor.analysis.periodic import ShootingOptions, find_periodic_orbit
from gearrotor.analysis.saltation import SaltationOperator, saltation_multipliers
from gearrotor.errors import ConfigError
from tests.validation.test_periodic_contact import damped_pair, reference_multipliers

K = 20


def _worst(ours: np.ndarray, ref: np.ndarray) -> float:
    """Largest distance from a multiplier of ``ref`` to the nearest of ``ours``."""
    return max(float(np.min(np.abs(ours - m))) for m in ref)


@pytest.fixture(scope="module")
def orbits():
    s = damped_pair()
    plain = find_periodic_orbit(s, options=ShootingOptions(settle_periods=200, jacobian="dense", locate_contacts=False))
    kw = dict(settle_periods=0, jacobian="krylov", krylov_multipliers=K)
    corrected = find_periodic_orbit(s, y0=plain.y0, flow=plain.flow, options=ShootingOptions(saltation=True, **kw))
    uncorrected = find_periodic_orbit(s, y0=plain.y0, flow=plain.flow, options=ShootingOptions(**kw))
    return plain, corrected, uncorrected


def test_matrix_free_saltation_equals_the_dense_correction(orbits):
    plain, corrected, uncorrected = orbits
    assert 0.4 < plain.summary()["separated_fraction"] < 0.7
    assert corrected.monodromy.size == 0 and corrected.multipliers.size == K
    mu_s, _, crossings = saltation_multipliers(plain)
    assert len(crossings) == 2
    # those above the cluster of 16 of modulus 0.33 (the light stubs'), which the K largest cut
    big = mu_s[np.abs(mu_s) > 0.5]
    ours = corrected.multipliers[np.abs(corrected.multipliers) > 0.5]
    assert big.size == ours.size == 18
    assert _worst(ours, big) <= 1e-6 and _worst(big, ours) <= 1e-6
    # the correction matters here: the plain products miss a pair by more than 3e-2
    assert _worst(uncorrected.multipliers, ours) > 3e-2


def test_matrix_free_saltation_against_the_located_reference(orbits):
    plain, corrected, uncorrected = orbits
    ref = reference_multipliers(plain)
    lead = ref[np.abs(ref) > 0.5]
    assert lead.size == 18
    assert _worst(corrected.multipliers, lead) <= 4e-2
    assert _worst(uncorrected.multipliers, lead) > 3e-2


def test_saltation_operator_refuses_multiple_shooting(orbits):
    from gearrotor.analysis.periodic import _Shooting

    plain = orbits[0]
    sh = _Shooting(plain.flow, plain.t0, plain.scale, 2, 1e-6, plain.y0, 1)
    with pytest.raises(ConfigError, match="periodic.segments"):
        SaltationOperator(sh, np.zeros(sh.nf * 2))
