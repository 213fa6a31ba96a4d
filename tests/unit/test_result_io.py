"""Result files: the documented layout (float32 where it is lossless enough), round trips, compression."""

from __future__ import annotations

import netCDF4
import numpy as np
import pytest
import xarray as xr

import gearrotor as gr
from gearrotor.results.dataset import FLOAT32_VARIABLES, compression_level

EXACT = ("time", "dte", "te", "backlash", "mesh_force", "mesh_stiffness", "contact", "center_distance",
         "pressure_angle", "mesh_position", "theta")  # fmt: skip


@pytest.fixture(scope="module")
def result():
    # 3000 samples: enough for zlib to beat the chunk index it adds
    return gr.simulate(gr.presets.paper(bow={"pinion_shaft": 0.05e-3}), transient=0.0, duration=0.003, sample_dt=1e-6)


def test_round_trip_keeps_float64_variables_exact_and_rounds_the_float32_ones(result, tmp_path):
    path = result.save(tmp_path / "r.nc")
    back = gr.load(path)
    for v in EXACT:
        np.testing.assert_array_equal(back.ds[v].values, result.ds[v].values, err_msg=v)
    for v in ("x", "y", "bearing_fx", "bearing_fy"):
        assert back.ds[v].dtype == np.float64, v
        np.testing.assert_array_equal(back.ds[v].values, np.float32(result.ds[v].values).astype(float), err_msg=v)
    for v in result.ds.variables:
        assert back.ds[v].dtype == result.ds[v].dtype, v
        assert back.ds[v].attrs == result.ds[v].attrs, v
    assert back.ds.attrs == result.ds.attrs
    mem, disk = result.summary(), back.summary()
    assert disk.keys() == mem.keys()
    for k in mem:
        assert disk[k] == pytest.approx(mem[k], rel=1e-9, abs=0.0), k


def test_dtypes_on_disk_are_as_documented(result, tmp_path):
    path = result.save(tmp_path / "r.nc")
    with netCDF4.Dataset(path) as nc:
        for name, var in nc.variables.items():
            if "time" not in var.dimensions or name == "time":
                continue
            if name in FLOAT32_VARIABLES:
                assert var.dtype == np.float32, name
            elif name == "contact":
                assert var.dtype == np.int8
            else:
                assert var.dtype == np.float64, name
            assert var.filters()["zlib"] is False, name
        assert nc["time"].dtype == np.float64
        assert {"x", "y", "bearing_fx", "bearing_fy"} <= set(nc.variables)


@pytest.mark.parametrize("compress", [False, True])
@pytest.mark.parametrize("engine", ["netcdf4", "h5netcdf"])
def test_plain_xarray_opens_the_file(result, tmp_path, engine, compress):
    pytest.importorskip({"netcdf4": "netCDF4"}.get(engine, engine))
    path = result.save(tmp_path / "r.nc", compress=compress)
    with xr.open_dataset(path, engine=engine) as ds:
        assert ds["x"].dtype == np.float32  # as stored; Result.load casts it
        np.testing.assert_array_equal(ds["dte"].values, result.ds["dte"].values)
        np.testing.assert_array_equal(ds["x"].values, np.float32(result.ds["x"].values))
        assert ds.attrs["config"] == result.config


def test_compressed_files_are_smaller_and_read_back_the_same(result, tmp_path):
    plain = result.save(tmp_path / "plain.nc")
    small = result.save(tmp_path / "small.nc", compress=True)
    level = result.save(tmp_path / "level.nc", compress=4)
    assert small.stat().st_size < 0.9 * plain.stat().st_size
    assert level.stat().st_size <= small.stat().st_size * 1.01
    with netCDF4.Dataset(small) as nc:
        f = nc["dte"].filters()
        assert f["zlib"] and f["shuffle"] and f["complevel"] == 1
    a, b = gr.load(plain), gr.load(small)
    for v in a.ds.data_vars:
        np.testing.assert_array_equal(a.ds[v].values, b.ds[v].values, err_msg=v)


def test_bad_compression_is_refused_before_writing(result, tmp_path):
    for bad in (-1, 10, 1.5, "zlib"):
        with pytest.raises(ValueError, match="compress"):
            result.save(tmp_path / "bad.nc", compress=bad)
    assert not list(tmp_path.iterdir())
    assert [compression_level(c) for c in (False, True, 0, 3)] == [0, 1, 0, 3]


