"""Mesh stiffness models: the stiffness k(s) of a spur pair over one mesh cycle (SI units).

The mesh position s in [0, 1) is the roll along the line of action in base pitches, from the
point where a new tooth pair comes into contact (MODEL.md section 5): with contact ratio eps,
two pairs are in contact for s < eps - 1 (the pair that has just entered, at roll s, and the
leading pair, at roll s + 1) and one pair for s >= eps - 1.

Models (each a frozen dataclass with ``curve(geometry)``):

- :class:`Rectangular` -- the paper's two values, k_double for s < eps - 1, else k_single;
- :class:`Fourier` -- k(s) = k0 + sum_n a_n cos(2 pi n s) + b_n sin(2 pi n s);
- :class:`Table` -- given points (s_i, k_i), periodic linear interpolation;
- :class:`ISO6336` -- ISO 6336-1:2006 method B single stiffness c' and mesh stiffness
  c_gamma_alpha, as a rectangular or a smoothed wave with the same levels and mean;
- :class:`PotentialEnergy` -- the potential-energy method (Yang & Lin 1987, Tian 2004, Chen &
  Shao 2011) with the fillet-foundation compliance of Sainsot, Velex & Duverger (2004).

``stiffness_curve(model, geometry)`` returns the sampled curve (s, k); ``model.curve(geometry)``
returns a :class:`StiffnessCurve` with ``mean()``, ``to_dataframe()`` and ``plot()``.
:class:`PairGeometry` describes the gear pair; :meth:`gearrotor.System.mesh_stiffness`
builds it from a system.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..errors import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

#: Names of the models, as written in a configuration (``[[mesh]] stiffness = ...``).
STIFFNESS_MODELS = ("rectangular", "fourier", "table", "iso6336", "potential-energy")
#: Points of the periodic table of k(s) that the compiled kernel interpolates.
TABLE_POINTS = 512
#: ISO 6336-1 waves.
ISO_WAVES = ("rectangular", "smooth")


def _inv(x):
    return np.tan(x) - x


# ---------------------------------------------------------------------------------- geometry
@dataclass(frozen=True)
class PairGeometry:
    """A spur gear pair as the stiffness models see it (SI units).

    Parameters
    ----------
    teeth_a, teeth_b : int
        Numbers of teeth of the driving gear a (the pinion of the paper) and of gear b.
    module : float
        Module m (m).
    pressure_angle : float
        Standard pressure angle alpha0 (rad).
    face_width : float
        Face width B (m), the smaller of the two gears' widths.
    youngs_modulus_a, youngs_modulus_b : float
        Young's modulus of each gear (Pa).
    contact_ratio : float or None
        A contact ratio imposed by the user; ``None`` (the default) computes it from the
        geometry. Used by the rectangular waves (:class:`Rectangular`, :class:`ISO6336`).
    shaft_diameter_a, shaft_diameter_b : float or None
        Diameter of the shaft each gear sits on (m): the default bore of
        :class:`PotentialEnergy`.
    """

    teeth_a: int
    teeth_b: int
    module: float
    pressure_angle: float
    face_width: float
    youngs_modulus_a: float = 2.06e11
    youngs_modulus_b: float = 2.06e11
    contact_ratio: float | None = None
    shaft_diameter_a: float | None = None
    shaft_diameter_b: float | None = None

    def layout(self, profile_shift_a: float = 0.0, profile_shift_b: float = 0.0) -> "PairLayout":
        """The working geometry with profile shifts x_a, x_b (-): radii, path of contact."""
        return _layout(self, float(profile_shift_a), float(profile_shift_b))


@dataclass(frozen=True)
class PairLayout:
    """Working geometry of a profile-shifted spur pair (standard basic rack: addendum m,
    dedendum 1.25 m; tips not shortened).

    Attributes
    ----------
    base_radius, tip_radius, root_radius : tuple of float
        Radii of gears a and b (m).
    half_angle_base : tuple of float
        Half of the angle the tooth spans on its base circle, pi/(2z) + inv alpha0 +
        2 x tan(alpha0)/z (rad).
    working_pressure_angle : float
        alpha_w, inv alpha_w = inv alpha0 + 2 tan(alpha0) (x_a + x_b)/(z_a + z_b) (rad).
    center_distance : float
        a_w = (r_ba + r_bb)/cos(alpha_w) (m).
    base_pitch : float
        p_b = pi m cos(alpha0) (m).
    contact_ratio : float
        Transverse contact ratio of this geometry (-).
    roll_start : float
        Roll length on gear a's side of the line of action, from its tangency point to the
        start of contact (m); contact at pair roll u (base pitches) lies at roll_start + u p_b.
    """

    base_radius: tuple[float, float]
    tip_radius: tuple[float, float]
    root_radius: tuple[float, float]
    half_angle_base: tuple[float, float]
    working_pressure_angle: float
    center_distance: float
    base_pitch: float
    contact_ratio: float
    roll_start: float


def _layout(g: PairGeometry, xa: float, xb: float) -> PairLayout:
    a0, m = g.pressure_angle, g.module
    z = (g.teeth_a, g.teeth_b)
    x = (xa, xb)
    r = tuple(m * zi / 2.0 for zi in z)
    rb = tuple(ri * math.cos(a0) for ri in r)
    rt = tuple(ri + m * (1.0 + xi) for ri, xi in zip(r, x))
    rf = tuple(ri - m * (1.25 - xi) for ri, xi in zip(r, x))
    inv0 = math.tan(a0) - a0
    half = tuple(math.pi / (2 * zi) + inv0 + 2 * xi * math.tan(a0) / zi for zi, xi in zip(z, x))
    target = inv0 + 2 * math.tan(a0) * (xa + xb) / (z[0] + z[1])
    aw = a0
    for _ in range(50):  # Newton on inv(aw) = target, d inv / d a = tan^2 a
        step = (math.tan(aw) - aw - target) / math.tan(aw) ** 2
        aw -= step
        if abs(step) < 1e-15:
            break
    cd = (rb[0] + rb[1]) / math.cos(aw)
    pb = math.pi * m * math.cos(a0)
    line = cd * math.sin(aw)
    ra_tip = math.sqrt(rt[0] ** 2 - rb[0] ** 2)
    rb_tip = math.sqrt(rt[1] ** 2 - rb[1] ** 2)
    eps = (ra_tip + rb_tip - line) / pb
    return PairLayout(rb, rt, rf, half, aw, cd, pb, eps, line - rb_tip)


def _contact_ratio(model_eps: float | None, g: PairGeometry, xa: float = 0.0, xb: float = 0.0) -> float:
    return float(model_eps) if model_eps is not None else g.layout(xa, xb).contact_ratio


# ---------------------------------------------------------------------------------- curves
@dataclass(frozen=True, eq=False)
class StiffnessCurve:
    """The mesh stiffness sampled over one mesh cycle.

    Attributes
    ----------
    s : (n,) array
        Mesh positions j/n, j = 0..n-1 (-).
    k : (n,) array
        Mesh stiffness k(s) (N/m).
    model : StiffnessModel
        The model that made it.
    contact_ratio : float or None
        Contact ratio of the wave (``None`` for models that do not have one).
    pairs : (2, n) array or None
        Stiffness of the two tooth pairs (N/m) where the model resolves them: the pair that
        entered at s = 0 (roll s) and the leading pair (roll s + 1, zero in single contact).
    """

    s: np.ndarray
    k: np.ndarray
    model: "StiffnessModel"
    contact_ratio: float | None = None
    pairs: np.ndarray | None = None

    def mean(self) -> float:
        """Mean stiffness over the cycle (N/m), of the periodic linear interpolant of the samples."""
        return float(np.mean(self.k))

    def min(self) -> float:
        """Smallest sampled stiffness (N/m)."""
        return float(np.min(self.k))

    def max(self) -> float:
        """Largest sampled stiffness (N/m)."""
        return float(np.max(self.k))

    def __call__(self, s) -> np.ndarray:
        """k at mesh positions ``s`` (any real numbers; taken modulo 1), periodic linear interpolation (N/m)."""
        s = np.asarray(s, dtype=float)
        n = self.k.shape[0]
        x = (s - np.floor(s)) * n
        j = np.minimum(x.astype(np.int64), n - 1)
        fr = x - j
        return self.k[j] + fr * (self.k[(j + 1) % n] - self.k[j])

    def damping(self, damping_ratio: float, equivalent_mass: float) -> np.ndarray:
        """Mesh damping c(s) = 2 xi sqrt(k(s) m_e) at the samples (N s/m); m_e in kg."""
        return 2.0 * damping_ratio * np.sqrt(self.k * equivalent_mass)

    def to_dataframe(self) -> "pd.DataFrame":
        """Columns ``s`` (-), ``k_single_pair`` and ``k_second_pair`` (N/m, where resolved), ``k_mesh`` (N/m)."""
        import pandas as pd

        cols = {"s": self.s}
        if self.pairs is not None:
            cols["k_single_pair"] = self.pairs[0]
            cols["k_second_pair"] = self.pairs[1]
        cols["k_mesh"] = self.k
        return pd.DataFrame(cols)

    def plot(self, ax=None, **kw):
        """Plot k(s) (see :func:`gearrotor.plot.stiffness.stiffness_curve`); returns the axes."""
        from ..plot.stiffness import stiffness_curve as plot_curve

        return plot_curve(self, ax=ax, **kw)


def _grid(n: int) -> np.ndarray:
    if not isinstance(n, (int, np.integer)) or n < 4:
        raise ValueError(f"the number of samples must be an integer >= 4, got {n!r}")
    return np.arange(n) / n


def _read_only(*arrays):
    for a in arrays:
        if a is not None:
            a.setflags(write=False)
    return arrays


def _rect_wave(s, eps, k_single, k_double, width=0.0):
    """Rectangular wave (k_double on [0, eps - 1)) with raised-cosine transitions of ``width``."""
    k = np.where(s < eps - 1.0, k_double, k_single).astype(float)
    if width > 0.0:
        for centre, before, after in ((0.0, k_single, k_double), (eps - 1.0, k_double, k_single)):
            d = (s - centre + 0.5) % 1.0 - 0.5  # signed periodic distance to the switch
            on = np.abs(d) < width / 2
            k[on] = before + (after - before) * 0.5 * (1.0 - np.cos(np.pi * (d[on] + width / 2) / width))
    return k


# ---------------------------------------------------------------------------------- models
class StiffnessModel:
    """Base of the stiffness models: ``curve(geometry, n)`` samples k(s) over one mesh cycle."""

    #: The model's name in a configuration.
    name: ClassVar[str] = ""

    def curve(self, geometry: PairGeometry, n: int = TABLE_POINTS) -> StiffnessCurve:  # pragma: no cover
        """k(s) at s = j/n (N/m)."""
        raise NotImplementedError

    def rectangular_levels(self, geometry: PairGeometry) -> tuple[float, float, float] | None:
        """(k_single, k_double, contact ratio) if the model is a rectangular wave, else ``None``.

        A rectangular wave is integrated with its jumps located exactly (the kernel's two
        values); any other curve goes to the kernel as a table of :data:`TABLE_POINTS` points.
        """
        return None

    def check(self, field: str) -> None:
        """Raise :class:`~gearrotor.errors.ConfigError` naming ``field``.key for a bad parameter."""


def _number(v, field, what, lo=None, hi=None, lo_open=True, hi_open=True):
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not math.isfinite(v):
        raise ConfigError(field, f"must be {what} (a finite number), got {v!r}")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise ConfigError(field, f"must be {what}, got {v!r}")
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise ConfigError(field, f"must be {what}, got {v!r}")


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
SAINSOT = {
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}
_GL_X, _GL_W = np.polynomial.legendre.leggauss(32)  # converged to 1e-9 for these integrands


def _sainsot(key: str, h_f: float, theta_f: float) -> float:
    a, b, c, d, e, f = SAINSOT[key]
    return a / theta_f**2 + b * h_f**2 + c * h_f / theta_f + d / theta_f + e * h_f + f


def tooth_compliance(teeth: int, module: float, pressure_angle: float, profile_shift: float, face_width: float,
                     youngs_modulus: float, poisson_ratio: float, bore_diameter: float, roll,
                     plane_strain: bool = True) -> dict[str, np.ndarray]:  # fmt: skip
    """Compliances (m/N) of one tooth and its foundation loaded at roll lengths ``roll`` (m).

    The tooth is a non-uniform cantilever: from the root circle to the base circle a
    parallel-sided part of half thickness r_b sin(alpha2) when the root circle lies inside the
    base circle (z <= 41 for standard teeth), then the involute (integrated in Tian's variable
    alpha from -alpha1 to alpha2, or from the root circle when it lies outside the base
    circle). The force along the line of action makes the angle alpha1 = tan(alpha_r) - alpha2
    with the normal to the tooth centre line, alpha_r the pressure angle at the contact radius.

    Parameters
    ----------
    teeth : int
        Number of teeth z.
    module, face_width : float
        Module and face width (m).
    pressure_angle : float
        alpha0 (rad).
    profile_shift : float
        Profile shift coefficient x (-).
    youngs_modulus : float
        E (Pa).
    poisson_ratio : float
        nu (-).
    bore_diameter : float
        Diameter of the gear bore (m), the inner edge of the gear body in the fillet-foundation
        term (Sainsot: h_f = r_f / r_int).
    roll : array_like
        Roll length of the contact point from the tangency point of the line of action on this
        gear's base circle (m); the contact radius is sqrt(r_b^2 + roll^2).
    plane_strain : bool
        E/(1 - nu^2) in bending, compression and the foundation (wide face), else E (plane
        stress, Tian's and Chen & Shao's form). Shear uses G = E / (2 (1 + nu)) either way.

    Returns
    -------
    dict
        ``bending``, ``shear``, ``axial``, ``fillet`` (m/N), one value per roll length.
    """
    roll = np.atleast_1d(np.asarray(roll, dtype=float))
    a0, m, z, x, L = pressure_angle, module, teeth, profile_shift, face_width
    nu = poisson_ratio
    E = youngs_modulus / (1.0 - nu * nu) if plane_strain else youngs_modulus
    G = youngs_modulus / (2.0 * (1.0 + nu))
    rb = m * z / 2.0 * math.cos(a0)
    rf = m * z / 2.0 - m * (1.25 - x)
    a2 = math.pi / (2 * z) + (math.tan(a0) - a0) + 2 * x * math.tan(a0) / z
    a1 = roll / rb - a2
    if rf < rb:  # the involute starts at the base circle; below it, a parallel-sided root
        a_low = a2
    else:
        a_low = a2 - math.sqrt((rf / rb) ** 2 - 1.0)
    lo = -a1[:, None]
    half = 0.5 * (a_low - lo)
    al = half * _GL_X[None, :] + 0.5 * (a_low + lo)
    w = half * _GL_W[None, :]
    ca1 = np.cos(a1)[:, None]
    sa1 = np.sin(a1)[:, None]
    h = np.sin(al) + (a2 - al) * np.cos(al)  # half thickness / r_b
    jac = (a2 - al) * np.cos(al)  # dy / (r_b d alpha)
    arm = 1.0 + ca1 * ((a2 - al) * np.sin(al) - np.cos(al))  # bending arm / r_b
    bending = np.sum(w * 3.0 * arm**2 * jac / (2.0 * E * L * h**3), axis=1)
    shear = np.sum(w * 1.2 * ca1**2 * jac / (2.0 * G * L * h), axis=1)
    axial = np.sum(w * sa1**2 * jac / (2.0 * E * L * h), axis=1)
    ca, sa = np.cos(a1), np.sin(a1)
    if rf < rb:
        h1 = rb * math.sin(a2)
        theta_f = math.asin(h1 / rf)
        d1 = rb * math.cos(a2) - rf * math.cos(theta_f)
        y_c = rb * (ca + (a1 + a2) * sa)
        h_c = rb * ((a1 + a2) * ca - sa)
        p = (y_c - rb * math.cos(a2)) * ca - h_c * sa  # bending arm at the base circle
        inertia = 2.0 * h1**3 * L / 3.0
        area = 2.0 * h1 * L
        bending = bending + (p * p * d1 + p * ca * d1**2 + ca * ca * d1**3 / 3.0) / (E * inertia)
        shear = shear + 1.2 * ca**2 * d1 / (G * area)
        axial = axial + sa**2 * d1 / (E * area)
    else:
        alpha_f = math.acos(rb / rf)
        theta_f = a2 - (math.tan(alpha_f) - alpha_f)
    r_int = bore_diameter / 2.0
    h_f = rf / r_int
    u_f = rb / ca - rf  # from the root circle to where the line of action crosses the centre line
    s_f = 2.0 * rf * theta_f
    lf, mf, pf, qf = (_sainsot(k, h_f, theta_f) for k in "LMPQ")
    fillet = ca**2 / (E * L) * (lf * (u_f / s_f) ** 2 + mf * (u_f / s_f) + pf * (1.0 + qf * np.tan(a1) ** 2))
    return {"bending": bending, "shear": shear, "axial": axial, "fillet": fillet}


def hertz_stiffness(youngs_modulus: float, poisson_ratio: float, face_width: float) -> float:
    """Hertzian contact stiffness k_h = pi E L / (4 (1 - nu^2)) (Yang & Lin 1987), N/m."""
    return math.pi * youngs_modulus * face_width / (4.0 * (1.0 - poisson_ratio**2))


@dataclass(frozen=True)
class PotentialEnergy(StiffnessModel):
    """The potential-energy method: one tooth pair's stiffness along the path of contact,
    and the mesh stiffness as the sum over the pairs in contact.

    1/k_pair = 1/k_h + sum over both gears of 1/k_b + 1/k_s + 1/k_a + 1/k_f: bending, shear
    and axial compression of the tooth as a cantilever (:func:`tooth_compliance`), Hertz
    (:func:`hertz_stiffness`, with the harmonic mean of the two moduli) and the fillet
    foundation of Sainsot et al. (2004). Computed once per pair and model (cached).

    Parameters
    ----------
    bore_diameter_a, bore_diameter_b : float or None
        Bore diameter of each gear (m); ``None``: the diameter of its shaft
        (:attr:`PairGeometry.shaft_diameter_a`), a gear body clamped on the shaft.
    poisson_ratio : float
        nu (-).
    profile_shift_a, profile_shift_b : float
        Profile shift coefficients (-): thicker or thinner teeth, other tip and root circles,
        the working pressure angle and centre distance of the shifted pair (which the mesh
        kinematics, at the nominal centre distance, do not follow).
    plane_strain : bool
        Wide face (plane strain, E/(1 - nu^2)), the default; ``False`` for plane stress (E).
    """

    bore_diameter_a: float | None = None
    bore_diameter_b: float | None = None
    poisson_ratio: float = 0.3
    profile_shift_a: float = 0.0
    profile_shift_b: float = 0.0
    plane_strain: bool = True
    name: ClassVar[str] = "potential-energy"

    def bores(self, geometry: PairGeometry, field: str = "") -> tuple[float, float]:
        """Bore diameters of gears a and b (m); ``field`` prefixes the name in errors."""
        out = []
        for key, given, shaft in (("bore_diameter_a", self.bore_diameter_a, geometry.shaft_diameter_a),
                                  ("bore_diameter_b", self.bore_diameter_b, geometry.shaft_diameter_b)):  # fmt: skip
            value = given if given is not None else shaft
            if value is None:
                raise ConfigError(f"{field}.{key}" if field else key,
                                  "is needed: give the bore diameter (no shaft diameter to take it from)")  # fmt: skip
            out.append(float(value))
        return out[0], out[1]

    def pair_stiffness(self, geometry: PairGeometry, roll) -> np.ndarray:
        """Stiffness of one tooth pair (N/m) at pair rolls ``roll`` in [0, eps] (base pitches from
        the start of its contact)."""
        return self.pair_components(geometry, roll)["k_pair"]

    def pair_components(self, geometry: PairGeometry, roll) -> dict[str, np.ndarray]:
        """Compliances (m/N) of each part, ``<part>_a`` / ``<part>_b`` and ``hertz``, and ``k_pair`` (N/m)."""
        lay = geometry.layout(self.profile_shift_a, self.profile_shift_b)
        u = np.atleast_1d(np.asarray(roll, dtype=float))
        rho_a = lay.roll_start + u * lay.base_pitch
        rho_b = lay.center_distance * math.sin(lay.working_pressure_angle) - rho_a
        bore_a, bore_b = self.bores(geometry)
        g = geometry
        out = {}
        sides = (("a", g.teeth_a, self.profile_shift_a, g.youngs_modulus_a, bore_a, rho_a),
                 ("b", g.teeth_b, self.profile_shift_b, g.youngs_modulus_b, bore_b, rho_b))  # fmt: skip
        for side, z, x, E, bore, rho in sides:
            parts = tooth_compliance(z, g.module, g.pressure_angle, x, g.face_width, E, self.poisson_ratio, bore, rho,
                                     self.plane_strain)  # fmt: skip
            for key, val in parts.items():
                out[f"{key}_{side}"] = val
        e_pair = 2.0 / (1.0 / g.youngs_modulus_a + 1.0 / g.youngs_modulus_b)
        out["hertz"] = np.full_like(u, 1.0 / hertz_stiffness(e_pair, self.poisson_ratio, g.face_width))
        out["k_pair"] = 1.0 / sum(out.values())
        return out

    def curve(self, geometry, n=TABLE_POINTS):
        return _pe_curve(self, geometry, int(n))

    def check(self, field):
        for key in ("bore_diameter_a", "bore_diameter_b"):
            v = getattr(self, key)
            if v is not None:
                _number(v, f"{field}.{key}", "a positive diameter in m", lo=0.0)
        _number(self.poisson_ratio, f"{field}.poisson_ratio", "a Poisson ratio in (0, 0.5)", lo=0.0, hi=0.5)
        for key in ("profile_shift_a", "profile_shift_b"):
            _number(getattr(self, key), f"{field}.{key}", "a profile shift coefficient in (-1, 2)", lo=-1.0, hi=2.0)
        if not isinstance(self.plane_strain, bool):
            raise ConfigError(f"{field}.plane_strain", f"expected true or false, got {self.plane_strain!r}")

    def check_geometry(self, geometry: PairGeometry, field: str) -> None:
        """Checks that need the pair: a contact ratio in (1, 2), contact above both base
        circles, tips with positive thickness, bores inside the root circles."""
        lay = geometry.layout(self.profile_shift_a, self.profile_shift_b)
        if not 1.0 < lay.contact_ratio < 2.0:
            raise ConfigError(
                f"{field}.stiffness",
                f"the contact ratio of the pair is {lay.contact_ratio:.4f}: the potential-energy model expects one "
                "in (1, 2), one or two tooth pairs in contact",
            )
        line = lay.center_distance * math.sin(lay.working_pressure_angle)
        end_b = line - (lay.roll_start + lay.contact_ratio * lay.base_pitch)
        for side, start in (("a", lay.roll_start), ("b", end_b)):
            if not start > 0:
                raise ConfigError(
                    f"{field}.profile_shift_{side}",
                    f"contact reaches below the base circle of gear {side} (interference): expected profile shifts "
                    "that keep the path of contact between the two tangency points",
                )
        for i, side in enumerate("ab"):
            z = (geometry.teeth_a, geometry.teeth_b)[i]
            rt, rb = lay.tip_radius[i], lay.base_radius[i]
            tip_half = lay.half_angle_base[i] - (math.tan(math.acos(rb / rt)) - math.acos(rb / rt))
            if not tip_half > 0:
                raise ConfigError(f"{field}.profile_shift_{side}", f"the teeth of gear {side} (z = {z}) are pointed: "
                                  "expected a smaller profile shift")  # fmt: skip
        bores = self.bores(geometry, field)
        for i, side in enumerate("ab"):
            if not 0 < bores[i] < 2 * lay.root_radius[i]:
                key = f"bore_diameter_{side}"
                src = "" if getattr(self, key) is not None else " (the shaft diameter, by default)"
                raise ConfigError(
                    f"{field}.{key}",
                    f"bore {bores[i]!r} m{src} must lie inside the root circle of gear {side} "
                    f"(diameter {2 * lay.root_radius[i]:.6g} m)",
                )


@functools.lru_cache(maxsize=64)
def _pe_curve(model: PotentialEnergy, geometry: PairGeometry, n: int) -> StiffnessCurve:
    eps = geometry.layout(model.profile_shift_a, model.profile_shift_b).contact_ratio
    s = _grid(n)
    k1 = model.pair_stiffness(geometry, s)
    lead = s + 1.0 < eps
    k2 = np.zeros(n)
    k2[lead] = model.pair_stiffness(geometry, s[lead] + 1.0)
    pairs = np.vstack([k1, k2])
    s, k, pairs = _read_only(s, k1 + k2, pairs)
    return StiffnessCurve(s, k, model, eps, pairs)


def stiffness_curve(model: StiffnessModel, geometry: PairGeometry | None = None,
                    n: int = TABLE_POINTS) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The mesh stiffness of ``model`` over one cycle: (s, k), s = j/n (-), k (N/m)."""
    c = model.curve(geometry, n)
    return c.s, c.k


__all__ = [
    "STIFFNESS_MODELS", "TABLE_POINTS", "ISO_WAVES", "PairGeometry", "PairLayout", "StiffnessCurve", "StiffnessModel",
    "Rectangular", "Fourier", "Table", "ISO6336", "ISOStiffness", "PotentialEnergy", "iso_blank_factor",
    "tooth_compliance", "hertz_stiffness", "stiffness_curve",
]  # fmt: skip
