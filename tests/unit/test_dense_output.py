"""RK4 steps longer than the output interval: samples from the dense output (solvers/rk4.py)."""

from __future__ import annotations

import numpy as np
import pytest

import gearrotor as gr
from gearrotor.errors import ConfigError
from gearrotor.solvers.base import default_time_step, step_grid

BOWED = gr.presets.paper(bow={"pinion_shaft": 0.05e-3})
SPAN = dict(transient=0.0, duration=0.012)


def _run(dt, sample_dt, system=BOWED):
    return gr.simulate(system, sample_dt=sample_dt, solver=gr.SolverOptions(dt=dt), with_velocity=True, **SPAN)


@pytest.fixture(scope="module")
def runs():
    return {"coarse": _run(10e-6, 10e-6), "dense": _run(10e-6, 2.5e-6), "fine": _run(2.5e-6, 2.5e-6)}


def test_dense_samples_do_not_change_the_integration(runs):
    """The samples on the step grid are those of a run sampled on the grid only, bit for bit."""
    coarse, dense = runs["coarse"].ds, runs["dense"].ds
    assert dense.sizes["time"] == 4 * coarse.sizes["time"]
    for name in ("dte", "mesh_force", "x", "theta", "bearing_fy"):
        np.testing.assert_array_equal(dense[name].values[::4], coarse[name].values, err_msg=name)
    assert dense.attrs["rhs_evaluations"] == coarse.attrs["rhs_evaluations"]


def test_dense_samples_are_as_accurate_as_the_step(runs):
    """Against a run at a quarter of the step, the samples between the steps are no worse than
    those on the steps (the interpolation adds less error than the step itself)."""
    dense, fine = runs["dense"].ds, runs["fine"].ds
    np.testing.assert_allclose(dense.time.values, fine.time.values, rtol=0, atol=1e-12)
    for name in ("dte", "mesh_force", "y"):
        err = dense[name].values - fine[name].values
        scale = float(np.std(fine[name].values))
        on = np.sqrt(np.mean(err[::4] ** 2)) / scale
        off = np.sqrt(np.mean(np.concatenate([err[1::4], err[2::4], err[3::4]]) ** 2)) / scale
        assert on < 0.05, name  # the step's own error over 14 mesh periods
        assert off < 1.2 * on + 1e-6, f"{name}: off-grid {off:.3g}, on-grid {on:.3g}"


def test_dense_output_is_third_order():
    """The weights b_i(theta) of the continuous extension meet the four order conditions up
    to order 3 (Hairer, Norsett & Wanner, II.6) for every theta, and are RK4's at theta = 1:
    sum b = theta, b.c = theta^2/2, b.c^2 = theta^3/3, b.(A c) = theta^3/6."""
    c = np.array([0.0, 0.5, 0.5, 1.0])
    Ac = np.array([0.0, 0.5 * 0.0, 0.5 * 0.5, 1.0 * 0.5])  # a21 = a32 = 1/2, a43 = 1
    for th in np.linspace(0.0, 1.0, 7):
        b1 = th * (1.0 - th * (1.5 - th * (2.0 / 3.0)))
        b2 = th * th * (1.0 - th * (2.0 / 3.0))
        b4 = th * th * (th * (2.0 / 3.0) - 0.5)
        b = np.array([b1, b2, b2, b4])
        assert b.sum() == pytest.approx(th, abs=1e-15)
        assert b @ c == pytest.approx(th**2 / 2, abs=1e-15)
        assert b @ c**2 == pytest.approx(th**3 / 3, abs=1e-15)
        assert b @ Ac == pytest.approx(th**3 / 6, abs=1e-15)
    np.testing.assert_allclose(b, [1 / 6, 1 / 3, 1 / 3, 1 / 6], rtol=1e-15)


def test_default_step_no_longer_follows_a_finer_sampling():
    f_max, f_m = 29960.0, 833.33
    for sample_dt in (2.5e-6, 5e-6, 10e-6):
        assert default_time_step(f_max, f_m, sample_dt) == pytest.approx(10e-6, rel=1e-12)
    assert default_time_step(f_max, f_m, 1e-4) == pytest.approx(1e-4 / 9, rel=1e-12)  # divides a coarse sampling
    assert default_time_step(f_max, f_m, 4e-6) == pytest.approx(8e-6, rel=1e-12)  # whole samples per step
    assert step_grid(10e-6, 2.5e-6) == (1, 4)
    assert step_grid(2.5e-6, 10e-6) == (4, 1)
    assert step_grid(1e-5, 1e-5) == (1, 1)
    with pytest.raises(ConfigError, match="simulation.dt"):
        step_grid(3e-6, 10e-6)


def test_a_last_step_shorter_than_the_others():
    """A record whose sample count is no multiple of the samples per step ends on its last sample."""
    a = gr.simulate(BOWED, transient=0.0, duration=0.001, sample_dt=3e-6, solver=gr.SolverOptions(dt=9e-6))
    b = gr.simulate(BOWED, transient=0.0, duration=0.001, sample_dt=3e-6, solver=gr.SolverOptions(dt=3e-6))
    assert a.ds.sizes["time"] == 333
    np.testing.assert_allclose(a.ds.dte.values, b.ds.dte.values, rtol=0, atol=2e-3 * float(np.ptp(b.ds.dte.values)))


def test_the_record_does_not_depend_on_how_the_run_is_chunked():
    """A progress bar makes the run call the solver in shorter chunks; the numbers are the same."""
    opts = gr.SimulationOptions(transient=0.0103, duration=0.0121, sample_dt=2.5e-6)
    sim = gr.Simulation(BOWED, opts)
    quiet, shown = sim.run(), sim.run(progress=lambda dt: None)
    np.testing.assert_array_equal(quiet.mesh, shown.mesh)
    np.testing.assert_array_equal(quiet.y_end, shown.y_end)
