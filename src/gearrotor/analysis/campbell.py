"""Campbell (interference) diagram: natural frequencies against the input speed, with the
excitation orders (mesh frequency and its harmonics, shaft speeds) and their crossings.

At each speed the linearised system (:func:`gearrotor.dynamics.linear.linearise` at that
input speed, so that beam shafts carry their gyroscopic term Omega G in C) is analysed by
:func:`~gearrotor.analysis.damped.linear_modes`: the undamped natural frequencies of
M q'' + C_g q' + K q = 0 (C_g the gyroscopic part of C) are the diagram's curves, and each
mode's damped frequency, damping ratio, logarithmic decrement and whirl (forward/backward
relative to the spin) come from the damped state-space modes paired with it by MAC. Modes are
tracked from speed to speed by MAC (:func:`~gearrotor.analysis.damped.match`), not by
ascending order: a curve is one mode through crossings and veerings. With the chain shaft
model (no gyroscopic terms) the frequencies do not depend on the speed.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np
import xarray as xr

from ..errors import ConfigError
from ..model.system import System
from ..results.io import atomic_path
from .base import AnalysisResult
from .damped import linear_modes, match, paired

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

RPM = 60.0 / (2 * math.pi)


class CampbellResult(AnalysisResult):
    """Natural frequencies against input speed, excitation orders and crossings.

    Dataset: ``frequency`` (speed, mode) (Hz), the undamped natural frequency of each elastic
    mode with the gyroscopic coupling of that speed, the modes numbered at the first speed in
    ascending frequency as by :func:`~gearrotor.analysis.modes.modal_analysis` (under the
    ``torque`` drive law the first elastic mode is mode 2) and tracked by MAC; of the damped
    mode paired with it (NaN where that is overdamped): ``damped_frequency`` (Hz),
    ``damping_ratio`` (-), ``log_decrement`` (-); ``whirl`` (``"forward"``, ``"backward"``,
    ``"none"``, ``"torsional"``) and ``whirl_ratio`` (-1..1); ``excitation_order``
    (excitation) (multiples of the input speed), ``excitation_kind`` (``"mesh"`` or
    ``"shaft"``); crossings along dim ``crossing``: ``crossing_speed`` (rad/s),
    ``crossing_frequency`` (Hz), ``crossing_mode``, ``crossing_order``,
    ``crossing_excitation``. Coordinate ``speed`` (rad/s, input shaft); attribute
    ``input_speed`` the system's nominal speed (rad/s).
    """

    kind = "campbell"
    plotter = "campbell"

    @property
    def speeds(self) -> np.ndarray:
        """Input speeds (rad/s)."""
        return self.ds["speed"].values

    def to_dataframe(self) -> "pd.DataFrame":
        """Long table: ``speed_rad_s``, ``speed_rpm``, ``mode``, ``frequency_hz`` (undamped, with
        gyroscopics), ``damping_ratio``, ``whirl``, ``damped_frequency_hz``, ``log_decrement``."""
        import pandas as pd

        ds = self.ds
        f = ds["frequency"]
        w, m = np.meshgrid(f["speed"].values, f["mode"].values, indexing="ij")
        return pd.DataFrame({"speed_rad_s": w.ravel(), "speed_rpm": w.ravel() * RPM, "mode": m.ravel(),
                             "frequency_hz": f.values.ravel(), "damping_ratio": ds["damping_ratio"].values.ravel(),
                             "whirl": ds["whirl"].values.astype(str).ravel(),
                             "damped_frequency_hz": ds["damped_frequency"].values.ravel(),
                             "log_decrement": ds["log_decrement"].values.ravel()})  # fmt: skip

    @property
    def crossings(self) -> "pd.DataFrame":
        """Crossings of an excitation order with a mode: ``excitation``, ``order``, ``mode``,
        ``speed_rad_s``, ``speed_rpm``, ``frequency_hz`` (interpolated linearly between speeds)."""
        import pandas as pd

        ds = self.ds
        w = ds["crossing_speed"].values
        return pd.DataFrame({
            "excitation": ds["crossing_excitation"].values.astype(str), "order": ds["crossing_order"].values,
            "mode": ds["crossing_mode"].values.astype(int), "speed_rad_s": w, "speed_rpm": w * RPM,
            "frequency_hz": ds["crossing_frequency"].values,
        })  # fmt: skip

    def crossings_to_csv(self, path: str | os.PathLike) -> Path:
        """Write :attr:`crossings` to CSV atomically; returns the path."""
        path = Path(path)
        df = self.crossings
        with atomic_path(path) as tmp:
            df.to_csv(tmp, index=False)
        return path


def excitation_orders(system: System, mesh_harmonics: int = 3,
                      shaft_orders: Sequence[int] = (1,)) -> list[tuple[str, str, float]]:  # fmt: skip
    """The excitations as (name, kind, order), the order in multiples of the input shaft speed.

    Each mesh gives k z_a |omega_a / omega_in| for k = 1..``mesh_harmonics`` (``"f_m"``,
    ``"2f_m"``, ... with the mesh name when there are several); each shaft gives its speed ratio
    times every entry of ``shaft_orders`` (``"1x pinion_shaft"``).
    """
    w = system.shaft_speeds
    w_in = w[system.shaft_of_node(system.drive.input_node)]
    out = []
    for k, m in enumerate(system.meshes):
        ga = system.gear(m.gear_a)
        base = ga.teeth * abs(w[system.shaft_of_node(ga.node)] / w_in)
        tag = "" if len(system.meshes) == 1 else f" ({m.name or f'mesh{k + 1}'})"
        for h in range(1, mesh_harmonics + 1):
            out.append((f"{h if h > 1 else ''}f_m{tag}", "mesh", h * base))
    for s, shaft in enumerate(system.shafts):
        for o in shaft_orders:
            out.append((f"{o}x {shaft.name}", "shaft", o * abs(w[s] / w_in)))
    return out


def campbell_diagram(system: System, speeds: Sequence[float], *, mesh_harmonics: int = 3,
                     shaft_orders: Sequence[int] = (1,)) -> CampbellResult:  # fmt: skip
    """Natural frequencies of the linearised system at each input speed, and the crossings.

    Parameters
    ----------
    system : System
        The model; its input speed is replaced by each entry of ``speeds``.
    speeds : sequence of float
        Input shaft speeds (rad/s, positive), ascending.
    mesh_harmonics : int
        Number of mesh-frequency harmonics drawn and intersected (1 = f_m only).
    shaft_orders : sequence of int
        Multiples of each shaft's speed drawn and intersected.

    Returns
    -------
    CampbellResult
        Frequencies (Hz) of the elastic modes per speed, the excitation orders and the
        crossings (speed (rad/s), order, mode, frequency (Hz)).
    """
    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size < 2 or not np.all(np.isfinite(speeds)) or np.any(speeds <= 0):
        raise ConfigError("speeds", "expected at least two positive input speeds in rad/s")
    if np.any(np.diff(speeds) <= 0):
        raise ConfigError("speeds", "expected ascending input speeds")
    if mesh_harmonics < 0:
        raise ConfigError("mesh_harmonics", f"must be >= 0, got {mesh_harmonics!r}")
    system = system.validate()
    F, extra, numbers = _tracked(system, speeds)
    exc = excitation_orders(system, mesh_harmonics, shaft_orders)
    rows = _crossings(speeds, F, numbers, exc)
    data = {
        "frequency": (("speed", "mode"), F,
                      {"units": "Hz", "long_name": "undamped natural frequency, gyroscopics included"}),
        "damped_frequency": (("speed", "mode"), extra["frequency"],
                             {"units": "Hz", "long_name": "damped natural frequency"}),
        "damping_ratio": (("speed", "mode"), extra["damping_ratio"], {"units": "1"}),
        "log_decrement": (("speed", "mode"), extra["log_decrement"],
                          {"units": "1", "long_name": "logarithmic decrement"}),
        "whirl": (("speed", "mode"), extra["whirl"], {"long_name": "whirl relative to the spin"}),
        "whirl_ratio": (("speed", "mode"), extra["whirl_ratio"],
                        {"units": "1", "long_name": "+1: circular forward whirl"}),
        "excitation_order": (("excitation",), np.array([e[2] for e in exc]),
                             {"units": "1", "long_name": "excitation frequency / input shaft frequency"}),  # fmt: skip
        "excitation_kind": (("excitation",), np.array([e[1] for e in exc], dtype=object)),
        "crossing_speed": (("crossing",), np.array([r[3] for r in rows]), {"units": "rad/s"}),
        "crossing_frequency": (("crossing",), np.array([r[4] for r in rows]), {"units": "Hz"}),
        "crossing_mode": (("crossing",), np.array([r[2] for r in rows], dtype=np.int64)),
        "crossing_order": (("crossing",), np.array([r[1] for r in rows])),
        "crossing_excitation": (("crossing",), np.array([r[0] for r in rows], dtype=object)),
    }
    coords = {
        "speed": ("speed", speeds, {"units": "rad/s", "long_name": "input shaft speed"}),
        "mode": ("mode", numbers,
                 {"long_name": "mode number (as in modal_analysis at the first speed), tracked by MAC"}),
        "excitation": ("excitation", np.array([e[0] for e in exc], dtype=object)),
        "crossing": ("crossing", np.arange(len(rows))),
    }
    from .. import __version__
    from ..config import dumps

    attrs = {"title": f"Campbell diagram of {system.name or 'a system'}", "gearrotor_version": __version__,
             "config": dumps(system), "input_speed": system.drive.input_speed,
             "kinematics": ",".join(m.kinematics for m in system.meshes)}  # fmt: skip
    return CampbellResult(xr.Dataset(data, coords=coords, attrs=attrs))


def _tracked(system: System, speeds: np.ndarray) -> tuple[np.ndarray, dict, np.ndarray]:
    """Per speed the modes of :func:`~gearrotor.analysis.damped.linear_modes`, ordered so that
    column j is the mode that continues column j of the previous speed (MAC on the undamped
    gyroscopic shapes, M-weighted; ties between equal MAC broken by frequency)."""
    keys = ("frequency", "damping_ratio", "log_decrement", "whirl", "whirl_ratio")
    F, cols, prev, numbers, n = [], {k: [] for k in keys}, None, None, None
    for w in speeds:
        lm = linear_modes(replace(system, drive=replace(system.drive, input_speed=float(w))))
        v = paired(lm)
        f = v["undamped_frequency"]
        shapes = lm.undamped.shapes
        if prev is None:
            n = f.size
            order = np.arange(n)
            numbers = np.arange(lm.undamped.n_rigid + 1, lm.undamped.n_rigid + 1 + n)
        else:
            n = min(n, f.size)
            order = match(prev[0][:, :n], shapes, lm.M, prev[1][:n], f)[:n]
        order = order[:n]
        prev = (shapes[:, order], f[order])
        F.append(f[order])
        for k in ("frequency", "damping_ratio", "log_decrement"):
            cols[k].append(v[k][order])
        cols["whirl"].append(np.array(lm.whirl, dtype=object)[order])
        cols["whirl_ratio"].append(lm.whirl_ratio[order])
    F = np.array([f[:n] for f in F])
    extra = {k: np.array([c[:n] for c in val]) for k, val in cols.items()}
    extra["whirl"] = extra["whirl"].astype(object)
    return F, extra, numbers[:n]


def _crossings(speeds: np.ndarray, F: np.ndarray, numbers: np.ndarray, exc) -> list[tuple]:
    """Sign changes of order * speed / 2 pi - f_mode, interpolated linearly in speed."""
    rows = []
    for name, _, order in exc:
        f_exc = order * speeds / (2 * math.pi)
        for m in range(F.shape[1]):
            g = f_exc - F[:, m]
            for i in range(len(speeds) - 1):
                if g[i] == 0.0:
                    rows.append((name, order, int(numbers[m]), speeds[i], F[i, m]))
                elif g[i] * g[i + 1] < 0:
                    u = g[i] / (g[i] - g[i + 1])
                    w = speeds[i] + u * (speeds[i + 1] - speeds[i])
                    rows.append((name, order, int(numbers[m]), w, F[i, m] + u * (F[i + 1, m] - F[i, m])))
            if g[-1] == 0.0:
                rows.append((name, order, int(numbers[m]), speeds[-1], F[-1, m]))
    rows.sort(key=lambda r: (r[3], r[2]))
    return rows


__all__ = ["CampbellResult", "campbell_diagram", "excitation_orders", "RPM"]
