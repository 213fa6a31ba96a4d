"""The profile-free stiffness models: rectangular wave, Fourier series, table (SI units)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ...errors import ConfigError
from .base import TABLE_POINTS, StiffnessCurve, StiffnessModel, _contact_ratio, _grid, _number, _read_only, _rect_wave

@dataclass(frozen=True)
class Rectangular(StiffnessModel):
    """The paper's rectangular wave: ``k_double`` for s < eps - 1, else ``k_single`` (N/m)."""

    k_single: float
    k_double: float
    name: ClassVar[str] = "rectangular"

    def rectangular_levels(self, geometry):
        return self.k_single, self.k_double, _contact_ratio(geometry.contact_ratio, geometry)

    def curve(self, geometry, n=TABLE_POINTS):
        s = _grid(n)
        eps = _contact_ratio(geometry.contact_ratio, geometry)
        return StiffnessCurve(*_read_only(s, _rect_wave(s, eps, self.k_single, self.k_double)), self, eps)

    def check(self, field):
        _number(self.k_single, f"{field}.k_single", "a positive stiffness in N/m", lo=0.0)
        _number(self.k_double, f"{field}.k_double", "a positive stiffness in N/m", lo=0.0)


@dataclass(frozen=True)
class Fourier(StiffnessModel):
    """k(s) = mean + sum_n cos[n-1] cos(2 pi n s) + sin[n-1] sin(2 pi n s), n = 1, 2, ... (N/m).

    ``cos`` and ``sin`` may have different lengths (the missing coefficients are zero). The
    kernel's table resolves harmonics well below :data:`TABLE_POINTS` / 2.
    """

    mean: float
    cos: tuple[float, ...] = ()
    sin: tuple[float, ...] = ()
    name: ClassVar[str] = "fourier"
    #: Highest harmonic order accepted.
    MAX_ORDER: ClassVar[int] = 64

    def evaluate(self, s) -> np.ndarray:
        """k at mesh positions ``s`` (N/m), exactly (no table)."""
        s = np.asarray(s, dtype=float)
        k = np.full_like(s, float(self.mean))
        for n, a in enumerate(self.cos, start=1):
            k += a * np.cos(2 * np.pi * n * s)
        for n, b in enumerate(self.sin, start=1):
            k += b * np.sin(2 * np.pi * n * s)
        return k

    def curve(self, geometry=None, n=TABLE_POINTS):
        s = _grid(n)
        return StiffnessCurve(*_read_only(s, self.evaluate(s)), self)

    def check(self, field):
        _number(self.mean, f"{field}.stiffness_mean", "a positive stiffness in N/m", lo=0.0)
        for key, vals in (("stiffness_cos", self.cos), ("stiffness_sin", self.sin)):
            if len(vals) > self.MAX_ORDER:
                raise ConfigError(f"{field}.{key}",
                                  f"at most {self.MAX_ORDER} harmonics are supported, got {len(vals)}")  # fmt: skip
            for i, v in enumerate(vals):
                _number(v, f"{field}.{key}[{i}]", "a stiffness amplitude in N/m")
        k_min = float(self.evaluate(np.arange(8192) / 8192).min())
        if not k_min > 0:
            raise ConfigError(
                f"{field}.stiffness_cos",
                f"the series goes down to {k_min:.4g} N/m: expected a stiffness that stays positive over the cycle",
            )


@dataclass(frozen=True)
class Table(StiffnessModel):
    """Stiffness ``k`` (N/m) at mesh positions ``s`` (strictly increasing in [0, 1)),
    interpolated linearly and periodically (from the last point back to the first at s + 1)."""

    s: tuple[float, ...]
    k: tuple[float, ...]
    name: ClassVar[str] = "table"

    def evaluate(self, s) -> np.ndarray:
        """k at mesh positions ``s`` (N/m), periodic linear interpolation of the points."""
        s = np.asarray(s, dtype=float)
        return np.interp(s - np.floor(s), np.asarray(self.s, dtype=float), np.asarray(self.k, dtype=float), period=1.0)

    def curve(self, geometry=None, n=TABLE_POINTS):
        s = _grid(n)
        return StiffnessCurve(*_read_only(s, self.evaluate(s)), self)

    def check(self, field):
        fs, fk = f"{field}.stiffness_table_s", f"{field}.stiffness_table_k"
        if len(self.s) < 2:
            raise ConfigError(fs, f"expected at least 2 points, got {len(self.s)}")
        if len(self.k) != len(self.s):
            raise ConfigError(fk, f"expected one stiffness per mesh position ({len(self.s)}), got {len(self.k)}")
        for i, (si, ki) in enumerate(zip(self.s, self.k)):
            _number(si, f"{fs}[{i}]", "a mesh position in [0, 1)", lo=0.0, hi=1.0, lo_open=False)
            _number(ki, f"{fk}[{i}]", "a positive stiffness in N/m", lo=0.0)
            if i and not si > self.s[i - 1]:
                raise ConfigError(f"{fs}[{i}]", f"the mesh positions must increase strictly, got "
                                  f"{self.s[i - 1]!r} then {si!r}")  # fmt: skip


# ---------------------------------------------------------------------------------- ISO 6336
#: ISO 6336-1:2006 eq. (71): coefficients C1..C9 of q' (mm um / N).
