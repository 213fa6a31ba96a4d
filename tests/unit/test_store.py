"""Streaming a run to netCDF: same data as in memory, bounded memory, atomic file."""

from __future__ import annotations

import numpy as np
import pytest

import gearrotor as gr


def test_streamed_run_equals_the_in_memory_run(tmp_path):
    system = gr.presets.paper(bow={"pinion_shaft": 0.03e-3})
    opts = gr.SimulationOptions(transient=0.005, duration=0.012)  # 2.4 chunks of 5 ms
    mem = gr.simulate(system, opts)
    path = tmp_path / "run.nc"
    streamed = gr.simulate(system, opts, store=path)
    assert path.is_file()
    for v in ("dte", "te", "contact", "theta", "mesh_force"):
        np.testing.assert_array_equal(streamed.ds[v].values, mem.ds[v].values, err_msg=v)
    for v in ("x", "y", "bearing_fx"):  # float32 on disk (the layout of Result.save), float64 again on load
        assert streamed.ds[v].dtype == np.float64
        np.testing.assert_array_equal(streamed.ds[v].values, np.float32(mem.ds[v].values).astype(float), err_msg=v)
    saved = gr.load(mem.save(tmp_path / "saved" / "mem.nc"))  # the store writes what save writes
    for v in mem.ds.data_vars:
        assert streamed.ds[v].dtype == saved.ds[v].dtype == mem.ds[v].dtype, v
        np.testing.assert_array_equal(streamed.ds[v].values, saved.ds[v].values, err_msg=v)
    np.testing.assert_array_equal(streamed.time, mem.time)
    assert streamed.summary() == pytest.approx(mem.summary())
    assert streamed.ds.attrs["config"] == mem.ds.attrs["config"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc", "saved"]


def test_a_failed_streamed_run_leaves_the_earlier_file(tmp_path):
    path = tmp_path / "run.nc"
    path.write_text("earlier result")
    bad = gr.SimulationOptions(transient=0.0, duration=0.01, sample_dt=2e-5, solver=gr.SolverOptions(dt=2e-5))
    with pytest.raises(gr.SimulationError):
        gr.simulate(gr.presets.paper(), bad, store=path)
    assert path.read_text() == "earlier result"
    assert [p.name for p in tmp_path.iterdir()] == ["run.nc"]
