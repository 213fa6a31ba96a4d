"""The base of the mesh stiffness models: the pair geometry, the sampled curve, the model interface.

The mesh position s in [0, 1) is the roll along the line of action in base pitches, from the
point where a new tooth pair comes into contact: with contact ratio eps, two pairs are in
contact for s < eps - 1 and one pair for s >= eps - 1 (docs/model.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ...errors import ConfigError
from ..layout import TABLE_POINTS

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

#: Names of the models, as written in a configuration (``[[mesh]] stiffness = ...``).
STIFFNESS_MODELS = ("rectangular", "fourier", "table", "iso6336", "potential-energy")
# TABLE_POINTS, the points of the periodic table of k(s) that the compiled kernel interpolates,
# is defined in gearrotor.mesh.layout (importable without NumPy) and re-exported here.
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
        from ...plot.stiffness import stiffness_curve as plot_curve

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
