"""File output that never leaves a half-written file: write to a temporary name, then rename."""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    If the block raises (or the process is interrupted), the temporary file is removed and an
    existing file at ``path`` is left untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        # mkstemp creates the file 0600; give it the mode a plain open() would have.
        os.chmod(tmp_path, 0o666 & ~_umask())
        os.replace(tmp_path, path)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def _umask() -> int:
    """The process's file-creation mask."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def no_cluster_lock() -> Iterator[None]:
    """While xarray writes netCDF, use a local lock even if a ``distributed.Client`` is open.

    With a Client open, ``Dataset.to_netcdf`` takes a cluster-wide ``distributed.Lock``
    through the scheduler; a driver interrupted (SIGTERM) while it waits for that lock, or a
    scheduler that is gone, deadlocks it. The studies write their files from the driver only,
    so a process-local lock is all that is needed. (dask's ``scheduler`` setting is what xarray
    consults to choose its lock.)
    """
    try:
        import dask
    except ImportError:  # pragma: no cover - a dependency
        yield
        return
    with dask.config.set(scheduler="synchronous"):
        yield


def write_netcdf(ds, path: str | os.PathLike, **kwargs) -> Path:
    """Write the :class:`xarray.Dataset` ``ds`` to ``path`` atomically, without a cluster lock.

    ``kwargs`` go to :meth:`xarray.Dataset.to_netcdf` (engine netcdf4). A dataset of plain
    NumPy variables whose coordinates are all dimensions (every result) is written with
    netCDF4 directly (:func:`write_plain_netcdf`, the same file): xarray's writer imports
    dask and dask.distributed to find a scheduler, about 0.7 s of a command that has none.
    """
    path = Path(path)
    encoding = kwargs.get("encoding") or {}
    if set(kwargs) <= {"encoding"} and _plain(ds, encoding):
        with atomic_path(path) as tmp:
            write_plain_netcdf(ds, tmp, encoding)
        return path
    with atomic_path(path) as tmp, no_cluster_lock():
        ds.to_netcdf(tmp, engine="netcdf4", **kwargs)
    return path


_ENCODING_KEYS = {"dtype", "zlib", "complevel", "shuffle"}


def _plain(ds, encoding: dict) -> bool:
    """Whether ``ds`` is written by :func:`write_plain_netcdf` as xarray would write it: NumPy
    data of numeric, boolean-free or string dtype, no non-dimension coordinates, no time
    units (CF date encoding), attributes of plain types, encodings of the keys it handles."""
    import numpy as np

    if set(ds.coords) - set(ds.dims):
        return False
    for name, var in ds.variables.items():
        if type(var.data) is not np.ndarray or var.dtype.kind not in "fiuU":
            return False
        if "since" in str(var.attrs.get("units", "")) or not set(encoding.get(name, {})) <= _ENCODING_KEYS:
            return False
        if name in ds.dims and var.dims != (name,):
            return False
    for attrs in [ds.attrs, *(v.attrs for v in ds.variables.values())]:
        for v in attrs.values():
            if not isinstance(v, (str, int, float, np.integer, np.floating)) or isinstance(v, bool):
                return False
    return True


def write_plain_netcdf(ds, path: str | os.PathLike, encoding: dict | None = None) -> None:
    """Write ``ds`` (see :func:`_plain`) to netCDF-4 with the netCDF4 library, as
    :meth:`xarray.Dataset.to_netcdf` writes it: the dimensions, every variable with its
    attributes (floats with ``_FillValue`` NaN; strings as variable-length strings), the
    global attributes, the ``dtype``/``zlib``/``complevel``/``shuffle`` of ``encoding``."""
    import netCDF4
    import numpy as np

    encoding = encoding or {}
    with netCDF4.Dataset(path, "w", format="NETCDF4") as nc:
        for dim, size in ds.sizes.items():
            nc.createDimension(dim, size)
        for name, var in ds.variables.items():
            enc = encoding.get(name, {})
            values = var.values
            if values.dtype.kind == "U":
                v = nc.createVariable(name, str, var.dims)
                v[:] = values.astype(object)
            else:
                dtype = np.dtype(enc.get("dtype", values.dtype))
                fill = np.nan if dtype.kind == "f" else None
                level = int(enc.get("complevel", 0)) if enc.get("zlib") else 0
                v = nc.createVariable(name, dtype, var.dims, fill_value=fill, zlib=level > 0, complevel=level or 4,
                                      shuffle=bool(enc.get("shuffle", False)) and level > 0)  # fmt: skip
                v.set_auto_maskandscale(False)
                v[...] = values.astype(dtype, copy=False)
            for k, a in var.attrs.items():
                v.setncattr(k, a)
        for k, a in ds.attrs.items():
            nc.setncattr(k, a)