def test_lazy_load_decodes_to_float64_without_reading(result, tmp_path):
    path = result.save(tmp_path / "r.nc")
    lazy = gr.Result.load(path, lazy=True)
    try:
        assert lazy.ds["x"].dtype == np.float64
        assert not isinstance(lazy.ds["x"].variable._data, np.ndarray)  # not read yet
        np.testing.assert_array_equal(lazy.ds["x"].isel(node=3).values,
                                      np.float32(result.ds["x"].isel(node=3).values).astype(float))  # fmt: skip
        assert lazy.summary() == pytest.approx(result.summary(), rel=1e-9)
    finally:
        lazy.ds.close()


def test_a_loaded_result_saves_to_the_same_file_contents(result, tmp_path):
    back = gr.load(result.save(tmp_path / "a.nc"))
    again = gr.load(back.save(tmp_path / "b.nc"))
    for v in back.ds.variables:
        np.testing.assert_array_equal(again.ds[v].values, back.ds[v].values, err_msg=v)
        assert again.ds[v].dtype == back.ds[v].dtype


@pytest.mark.parametrize("compress", [False, True])
def test_the_direct_writer_writes_what_xarray_writes(result, tmp_path, compress):
    """Result.save writes with netCDF4 directly (results/io.py); the file equals the one of
    xarray's own writer with the same encoding: same variables in the same order, dtypes,
    attributes, filters, and the same decoded dataset."""
    from gearrotor.results.dataset import storage_encoding

    ds = result.ds
    enc = {v: storage_encoding(v, ds[v].dtype, compress) for v in ds.data_vars if "time" in ds[v].dims}
    result.save(tmp_path / "direct.nc", compress=compress)
    ds.to_netcdf(tmp_path / "xarray.nc", engine="netcdf4", encoding=enc)
    a, b = netCDF4.Dataset(tmp_path / "direct.nc"), netCDF4.Dataset(tmp_path / "xarray.nc")
    try:
        assert list(a.dimensions) == list(b.dimensions) and list(a.variables) == list(b.variables)
        assert sorted(a.ncattrs()) == sorted(b.ncattrs())
        for name, vb in b.variables.items():
            va = a.variables[name]
            assert (va.dtype, va.dimensions, va.filters(), sorted(va.ncattrs())) == (
                vb.dtype, vb.dimensions, vb.filters(), sorted(vb.ncattrs())), name
    finally:
        a.close()
        b.close()
    with xr.open_dataset(tmp_path / "direct.nc") as x, xr.open_dataset(tmp_path / "xarray.nc") as y:
        xr.testing.assert_identical(x.load(), y.load())


def test_a_dataset_the_direct_writer_cannot_write_goes_through_xarray(tmp_path):
    from gearrotor.results.io import write_netcdf

    ds = xr.Dataset({"a": ("t", np.arange(3.0))}, coords={"t": [0.0, 1.0, 2.0], "label": ("t", ["x", "y", "z"])})
    write_netcdf(ds, tmp_path / "c.nc")
    with xr.open_dataset(tmp_path / "c.nc") as back:
        xr.testing.assert_identical(back.load(), ds)


def test_a_streamed_run_caches_two_chunks_per_variable(tmp_path, monkeypatch):
    """A long streamed run must not grow with its length: netCDF-C 4.10 caches up to 64 MiB of
    chunks per variable by default, and the written chunks of a 10^6-sample run stayed there
    (a peak of 558 MB against 267 MB, ``gearrotor bench`` memory figure). Each variable of the
    store keeps at most two of its chunks, the written ones evicted first."""
    from gearrotor.results.store import NetCDFStore

    seen = {}
    original = NetCDFStore.close

    def close(self, *args, **kwargs):
        for name, var in self._vars.items():
            seen[name] = (var.get_var_chunk_cache(), var.chunking(), var.dtype.itemsize)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(NetCDFStore, "close", close)
    gr.simulate(gr.presets.paper(), transient=0.0, duration=0.01, store=tmp_path / "s.nc")
    assert {"time", "theta", "dte", "mesh_force"} <= set(seen)
    for name, ((size, _, preemption), chunks, itemsize) in seen.items():
        assert size == 2 * int(np.prod(chunks)) * itemsize < netCDF4.get_chunk_cache()[0], name
        assert preemption == 1.0
