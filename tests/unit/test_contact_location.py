"""The contact changes located by the RK4 integrator (``SolverOptions.locate_contacts``,
``FlowMap(..., locate_contacts=True)``; gearrotor.solvers.rk4, docs/analyses.md "Limits").

Against an independent reference: the same compiled right-hand side integrated by scipy's
adaptive Dormand-Prince 8(5,3) (``DOP853``, rtol 1e-12), whose step control resolves each
contact change. Over three mesh periods from a settled state of an orbit that loses contact
twice a period, the scaled end state's largest error:

- the damped light gear pair (xi = 0.07, 3 um static TE, 16 500 rpm, separated 56 %):
  stepped over 1.0e-3 at the default step and 4.2e-5 at 4 times the steps (the damper's jump
  costs RK4 its order); located 2.3e-7 and 9.0e-10, a ratio of 259 (fourth order: 256);
- B5 (undamped mesh): stepped over 3.6e-5 and 1.5e-6 (ratio 24); located 7.6e-8 and 3.7e-10
  (ratio 203).

The tests ask the located errors below 1e-6 and a ratio above 100, the stepped-over ratio
below 50.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearrotor.analysis.periodic import FlowMap, ShootingOptions, find_periodic_orbit, state_scale
from gearrotor.dynamics.kernel import evaluate_rhs
from gearrotor.errors import ConfigError
from gearrotor.solvers.base import SolverOptions
from tests.unit.study_systems import ks_speed, ks_system
from tests.validation.test_periodic_contact import damped_pair

PERIODS = 3


def _errors(system) -> dict[tuple[bool, int], float]:
    from scipy.integrate import solve_ivp

    base = FlowMap(system, locate_contacts=False)
    y = base(base.initial_state(), 0.0, base.steps * 200)  # settled
    t0 = 200 * base.period
    D = state_scale(base, y, t0)
    asm = base.assembly
    P = asm.params()
    r = solve_ivp(lambda t, z: evaluate_rhs(asm, t, z, P), (t0, t0 + PERIODS * base.period), y, method="DOP853",
                  rtol=1e-12, atol=1e-16)  # fmt: skip
    assert r.success
    out = {}
    for located in (False, True):
        for f in (1, 4):
            m = FlowMap(system, steps=f * base.steps, locate_contacts=located)
            assert m.contacts is located
            out[(located, f)] = float(np.max(np.abs((m(y, t0, m.steps * PERIODS) - r.y[:, -1]) / D)))
    return out


@pytest.mark.parametrize("case", ["damped pair", "b5"])
def test_located_contacts_keep_rk4_fourth_order(case):
    system = damped_pair() if case == "damped pair" else ks_system(ks_speed(0.8))
    e = _errors(system)
    assert e[(True, 1)] <= 1e-6 and e[(True, 1)] < e[(False, 1)] / 30, e
    assert e[(True, 1)] / e[(True, 4)] > 100, e  # fourth order: 4^4 = 256
    assert e[(False, 1)] / e[(False, 4)] < 50, e  # stepped over: second order at best


def test_no_contact_change_no_difference():
    """Where the mesh stays in contact (the paper preset, healthy, 2000 rpm) the located
    integration takes the same steps with the same arithmetic: the same states, bit for bit."""
    from gearrotor.model.presets import paper

    s = paper()
    ends = []
    for located in (False, True):
        flow = FlowMap(s, locate_contacts=located)
        ends.append(flow(flow.initial_state(), 0.0, flow.steps * 3))
    np.testing.assert_array_equal(ends[0], ends[1])


def test_the_options_refuse_what_does_not_go_together():
    with pytest.raises(ConfigError, match="simulation.locate_contacts"):
        SolverOptions(method="dopri5", locate_contacts=True)
    with pytest.raises(ConfigError, match="simulation.locate_contacts"):
        SolverOptions(locate_contacts="yes")
    with pytest.raises(ConfigError, match="periodic.locate_contacts"):
        ShootingOptions(locate_contacts=True, saltation=True)
    with pytest.raises(ConfigError, match="periodic.locate_contacts"):
        ShootingOptions(locate_contacts=1)
    assert ShootingOptions().contacts and not ShootingOptions(saltation=True).contacts
    assert not ShootingOptions(locate_contacts=False).contacts
    # saltation on a flow that locates the contacts would count the damper's jumps twice
    s = damped_pair()
    with pytest.raises(ConfigError, match="periodic.saltation"):
        find_periodic_orbit(s, flow=FlowMap(s), options=ShootingOptions(saltation=True, settle_periods=0))
    from gearrotor.studies.periodic_continuation import ContinuationOptions

    for bad in (0.0, -1.0, 4.0, math.nan, "0.6", True):
        with pytest.raises(ConfigError, match="continuation.max_turn"):
            ContinuationOptions(max_turn=bad)


def test_a_located_time_domain_run_records_the_contact_it_integrated():
    """A time-domain run with ``locate_contacts`` and several samples per step (the dense
    output between them): every sample's contact state is that of the side of delta - b it
    lies on, the samples before a located change with the old state (the state is changed
    after them); the separated fraction equals the stepped-over run's within a sample."""
    import gearrotor as gr

    s = damped_pair()
    dt = 1e-6  # three samples per step (the default step at a 1 us output interval)
    runs = {}
    for located in (False, True):
        opts = gr.SimulationOptions(transient=0.01, duration=0.004, sample_dt=dt / 3,
                                    solver=gr.SolverOptions(dt=dt, locate_contacts=located))  # fmt: skip
        runs[located] = gr.simulate(s, opts).ds
    ds = runs[True]
    gap = (ds["dte"] - ds["backlash"]).values.ravel()
    contact = ds["contact"].values.ravel()
    tol = 1e-12
    assert np.all(contact[gap > tol] == 1.0) and np.all(contact[gap < -tol] == 0.0)
    sep = {k: float(np.mean(v["contact"].values == 0.0)) for k, v in runs.items()}
    assert 0.4 < sep[True] < 0.7 and abs(sep[True] - sep[False]) <= 2.0 / contact.size * 10, sep
