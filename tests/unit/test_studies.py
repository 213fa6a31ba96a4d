"""Studies: frequency sweeps (the B5 hysteresis), continuation, bifurcation, run-up, bow grid,
Monte Carlo, allowable bow, and the TOML study description.

All runs are short: the Kahraman-Singh oscillator (4 nodes) and an 18-DOF gear pair.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import gearrotor as gr
from gearrotor.errors import ConfigError
from gearrotor.studies import (
    BowTolerance,
    FrequencyResponse,
    Normal,
    SweepOptions,
    Uniform,
    allowable_bow,
    bifurcation,
    bow_grid,
    bow_monte_carlo,
    continue_state,
    frequency_sweep,
    loads_study,
    run_up,
)
from gearrotor.studies.store import CaseStore

from .study_systems import B0, ks_speed, ks_system, small_pair

SHORT = gr.SimulationOptions(transient=0.004, duration=0.006)
KS_SWEEP = SweepOptions(settle_periods=150, record_periods=30, samples_per_period=64)


# ---------------------------------------------------------------------- B5: the hysteresis
@pytest.fixture(scope="module")
def ks_response() -> tuple[np.ndarray, FrequencyResponse]:
    """The B5 oscillator swept up and down over a coarse grid of Omega (see study_systems.ks_system)."""
    omegas = np.array([0.55, 0.575, 0.6, 0.65, 0.7, 0.725, 0.75, 0.8])
    return omegas, frequency_sweep(ks_system, [ks_speed(o) for o in omegas], options=KS_SWEEP, workers=2)


def test_frequency_sweep_of_the_backlash_oscillator_shows_the_B5_hysteresis(ks_response):
    """MODEL.md B5: sweeping up, the linear branch jumps up between Omega 0.730 and 0.732;
    sweeping down, the upper branch drops between 0.586 and 0.584; both coexist in between.
    On this coarse grid the jumps fall between 0.725 and 0.75 (up) and 0.6 and 0.575 (down)."""
    omegas, fr = ks_response
    X = {d: fr.metric("dte_p2p", d) / 2 / B0 for d in ("up", "down")}  # B5's X: half the peak-to-peak of x
    at = {o: i for i, o in enumerate(omegas)}
    assert X["up"][at[0.725]] < 0.15 and X["up"][at[0.75]] > 0.3
    assert X["down"][at[0.575]] < 0.1 and X["down"][at[0.6]] > 0.4
    for o in (0.6, 0.65, 0.7, 0.725):  # two coexisting steady states
        assert X["down"][at[o]] > 3 * X["up"][at[o]]
    for o in (0.55, 0.575, 0.75, 0.8):  # one
        assert X["down"][at[o]] == pytest.approx(X["up"][at[o]], rel=1e-3)
    # B5's amplitudes, to the accuracy of this short run
    assert X["up"][at[0.65]] == pytest.approx(0.0727, rel=0.01)
    assert X["down"][at[0.65]] == pytest.approx(0.4887, rel=0.01)
    assert X["down"][at[0.7]] == pytest.approx(0.4363, rel=0.01)
    assert X["up"][at[0.8]] == pytest.approx(0.3520, rel=0.01)
    # the jumps as the result reports them, one per direction
    jumps = fr.jumps("dte_p2p")
    assert list(jumps["direction"]) == ["up", "down"]
    assert jumps["from"].iloc[0] == pytest.approx(ks_speed(0.725)) and jumps["to"].iloc[0] == pytest.approx(ks_speed(0.75))
    assert jumps["from"].iloc[1] == pytest.approx(ks_speed(0.6)) and jumps["to"].iloc[1] == pytest.approx(ks_speed(0.575))
    # period-1 responses: one Poincaré point per branch, repeated
    assert np.all(fr.ds["poincare_period"].values == 1)
    assert np.all(fr.ds["start"].sel(direction="up").values[1:] == "continued")


def test_frequency_response_tables_files_and_plots(ks_response, tmp_path):
    omegas, fr = ks_response
    df = fr.to_dataframe()
    assert len(df) == 2 * len(omegas)
    assert list(df["direction"].iloc[[0, -1]]) == ["up", "down"]
    assert {"drive.input_speed [rad/s]", "speed_rpm [rpm]", "mesh_frequency [Hz]", "dte_rms [m]", "dte_p2p [m]",
            "poincare_period [1]", "status"} <= set(df.columns)  # fmt: skip
    assert df["speed_rpm [rpm]"].iloc[0] == pytest.approx(ks_speed(omegas[0]) * 30 / math.pi)
    back = gr.analysis.base.load(fr.save(tmp_path / "fr.nc"))
    assert isinstance(back, FrequencyResponse)
    np.testing.assert_array_equal(back.ds["poincare"].values, fr.ds["poincare"].values)
    fr.to_csv(tmp_path / "fr.csv")
    fig = fr.plot()
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) == 2
    ax = fr.plot_poincare()
    assert len(ax.collections) == 2


def test_continuing_a_run_with_the_same_system_is_the_same_run():
    s = small_pair(bow=2e-5)
    long = gr.Simulation(s, gr.SimulationOptions(transient=0.0, duration=0.01)).run()
    first = gr.Simulation(s, gr.SimulationOptions(transient=0.0, duration=0.005)).run()
    y0, t0 = continue_state(s, first.y_end, first.time[-1] + 1e-5, s)
    assert t0 == pytest.approx(0.005, abs=1e-15)
    second = gr.Simulation(s, gr.SimulationOptions(transient=0.0, duration=0.005)).run(y0=y0, t0=t0)
    np.testing.assert_allclose(second.y_end, long.y_end, rtol=1e-9, atol=1e-15)


def test_continuing_across_a_speed_change_keeps_the_angles_and_the_vibration():
    s1 = small_pair(bow=2e-5, speed_rpm=2000.0)
    s2 = small_pair(bow=2e-5, speed_rpm=2500.0)
    run = gr.Simulation(s1, gr.SimulationOptions(transient=0.0, duration=0.004)).run()
    t_end = run.time[-1] + 1e-5
    y0, t0 = continue_state(s1, run.y_end, t_end, s2)
    assert t0 == pytest.approx(t_end * 2000.0 / 2500.0)
    np.testing.assert_allclose(y0, run.y_end, rtol=0, atol=1e-12)  # same ratios: nominal angles go on, theta unchanged
    with pytest.raises(ConfigError, match="same nodes"):
        continue_state(s1, run.y_end, t_end, gr.presets.paper())


def test_bifurcation_along_a_config_path(tmp_path):
    s = small_pair(bow=0.0)
    opts = SweepOptions(settle_periods=40, record_periods=6, samples_per_period=16)
    bd = bifurcation(s, "mesh[0].backlash", ["20 um", "40 um", "60 um"], options=opts, store=tmp_path, workers=1)
    assert bd.values == pytest.approx([20e-6, 40e-6, 60e-6])
    assert bd.directions == ["up"]
    pts = bd.poincare("up", 40e-6)
    assert len(pts) in (5, 6, 7) and np.all(np.isfinite(pts))
    # the DTE includes the backlash b0: the Poincaré points move with it, in drive contact
    means = [np.mean(bd.poincare("up", v)) for v in bd.values]
    assert np.diff(means) == pytest.approx([20e-6, 20e-6], rel=0.02)
    assert bd.plot().get_xlabel() == "mesh[0].backlash"
    with pytest.raises(ConfigError, match="wrong unit"):
        bifurcation(s, "mesh[0].backlash", ["20 kg"], options=opts)


def test_an_interrupted_sweep_resumes_from_its_stored_steps(tmp_path):
    omegas = [0.6, 0.7, 0.75]
    opts = SweepOptions(settle_periods=60, record_periods=10, samples_per_period=32)
    full = frequency_sweep(ks_system, [ks_speed(o) for o in omegas], options=opts, store=tmp_path / "a", workers=1)
    frequency_sweep(ks_system, [ks_speed(o) for o in omegas], options=opts, store=tmp_path / "b", workers=1)
    for name in ("up-002", "down-001", "down-002"):  # as if killed while these were in flight
        (tmp_path / "b" / "records" / f"{name}.json").unlink()
    resumed = frequency_sweep(ks_system, [ks_speed(o) for o in omegas], options=opts, store=tmp_path / "b", workers=1)
    for v in ("dte_rms", "dte_p2p", "poincare"):
        np.testing.assert_array_equal(resumed.ds[v].values, full.ds[v].values)


def test_run_up_waterfall_follows_the_mesh_frequency():
    s = small_pair(bow=2e-5)
    ru = run_up(s, gr.rpm(1000.0), gr.rpm(3000.0), 0.06, transient=0.005, windows=12)
    df = ru.to_dataframe()
    assert len(df) == 12
    assert np.all(np.diff(df["speed [rpm]"]) > 0)
    assert df["speed [rpm]"].iloc[0] == pytest.approx(1000 + 2000 / 24, abs=0.5)  # centre of the first window
    wf = ru.waterfall()
    f = wf["frequency"].values
    for k in (2, 6, 10):  # the largest line of each window is at its mesh frequency
        fm = wf["mesh_frequency"].values[k]
        band = (f > 0.5 * fm) & (f < 1.5 * fm)
        assert f[band][np.argmax(wf.values[k, band])] == pytest.approx(fm, abs=2 * (f[1] - f[0]))
    assert df["order_1fm [m]"].gt(0).all()
    down = run_up(s, gr.rpm(3000.0), gr.rpm(1500.0), 0.02, transient=0.002, windows=4)
    assert np.all(np.diff(down.to_dataframe()["speed [rpm]"]) < 0)
    assert ru.plot().get_ylabel() == "input speed [rpm]"


def test_bow_grid_over_size_phase_and_speed(tmp_path):
    s = small_pair(bow=1e-5)
    grid = bow_grid(s, [0.0, 1e-5, 2e-5], [0.0, math.pi / 2], [gr.rpm(1800), gr.rpm(2400)], options=SHORT,
                    metrics=["dte_rms", "dte_p2p"], store=tmp_path, workers=2)  # fmt: skip
    ds = grid.ds
    assert ds["dte_rms"].shape == (3, 2, 2)
    assert np.all(ds["status"].values == "done")
    # a straight shaft does not depend on the bow phase; a bent one grows with the bow
    np.testing.assert_array_equal(ds["dte_p2p"].isel(magnitude=0, phase=0), ds["dte_p2p"].isel(magnitude=0, phase=1))
    assert np.all(ds["dte_p2p"].diff("magnitude") > 0)
    df = grid.to_dataframe()
    assert len(df) == 12 and "dte_rms [m]" in df and "magnitude [m]" in df
    assert len(grid.plot("dte_p2p").axes) >= 2
    assert len(CaseStore(tmp_path).records()) == 12


def test_monte_carlo_is_reproducible_with_a_seed():
    s = small_pair(bow=1e-5)
    tol = BowTolerance("pinion_shaft", Normal(15e-6, 10e-6))
    a = bow_monte_carlo(s, tol, 5, seed=7, options=SHORT, metrics=["dte_p2p"], workers=1)
    b = bow_monte_carlo(s, tol, 5, seed=7, options=SHORT, metrics=["dte_p2p"], workers=2)
    np.testing.assert_array_equal(a.ds["bow_magnitude"].values, b.ds["bow_magnitude"].values)
    np.testing.assert_array_equal(a.values("dte_p2p"), b.values("dte_p2p"))
    assert np.all(a.ds["bow_magnitude"].values >= 0)  # negative draws are folded onto the opposite phase
    c = bow_monte_carlo(s, tol, 3, seed=8, options=SHORT, metrics=["dte_p2p"], workers=1)
    assert not np.allclose(c.ds["bow_magnitude"].values, a.ds["bow_magnitude"].values[:3])
    longer = bow_monte_carlo(s, tol, 7, seed=7, options=SHORT, metrics=["dte_p2p"], workers=1)
    np.testing.assert_array_equal(longer.values("dte_p2p")[:5], a.values("dte_p2p"))  # the same sequence, extended
    q = a.quantile([0.0, 1.0], "dte_p2p")
    assert q[0] == a.values("dte_p2p").min() and q[1] == a.values("dte_p2p").max()
    assert a.exceedance("dte_p2p", q[1]) == 0.0
    df = a.to_dataframe()
    assert list(df.columns[:3]) == ["sample", "pinion_shaft magnitude [m]", "pinion_shaft phase [rad]"]
    assert len(a.plot("dte_p2p").axes) == 2
    with pytest.raises(ConfigError, match="unknown metric"):
        bow_monte_carlo(s, BowTolerance("pinion_shaft", Uniform(0, 1e-5)), 2, metrics=["dte_rmss"])


def test_allowable_bow_by_bisection_matches_a_brute_force_search():
    """The worst DTE peak-to-peak over two speeds grows with the pinion's bow; the bisection's
    bracket must hold the crossing of the limit found on a fine grid (1 µm)."""
    s = small_pair(bow=1e-5)
    speeds = [gr.rpm(1500), gr.rpm(2500)]
    opts = gr.SimulationOptions(transient=0.003, duration=0.005)
    limit = 20e-6
    res = allowable_bow(s, "dte_p2p", limit, speeds, upper=50e-6, tolerance=0.5e-6, options=opts, workers=2)
    lo, hi = res.bracket
    assert res.converged and hi - lo <= 0.5e-6 and res.value == lo
    assert res.uncertainty == pytest.approx(hi - lo)
    grid = bow_grid(s, np.arange(0.0, 50.5e-6, 1e-6), [0.0], speeds, options=opts, metrics=["dte_p2p"], workers=2)
    worst = grid.ds["dte_p2p"].max("speed").isel(phase=0).values
    bows = grid.ds["magnitude"].values
    assert np.all(np.diff(worst) > 0)
    brute_lo, brute_hi = bows[worst <= limit].max(), bows[worst > limit].min()
    assert lo <= brute_hi + 1e-12 and hi >= brute_lo - 1e-12  # the two brackets overlap
    assert 10e-6 < lo < 40e-6
    df = res.to_dataframe()
    assert df["passes"].iloc[0] and not df["passes"].iloc[1]  # 0 passes, the upper end fails
    # a limit that even a straight shaft exceeds, and one that nothing reaches
    assert allowable_bow(s, "dte_p2p", 1e-9, speeds, upper=50e-6, options=opts, workers=1).bracket == (0.0, 0.0)
    free = allowable_bow(s, "dte_p2p", 1.0, speeds, upper=50e-6, options=opts, workers=1)
    assert free.bracket == (50e-6, math.inf) and not free.converged


# ---------------------------------------------------------------------- TOML studies
STUDY = """
name = "test"
base = "paper"
metrics = ["dte_rms", "dte_p2p"]
seed = 3
samples = 2
[set]
"simulation.duration" = "2 ms"
"bow[0].shaft" = "pinion_shaft"
"bow[0].magnitude" = "0.01 mm"
[[parameter]]
path = "mesh[0].backlash"
values = ["20 um", 4e-5]
[[parameter]]
path = "drive.input_speed"
start = "1000 rpm"
stop = "2000 rpm"
num = 3
[[parameter]]
path = "bow[0].phase"
distribution = "uniform"
low = "0 deg"
high = "360 deg"
"""


def test_a_study_file_expands_to_validated_cases():
    from gearrotor.studies.spec import study_cases

    spec = loads_study(STUDY)
    cases = study_cases(spec)
    assert len(cases) == 2 * 3 * 2
    p = cases[0].params
    assert p["mesh[0].backlash"] == pytest.approx(20e-6) and p["drive.input_speed"] == pytest.approx(gr.rpm(1000))
    assert 0 <= p["bow[0].phase"] <= 2 * math.pi and p["sample"] == 0
    # draw i is the same at every grid point
    assert cases[2].params["bow[0].phase"] == cases[0].params["bow[0].phase"]
    assert cases[1].params["bow[0].phase"] != cases[0].params["bow[0].phase"]
    assert cases[-1].payload.system.meshes[0].backlash == 4e-5
    assert cases[-1].payload.options.duration == pytest.approx(0.002)
    assert loads_study(STUDY).parameters == spec.parameters  # the same draws every time


@pytest.mark.parametrize("change, field, message", [
    (("mesh[0].backlash", "mesh[0].backlsh"), "parameter[0].values", r"mesh\[0\].backlsh: unknown key"),
    (("mesh[0].backlash", "mesh[2].backlash"), "parameter[0].values", r"mesh\[2\]: index out of range"),
    (('"dte_p2p"]', '"dte_p2q"]'), "metrics", "unknown metric 'dte_p2q'"),
    (('"20 um"', '"20 kg"'), "parameter[0].values", "wrong unit"),
    (('stop = "2000 rpm"', 'stop = "-5 rpm"'), "parameter[1].stop", "drive.input_speed: must be a positive speed"),
    (('distribution = "uniform"', 'distribution = "lognormal"'), "parameter[2].distribution", "unknown distribution"),
    (('base = "paper"', 'base = "nonesuch"'), "base", "neither a preset"),
    (('seed = 3', 'seeds = 3'), "seeds", "unknown key"),
    (('"bow[0].shaft" = "pinion_shaft"', '"bow[0].shaft" = "shaft_x"'), "bow[0].shaft", "no shaft named"),
])  # fmt: skip
def test_a_study_file_with_a_bad_path_metric_or_value_is_refused(change, field, message):
    with pytest.raises(ConfigError, match=message) as err:
        loads_study(STUDY.replace(*change))
    assert err.value.field == field


def test_frequency_sweep_study_needs_the_speed_and_one_parameter():
    sweep = STUDY.split("[[parameter]]")[0] + '[[parameter]]\npath = "drive.input_speed"\nvalues = [100.0, 200.0]\n'
    spec = loads_study(sweep.replace('name = "test"', 'name = "fs"\nkind = "frequency-sweep"') + "[sweep]\nrecord_periods = 5\n")
    assert spec.sweep.record_periods == 5 and spec.directions == ("up", "down")
    with pytest.raises(ConfigError, match="drive.input_speed"):
        loads_study(STUDY.split("[[parameter]]")[0].replace('name = "test"', 'kind = "frequency-sweep"')
                    + '[[parameter]]\npath = "mesh[0].backlash"\nvalues = [1e-5, 2e-5]\n')  # fmt: skip
    with pytest.raises(ConfigError, match="exactly one parameter"):
        loads_study(STUDY.replace('name = "test"', 'kind = "bifurcation"'))


def test_with_bow_folds_negative_magnitudes():
    from gearrotor.studies.bow import with_bow

    s = small_pair(bow=1e-5)
    a, b = with_bow(s, "pinion_shaft", -2e-5, 0.5).bows[0], with_bow(s, "pinion_shaft", 2e-5, 0.5 + math.pi).bows[0]
    assert a.magnitude == b.magnitude == 2e-5 and a.phase == pytest.approx(b.phase) and a.shape == "kink"
    assert replace(with_bow(gr.presets.paper(), "gear_shaft", 1e-5), name="x").bows[0].shape == "single-bend"
    with pytest.raises(ConfigError, match="no shaft named"):
        with_bow(s, "nonesuch", 1e-5)


def test_a_sweep_on_a_dask_cluster_gives_the_same_results_as_the_local_runner():
    distributed = pytest.importorskip("distributed")
    speeds = [ks_speed(o) for o in (0.6, 0.75)]
    opts = SweepOptions(settle_periods=40, record_periods=8, samples_per_period=32)
    local = frequency_sweep(ks_system, speeds, options=opts, workers=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cl:
        remote = frequency_sweep(ks_system, speeds, options=opts, scheduler=cl.scheduler_address)
    for v in ("dte_rms", "dte_p2p", "poincare", "status"):
        np.testing.assert_array_equal(remote.ds[v].values, local.ds[v].values)
