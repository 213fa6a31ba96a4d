"""ISO 6336-1:2006 (method B) single and mesh stiffness of a spur pair, as a stiffness model."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar


from ...errors import ConfigError
from .base import (
    ISO_WAVES,
    TABLE_POINTS,
    PairGeometry,
    StiffnessCurve,
    StiffnessModel,
    _contact_ratio,
    _grid,
    _number,
    _read_only,
    _rect_wave,
)


ISO_C = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)


@dataclass(frozen=True)
class ISOStiffness:
    """ISO 6336-1 method B stiffness values of a pair.

    Attributes
    ----------
    q_min : float
        Minimum flexibility q' of a tooth pair (mm um/N, as in the standard).
    c_th : float
        Theoretical single stiffness c'_th = 1/q' (N/(mm um)).
    c_single : float
        Single stiffness c' = c'_th C_M C_R C_B cos(beta) (N/(mm um)).
    c_gamma_alpha : float
        Mean mesh stiffness c_gamma_alpha = c' (0.75 eps + 0.25) (N/(mm um)).
    k_single, k_mean : float
        c' B and c_gamma_alpha B (N/m).
    contact_ratio : float
        The eps_alpha used (-).
    factors : dict
        C_M, C_R, C_B and cos(beta).
    """

    q_min: float
    c_th: float
    c_single: float
    c_gamma_alpha: float
    k_single: float
    k_mean: float
    contact_ratio: float
    factors: dict


def iso_blank_factor(web_ratio: float, rim_thickness: float, module: float) -> float:
    """ISO 6336-1 gear blank factor C_R = 1 + ln(b_s/b) / (5 exp(s_R/(5 m))).

    Parameters
    ----------
    web_ratio : float
        Web thickness over face width b_s/b (-), clipped to [0.2, 1.2]; 1.2 and above is a
        solid disc (C_R = 1).
    rim_thickness : float
        Rim thickness s_R (m), at least one module.
    module : float
        Module m (m).
    """
    r = min(max(web_ratio, 0.2), 1.2)
    if r >= 1.0:
        return 1.0
    return 1.0 + math.log(r) / (5.0 * math.exp(max(rim_thickness, module) / (5.0 * module)))


@dataclass(frozen=True)
class ISO6336(StiffnessModel):
    """ISO 6336-1:2006 method B: single stiffness c' and mesh stiffness c_gamma_alpha.

    q' = C1 + C2/z_n1 + C3/z_n2 + C4 x1 + C5 x1/z_n1 + C6 x2 + C7 x2/z_n2 + C8 x1^2 + C9 x2^2
    (mm um/N, the equivalent numbers of teeth z_n = z for spur gears), c'_th = 1/q',
    c' = c'_th C_M C_R C_B cos(beta) with C_M = 0.8, C_B = [1 + 0.5 (1.2 - h_fP/m)]
    [1 - 0.02 (20 deg - alpha0)], cos(beta) = 1 (spur), and c_gamma_alpha = c' (0.75 eps + 0.25).
    The load correction for F_t/b < 100 N/mm is not applied (the paper's pair carries
    2000 N over 20 mm, exactly 100 N/mm).

    Parameters
    ----------
    wave : str
        ``"rectangular"``: single-pair value c' B for s >= eps - 1 and the double-pair value
        that makes the mean c_gamma_alpha B; ``"smooth"``: the same levels joined by raised-
        cosine transitions of width ``smoothing`` centred on the switches (same mean).
    smoothing : float
        Width of each transition of the smooth wave, a fraction of the mesh cycle (-).
    profile_shift_a, profile_shift_b : float
        Profile shift coefficients x of gears a and b (-).
    blank_factor : float
        Gear blank factor C_R in (0, 1]; 1 for solid discs (see :func:`iso_blank_factor`).
    rack_dedendum : float
        Dedendum of the basic rack h_fP/m (-), 1.25 for the standard rack.
    """

    wave: str = "rectangular"
    smoothing: float = 0.1
    profile_shift_a: float = 0.0
    profile_shift_b: float = 0.0
    blank_factor: float = 1.0
    rack_dedendum: float = 1.25
    name: ClassVar[str] = "iso6336"
    #: Correction factor C_M of ISO 6336-1 (theory against measurement).
    C_M: ClassVar[float] = 0.8

    def values(self, geometry: PairGeometry) -> ISOStiffness:
        """The ISO values for ``geometry`` (see :class:`ISOStiffness`)."""
        c1, c2, c3, c4, c5, c6, c7, c8, c9 = ISO_C
        z1, z2 = geometry.teeth_a, geometry.teeth_b
        x1, x2 = self.profile_shift_a, self.profile_shift_b
        q = c1 + c2 / z1 + c3 / z2 + c4 * x1 + c5 * x1 / z1 + c6 * x2 + c7 * x2 / z2 + c8 * x1**2 + c9 * x2**2
        c_th = 1.0 / q
        alpha_deg = math.degrees(geometry.pressure_angle)
        c_b = (1.0 + 0.5 * (1.2 - self.rack_dedendum)) * (1.0 - 0.02 * (20.0 - alpha_deg))
        c_single = c_th * self.C_M * self.blank_factor * c_b * 1.0
        eps = _contact_ratio(geometry.contact_ratio, geometry, x1, x2)
        c_ga = c_single * (0.75 * eps + 0.25)
        width_mm = geometry.face_width * 1e3
        to_si = 1e6  # N/um -> N/m
        return ISOStiffness(q, c_th, c_single, c_ga, c_single * width_mm * to_si, c_ga * width_mm * to_si, eps,
                            {"C_M": self.C_M, "C_R": self.blank_factor, "C_B": c_b, "cos_beta": 1.0})  # fmt: skip

    def _levels(self, geometry):
        v = self.values(geometry)
        eps = v.contact_ratio
        k_double = (v.k_mean - (2.0 - eps) * v.k_single) / (eps - 1.0)
        return v.k_single, k_double, eps

    def rectangular_levels(self, geometry):
        return self._levels(geometry) if self.wave == "rectangular" else None

    def curve(self, geometry, n=TABLE_POINTS):
        k_single, k_double, eps = self._levels(geometry)
        s = _grid(n)
        width = self.smoothing if self.wave == "smooth" else 0.0
        return StiffnessCurve(*_read_only(s, _rect_wave(s, eps, k_single, k_double, width)), self, eps)

    def check(self, field):
        if self.wave not in ISO_WAVES:
            raise ConfigError(f"{field}.iso_wave", f"unknown wave {self.wave!r}; expected one of {list(ISO_WAVES)}")
        _number(self.smoothing, f"{field}.iso_smoothing", "a fraction of the mesh cycle in (0, 1)", lo=0.0, hi=1.0)
        for key in ("profile_shift_a", "profile_shift_b"):
            _number(getattr(self, key), f"{field}.{key}", "a profile shift coefficient in (-1, 2)", lo=-1.0, hi=2.0)
        _number(self.blank_factor, f"{field}.iso_blank_factor", "a gear blank factor C_R in (0, 1]", lo=0.0, hi=1.0,
                hi_open=False)  # fmt: skip
        _number(self.rack_dedendum, f"{field}.iso_rack_dedendum", "a rack dedendum h_fP/m in [1, 1.4]", lo=1.0,
                hi=1.4, lo_open=False, hi_open=False)  # fmt: skip

    def check_geometry(self, geometry: PairGeometry, field: str) -> None:
        """Checks that need the pair: the smoothing fits in the contact zones, the levels are positive."""
        k_single, k_double, eps = self._levels(geometry)
        if self.wave == "smooth" and self.smoothing > min(eps - 1.0, 2.0 - eps):
            raise ConfigError(
                f"{field}.iso_smoothing",
                f"transitions of width {self.smoothing!r} overlap: expected at most min(eps - 1, 2 - eps) = "
                f"{min(eps - 1.0, 2.0 - eps):.4f} for the contact ratio {eps:.4f}",
            )
        if not k_double > 0:
            raise ConfigError(f"{field}.stiffness", f"ISO 6336 gives a double-pair stiffness {k_double:.4g} N/m <= 0")


# ---------------------------------------------------------------------------------- potential energy
#: Sainsot, Velex & Duverger (2004), coefficients A..F of L*, M*, P*, Q*:
#: X* = A/theta_f^2 + B h_f^2 + C h_f/theta_f + D/theta_f + E h_f + F.
