"""Streaming a run to a netCDF file as it is computed, so that memory does not grow with it.

``simulate(system, options, store="run.nc")`` hands a :class:`NetCDFStore` to the integrator
loop: every chunk of samples is appended to the file and the buffers are reused, so a 10 s
record costs the same memory as a 5 ms one. The file is written under a temporary name and
renamed when the run has finished; an interrupted or failed run leaves no file behind and
never replaces an earlier result. The file has the layout of :meth:`Result.save`.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .dataset import static_parts, time_variables

if TYPE_CHECKING:  # pragma: no cover
    from ..simulation import Simulation


class NetCDFStore:
    """Append the samples of one run to a netCDF file.

    Parameters
    ----------
    path : path-like
        Final file name.
    sim : Simulation
        The simulation being run (for the layout and the static variables).
    """

    def __init__(self, path: str | os.PathLike, sim: "Simulation"):
        import netCDF4

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".tmp", dir=self.path.parent)
        os.close(fd)
        self._tmp = Path(tmp)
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
        tvar = self.nc.createVariable("time", "f8", ("time",))
        tvar.units = "s"
        for name, (dims, values, *rest) in static.items():
            values = np.asarray(values)
            var = self.nc.createVariable(name, values.dtype, dims)
            var[:] = values
            for k, v in (rest[0] if rest else {}).items():
                var.setncattr(k, v)
        self._vars: dict = {}

    def write(self, time: np.ndarray, q: np.ndarray, qd: np.ndarray | None, mesh: np.ndarray, bearing: np.ndarray) -> None:
        """Append a block of samples."""
        data = time_variables(self.sim.assembly, q, qd, mesh, bearing)
        k0, k1 = self.n, self.n + len(time)
        self.nc["time"][k0:k1] = time
        for name, (dims, values, attrs) in data.items():
            if name not in self._vars:
                var = self.nc.createVariable(name, values.dtype, dims, zlib=True, complevel=1)
                for k, v in attrs.items():
                    var.setncattr(k, v)
                self._vars[name] = var
            self._vars[name][k0:k1] = values
        self.n = k1

    def close(self, stats: dict) -> Path:
        """Write the attributes, close, and rename onto the final path."""
        _, _, attrs = static_parts(self.sim.system, self.sim.assembly, self.sim.options, stats)
        for k, v in attrs.items():
            self.nc.setncattr(k, v)
        self.nc.close()
        os.replace(self._tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Close and remove the temporary file (the final path is left untouched)."""
        try:
            self.nc.close()
        except Exception:  # noqa: BLE001 - already closed or broken: removal is what matters
            pass
        self._tmp.unlink(missing_ok=True)
