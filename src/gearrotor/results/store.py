"""Streaming a run to a netCDF file as it is computed, so that memory does not grow with it.

``simulate(system, options, store="run.nc")`` hands a :class:`NetCDFStore` to the integrator
loop: every chunk of samples is appended to the file and the buffers are reused, so a 10 s
record costs the same memory as a short one (one chunk of the integrator, 20 ms of record). The file is written under a temporary name and
renamed when the run has finished; an interrupted or failed run leaves no file behind and
never replaces an earlier result. The file has the layout of :meth:`Result.save` (float32
for the variables of :data:`~gearrotor.results.dataset.FLOAT32_VARIABLES`, no compression
unless asked for), the time variables chunked by the integrator's blocks of samples.
"""

from __future__ import annotations

import contextlib
import errno
import glob
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .dataset import compression_level, static_parts, storage_encoding, time_variables
from .drift import drift_attrs, speed_drift
from .io import _umask

if TYPE_CHECKING:  # pragma: no cover
    from ..simulation import Simulation


def _write_error(path: Path, exc: BaseException) -> OSError:
    """An :class:`OSError` for a failed write of ``path``: "no space left" when the disk is full."""
    try:
        free = shutil.disk_usage(path.parent).free
    except OSError:
        free = None
    if getattr(exc, "errno", None) == errno.ENOSPC or (free is not None and free < 1 << 20):
        return OSError(errno.ENOSPC, "no space left on the device: the run was stopped and nothing was written "
                                     "(an earlier file of this name is untouched)", str(path))  # fmt: skip
    return OSError(errno.EIO, f"cannot write the result ({type(exc).__name__}: {exc}); nothing was written",
                   str(path))  # fmt: skip


def clean_stale_temporaries(path: str | os.PathLike) -> list[Path]:
    """Remove the temporary files of ``path`` (``.<name>.<pid>.*.tmp``) whose run is gone.

    A run killed with SIGKILL cannot remove its temporary file. A temporary file whose
    process id is no longer alive is removed; one without a process id in its name (an
    older gearrotor) if it is older than an hour. Returns the removed files.
    """
    path = Path(path)
    removed = []
    for tmp in path.parent.glob(f".{glob.escape(path.name)}.*.tmp"):
        parts = tmp.name[len(path.name) + 2:].split(".")
        pid = int(parts[0]) if parts and parts[0].isdigit() else None
        stale = (not _alive(pid)) if pid is not None else (time.time() - _mtime(tmp) > 3600)
        if stale and pid != os.getpid():
            tmp.unlink(missing_ok=True)
            removed.append(tmp)
    return removed


