"""Period doubling of the harder-forced backlash oscillator, and branch switching onto it.

The Kahraman-Singh oscillator of B5 forced 2.5 times harder (F_ah = 0.25 instead of 0.1, the
case of the bifurcation diagram in docs/analyses.md, which period-doubles near Omega = 0.70 in
the time domain): the continuation of its period-1 orbits labels a period doubling where a real
multiplier crosses -1, between Omega 0.70 and 0.72; past it, the period-2 orbit found by
:func:`period_doubled_orbit` is stable and its two Poincare points (the DTE at t0 and t0 + T)
are those that a long time integration from the static equilibrium settles on.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gearrotor.analysis.periodic import FlowMap, ShootingOptions, find_periodic_orbit, period_doubled_orbit
from gearrotor.mesh.kinematics import MO_DTE
from gearrotor.studies.periodic_continuation import ContinuationOptions, continue_orbits
from tests.unit.study_systems import B0, ks_speed, ks_system

HARDER = 2.5  # F_ah 0.25 / 0.1: the static TE amplitude scales with it


def ks_hard(Omega: float):
    s = ks_system(ks_speed(Omega))
    m = s.meshes[0]
    (a, ph), = m.static_te
    return replace(s, meshes=(replace(m, static_te=((HARDER * a, ph),)),)).validate()


@pytest.fixture(scope="module")
def branch():
    opts = ContinuationOptions(dp_max=0.2, shooting=ShootingOptions(settle_periods=300))
    return continue_orbits(ks_hard, 0.69, 0.735, parameter="Omega", options=opts)


def test_period_doubling_detected(branch):
    pd = [b["parameter"] for b in branch.bifurcations("period_doubling")]
    assert len(pd) == 1 and 0.70 <= pd[0] <= 0.72, pd
    p, st = branch.parameter, branch.stable
    assert st[p < pd[0] - 1e-3].all() and not st[p > pd[0] + 1e-3].any()


def _dte(flow, y):
    return float(flow.sample_raw(y, 0.0, 2)[1].mesh[0, 0, MO_DTE])


def test_branch_switch_onto_the_period_2_orbit(branch):
    p = branch.parameter
    k = int(np.nonzero(p > 0.722)[0][0])
    s = ks_hard(float(p[k]))
    flow = FlowMap(s, steps=int(branch.ds.attrs["steps_per_period"]))
    o1 = find_periodic_orbit(s, y0=branch.ds["y0"].values[k], flow=flow, options=ShootingOptions(settle_periods=0))
    assert not o1.stable and np.min(o1.multipliers.real) < -1
    o2 = period_doubled_orbit(o1)
    assert o2.period == pytest.approx(2 * o1.period) and o2.stable
    orbit_points = sorted([_dte(flow, o2.y0), _dte(flow, flow(o2.y0, 0.0))])
    assert abs(orbit_points[1] - orbit_points[0]) > 0.1 * B0  # a true period 2
    y = flow(flow.initial_state(), 0.0, flow.steps * 600)  # the time domain from the equilibrium
    time_points = sorted([_dte(flow, y), _dte(flow, flow(y, 0.0))])
    np.testing.assert_allclose(orbit_points, time_points, atol=1e-3 * B0)
