"""The result of a time simulation: an :class:`xarray.Dataset` with named SI variables.

Variables (MODEL.md section 9), dims ``time`` and ``mesh``: ``dte`` (delta, m), ``te``
(rotational transmission error, m), ``backlash`` (dynamic half backlash b, m),
``mesh_force`` (N), ``mesh_stiffness`` (N/m), ``contact`` (+1 drive, 0 separated, -1 back),
``center_distance`` (m), ``pressure_angle`` (rad), ``mesh_position`` (-); dims ``time`` and
``node``: ``x``, ``y`` (m), ``theta`` (rad) and, if recorded, ``xdot``, ``ydot``,
``thetadot``; dims ``time`` and ``bearing``: ``bearing_fx``, ``bearing_fy`` (N, the load the
shaft puts on the bearing). The attributes hold the configuration as TOML text and the
package version.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import xarray as xr

from ..mesh import kinematics as mk
from .io import atomic_path
from .metrics import METRICS, is_steady, summary

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from ..simulation import RunOutput, Simulation

_MESH_VARS = {
    "dte": (mk.MO_DTE, "m", "dynamic transmission error delta along the line of action (backlash included)"),
    "te": (mk.MO_TE, "m", "rotational transmission error sigma (r_ba theta_a + r_bb theta_b)"),
    "backlash": (mk.MO_B, "m", "dynamic half backlash b"),
    "mesh_force": (mk.MO_F, "N", "mesh force along the line of action"),
    "mesh_stiffness": (mk.MO_K, "N/m", "mesh stiffness k_m"),
    "contact": (mk.MO_CONTACT, "1", "contact state: +1 drive flank, 0 separated, -1 back flank"),
    "center_distance": (mk.MO_L, "m", "instantaneous centre distance L"),
    "pressure_angle": (mk.MO_ALPHA, "rad", "operating pressure angle alpha"),
    "mesh_position": (mk.MO_S, "1", "mesh position s in [0, 1)"),
}


class Result:
    """Steady-state time response of a gear rotor system.

    Parameters
    ----------
    ds : xarray.Dataset
        The data (see the module docstring); ``Result.ds`` gives it back.
    """

    def __init__(self, ds: xr.Dataset):
        self.ds = ds

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_run(cls, sim: "Simulation", out: "RunOutput") -> "Result":
        """Build a result from a :class:`~gearrotor.simulation.Simulation` and its raw run."""
        from .. import __version__
        from ..config import dumps

        system = sim.system
        asm = sim.assembly
        nodes = np.arange(1, system.n_nodes + 1)
        meshes = [m.name or f"mesh{k + 1}" for k, m in enumerate(system.meshes)]
        time = out.time
        data: dict[str, Any] = {}
        for name, (col, unit, desc) in _MESH_VARS.items():
            arr = out.mesh[:, :, col]
            if name == "contact":
                arr = arr.astype(np.int8)
            data[name] = (("time", "mesh"), arr, {"units": unit, "long_name": desc})
        dof = asm.dof
        for c, (name, unit) in enumerate((("x", "m"), ("y", "m"), ("theta", "rad"))):
            data[name] = (("time", "node"), out.q[:, dof[:, c]], {"units": unit, "long_name": _NODE_DESC[name]})
            if out.qd is not None:
                data[name + "dot"] = (("time", "node"), out.qd[:, dof[:, c]], {"units": unit + "/s"})
        data["bearing_fx"] = (("time", "bearing"), out.bearing[:, :, 0], {"units": "N", "long_name": "bearing load, x"})
        data["bearing_fy"] = (("time", "bearing"), out.bearing[:, :, 1], {"units": "N", "long_name": "bearing load, y"})
        data["nominal_speed"] = (("node",), asm.node_f[:, 6].copy(), {"units": "rad/s", "long_name": "nominal shaft speed"})
        data["nominal_acceleration"] = (("node",), asm.node_f[:, 11].copy(), {"units": "rad/s^2", "long_name": "nominal angular acceleration (speed ramp)"})
        data["bow"] = (("node",), asm.node_f[:, 4].copy(), {"units": "m", "long_name": "bow radius rho"})
        data["bow_phase"] = (("node",), asm.node_f[:, 5].copy(), {"units": "rad"})
        data["eccentricity"] = (("node",), asm.node_f[:, 2].copy(), {"units": "m"})
        data["eccentricity_phase"] = (("node",), asm.node_f[:, 3].copy(), {"units": "rad"})
        geo = [system.mesh_geometry(m) for m in system.meshes]
        data["mesh_node_a"] = (("mesh",), asm.mesh_i[:, 0] + 1)
        data["mesh_node_b"] = (("mesh",), asm.mesh_i[:, 1] + 1)
        data["mesh_teeth_a"] = (("mesh",), np.array([system.gear(m.gear_a).teeth for m in system.meshes], dtype=int))
        data["mesh_teeth_b"] = (("mesh",), np.array([system.gear(m.gear_b).teeth for m in system.meshes], dtype=int))
        data["mesh_frequency"] = (("mesh",), np.array([g.mesh_frequency for g in geo]), {"units": "Hz", "long_name": "nominal mesh frequency"})
        data["contact_ratio"] = (("mesh",), np.array([g.contact_ratio for g in geo]))
        coords = {
            "time": ("time", time, {"units": "s"}),
            "node": ("node", nodes),
            "mesh": ("mesh", meshes),
            "bearing": ("bearing", np.array([b.node for b in system.bearings], dtype=int), {"long_name": "bearing node"}),
        }
        attrs = {
            "title": f"gearrotor simulation of {system.name or 'a system'}",
            "gearrotor_version": __version__,
            "config": dumps(system, sim.options),
            "kinematics": ",".join(m.kinematics for m in system.meshes),
            "solver": out.stats.get("method", ""),
            "dt": float(out.dt) if out.dt else 0.0,
            "rhs_evaluations": int(out.stats.get("rhs_evaluations", 0)),
            "transient": sim.options.transient,
        }
        if any(m.kinematics == "paper" for m in system.meshes):
            attrs["note"] = "mesh kinematics 'paper': the seed's equations as printed (not conservative)"
        return cls(xr.Dataset(data, coords=coords, attrs=attrs))

    # ------------------------------------------------------------------ access
    def __getitem__(self, key: str) -> xr.DataArray:
        return self.ds[key]

    def __repr__(self) -> str:
        t = self.ds["time"].values
        return f"<gearrotor.Result {len(t)} samples, t = {t[0]:.4g}..{t[-1]:.4g} s, meshes {list(self.ds.mesh.values)}>"

    @property
    def time(self) -> np.ndarray:
        """Sample times (s)."""
        return self.ds["time"].values

    @property
    def dte(self) -> xr.DataArray:
        """DTE of the first mesh (m)."""
        return self.ds["dte"].isel(mesh=0)

    @property
    def config(self) -> str:
        """The full configuration of the run (TOML text)."""
        return self.ds.attrs["config"]

    def summary(self, mesh: int = 0) -> dict[str, float]:
        """Summary metrics of mesh ``mesh`` (SI; see :data:`gearrotor.results.metrics.METRICS`)."""
        return summary(self.ds, mesh)

    def is_steady(self, n_windows: int = 2, tolerance: float = 5e-3, mesh: int = 0) -> bool:
        """True if successive windows have the same DTE RMS (see :func:`~gearrotor.results.metrics.is_steady`)."""
        return is_steady(self.ds, n_windows, tolerance, mesh)

    def to_dataframe(self, variables: tuple[str, ...] = ("dte", "te", "backlash", "mesh_force", "contact"), mesh: int = 0) -> "pd.DataFrame":
        """Time histories of the mesh variables of mesh ``mesh`` as a pandas DataFrame (SI)."""
        cols = {f"{v} [{self.ds[v].attrs.get('units', '')}]": self.ds[v].isel(mesh=mesh).values for v in variables}
        import pandas as pd

        return pd.DataFrame(cols, index=pd.Index(self.time, name="time [s]"))

    # ------------------------------------------------------------------ files
    def save(self, path: str | os.PathLike) -> Path:
        """Write the dataset to netCDF atomically (temporary file, then rename)."""
        path = Path(path)
        enc = {v: {"zlib": True, "complevel": 1} for v in self.ds.data_vars if self.ds[v].ndim >= 1 and "time" in self.ds[v].dims}
        with atomic_path(path) as tmp:
            self.ds.to_netcdf(tmp, engine="netcdf4", encoding=enc)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Result":
        """Read a result written by :meth:`save`."""
        with xr.open_dataset(path, engine="netcdf4") as ds:
            return cls(ds.load())

    def to_csv(self, path: str | os.PathLike, mesh: int = 0) -> Path:
        """Export the DTE and related mesh variables of mesh ``mesh`` to CSV (atomic write)."""
        path = Path(path)
        with atomic_path(path) as tmp:
            self.to_dataframe(mesh=mesh).to_csv(tmp)
        return path

    # ------------------------------------------------------------------ plots
    def plot(self, kind: str = "dte", **kwargs):
        """Plot: ``kind`` = ``"dte"`` (time history), ``"spectrum"`` or ``"orbit"``; returns the Axes."""
        from .. import plot

        funcs = {"dte": plot.dte, "spectrum": plot.spectrum, "orbit": plot.orbit}
        if kind not in funcs:
            raise ValueError(f"unknown plot kind {kind!r}; expected one of {sorted(funcs)}")
        return funcs[kind](self, **kwargs)

    def plot_dte(self, **kwargs):
        """DTE against time (see :func:`gearrotor.plot.dte`)."""
        return self.plot("dte", **kwargs)

    def plot_spectrum(self, **kwargs):
        """Amplitude spectrum of the DTE with f_m and the shaft orders marked."""
        return self.plot("spectrum", **kwargs)

    def plot_orbit(self, node: int, **kwargs):
        """Orbit (x, y) of ``node``."""
        return self.plot("orbit", node=node, **kwargs)


_NODE_DESC = {
    "x": "horizontal displacement of the geometric centre",
    "y": "vertical displacement of the geometric centre",
    "theta": "rotation deviation from the nominal angle",
}


def load(path: str | os.PathLike) -> Result:
    """Read a :class:`Result` from a netCDF file."""
    return Result.load(path)


__all__ = ["Result", "load", "METRICS"]