def _mtime(p: Path) -> float:
    try:
        return p.stat().st_mtime
    except OSError:
        return time.time()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class NetCDFStore:
    """Append the samples of one run to a netCDF file.

    Parameters
    ----------
    path : path-like
        Final file name.
    sim : Simulation
        The simulation being run (for the layout and the static variables).
    compress : bool or int
        As for :meth:`~gearrotor.results.Result.save`: ``False`` (default) none, ``True`` or a
        zlib level 1..9 zlib with the shuffle filter.
    """

    def __init__(self, path: str | os.PathLike, sim: "Simulation", compress: bool | int = False):
        import netCDF4

        self.path = Path(path)
        self.compress = compression_level(compress)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        clean_stale_temporaries(self.path)
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.{os.getpid()}.", suffix=".tmp", dir=self.path.parent)
        self._tmp = Path(tmp)
        os.close(fd)
        try:
            self.sim = sim
            self.n = 0
            self.nc = netCDF4.Dataset(self._tmp, "w", format="NETCDF4")
            static, coords, _ = static_parts(sim.system, sim.assembly, sim.options, {})
            self.nc.createDimension("time", None)
            for name, spec in coords.items():
                dims, values = spec[0], np.asarray(spec[1])
                self.nc.createDimension(dims, len(values))
                var = self.nc.createVariable(name, str if values.dtype.kind in "US" else values.dtype, (dims,))
                var[:] = values.astype(object) if values.dtype.kind in "US" else values
                for k, v in (spec[2] if len(spec) > 2 else {}).items():
                    var.setncattr(k, v)
            # netCDF chunks of the integrator's blocks of samples
            from ..simulation import chunk_samples

            opt = sim.options
            self._rows = max(1, min(int(opt.n_samples), chunk_samples(opt.sample_dt)))
            self._vars: dict = {"time": self._create("time", np.dtype("f8"), ("time",), {"units": "s"})}
            for name, (dims, values, *rest) in static.items():
                values = np.asarray(values)
                var = self.nc.createVariable(name, values.dtype, dims)
                var[:] = values
                for k, v in (rest[0] if rest else {}).items():
                    var.setncattr(k, v)
        except BaseException:
            with contextlib.suppress(Exception):
                self.nc.close()
            self._tmp.unlink(missing_ok=True)
            raise

    def write(self, time: np.ndarray, q: np.ndarray, qd: np.ndarray | None, mesh: np.ndarray, bearing: np.ndarray) -> None:
        """Append a block of samples; a failed write (full disk) raises :class:`OSError` naming the file."""
        try:
            self._write(time, q, qd, mesh, bearing)
        except (RuntimeError, OSError) as exc:
            raise _write_error(self.path, exc) from None

    def _write(self, time, q, qd, mesh, bearing) -> None:
        data = time_variables(self.sim.assembly, q, qd, mesh, bearing)
        k0, k1 = self.n, self.n + len(time)
        self._vars["time"][k0:k1] = time
        for name, (dims, values, attrs) in data.items():
            if name not in self._vars:
                self._vars[name] = self._create(name, values.dtype, dims, attrs)
            self._vars[name][k0:k1] = values
        self.n = k1

    def _create(self, name: str, dtype: np.dtype, dims: tuple[str, ...], attrs: dict):
        """A time variable in the layout of :func:`~gearrotor.results.dataset.storage_encoding`."""
        enc = storage_encoding(name, dtype, self.compress)
        chunks = (self._rows,) + tuple(max(1, len(self.nc.dimensions[d])) for d in dims[1:])
        var = self.nc.createVariable(name, np.dtype(enc.get("dtype", dtype)), dims, zlib=enc.get("zlib", False),
                                     complevel=enc.get("complevel", 4), shuffle=enc.get("shuffle", False),
                                     chunksizes=chunks)  # fmt: skip
        # the samples come in order, a chunk at a time, each chunk written once: a cache of two
        # chunks, the written ones evicted first (netCDF-C 4.10 caches up to 64 MiB per variable
        # by default, which a long streamed run filled: 330 MB more at 10^6 samples)
        var.set_var_chunk_cache(size=2 * int(np.prod(chunks)) * var.dtype.itemsize, nelems=11, preemption=1.0)
        for k, v in attrs.items():
            var.setncattr(k, v)
        return var

    def close(self, stats: dict, drift: bool = False) -> Path:
        """Write the attributes, close, and rename onto the final path (mode as a plain ``open``).

        With ``drift``, the mean-speed check of :mod:`gearrotor.results.drift` is written into
        the attributes too. A failure (full disk) removes the temporary file and raises
        :class:`OSError` naming the file.
        """
        try:
            _, _, attrs = static_parts(self.sim.system, self.sim.assembly, self.sim.options, stats)
            if drift:
                attrs.update(drift_attrs(self._drift()))
            for k, v in attrs.items():
                self.nc.setncattr(k, v)
            self.nc.close()
            os.chmod(self._tmp, 0o666 & ~_umask())  # mkstemp made it 0600
            os.replace(self._tmp, self.path)
        except BaseException as exc:
            self.abort()
            if isinstance(exc, (RuntimeError, OSError)):
                raise _write_error(self.path, exc) from None
            raise
        return self.path

    def _drift(self) -> dict[int, float]:
        nc = self.nc
        nodes = sorted({int(v) for name in ("mesh_node_a", "mesh_node_b") if name in nc.variables
                        for v in np.atleast_1d(nc[name][:])})  # fmt: skip
        if not nodes or "theta" not in nc.variables or self.n < 2:
            return {}
        index = {int(v): i for i, v in enumerate(np.asarray(nc["node"][:]))}
        nominal = np.asarray(nc["nominal_speed"][:])
        acc = np.asarray(nc["nominal_acceleration"][:]) if "nominal_acceleration" in nc.variables else None
        th = nc["theta"]
        theta = {n: np.asarray(th[[0, self.n - 1], index[n]]) for n in nodes}
        time = np.asarray(nc["time"][[0, self.n - 1]])
        return speed_drift(time, theta, {n: float(nominal[index[n]]) for n in nodes},
                           None if acc is None else {n: float(acc[index[n]]) for n in nodes})  # fmt: skip

    def abort(self) -> None:
        """Close and remove the temporary file (the final path is left untouched)."""
        try:
            self.nc.close()
        except Exception:  # noqa: BLE001 - already closed or broken: removal is what matters
            pass
        self._tmp.unlink(missing_ok=True)
