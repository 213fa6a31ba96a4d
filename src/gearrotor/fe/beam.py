"""Timoshenko beam finite elements for a shaft along z: sections and element matrices (SI).

The global matrices of a whole shaft are assembled in :mod:`gearrotor.fe.shaft`.

Degrees of freedom
------------------
Every node carries five DOF, in this order (the constants :data:`UX` ... :data:`THETA`):

==========  =====================================================  =====
``UX``      lateral displacement u_x of the shaft centre            m
``PSIX``    slope psi_x = du_x/dz (cross-section rotation in x-z)   rad
``UY``      lateral displacement u_y                                m
``PSIY``    slope psi_y = du_y/dz (cross-section rotation in y-z)   rad
``THETA``   torsion theta about +z (deviation from nominal)         rad
==========  =====================================================  =====

For a Timoshenko element psi is the rotation of the cross-section, which differs from du/dz
by the shear strain; for Euler-Bernoulli (Phi = 0) it is the slope. Both planes use the same
sign convention (psi = +du/dz), so the bending matrices of the two planes are identical.
Global DOF are node-major: DOF ``k`` of node ``i`` is ``5 i + k``
(:attr:`gearrotor.fe.shaft.ShaftMatrices.dof`).

Equations of motion
-------------------
``M q'' + Omega G q' + K q = f``, with ``G`` the (skew-symmetric) gyroscopic matrix per unit
spin speed Omega (rad/s, counter-clockwise about +z positive, as in docs/model.md §2).

Gyroscopic sign convention. The tilts of a cross-section about x and y are
theta_x = -psi_y, theta_y = psi_x, so its spin axis points along (psi_x, psi_y, 1). Its
angular momentum about the centre is H = I_p Omega (psi_x, psi_y, 1) + I_d (-psi_y', psi_x', 0),
and dH/dt = M gives, in the generalised coordinates (psi_x, psi_y),

    I_d psi_x'' + I_p Omega psi_y' = Q_psix,    I_d psi_y'' - I_p Omega psi_x' = Q_psiy,

i.e. the Lagrangian term T_g = +I_p Omega theta_x' theta_y = -I_p Omega psi_x psi_y'
(equivalently -I_p Omega theta_x theta_y'; the two differ by a total time derivative). So
``G[psix, psiy] = +I_p``, ``G[psiy, psix] = -I_p``. With this sign a forward whirl (an orbit
in the sense of the spin) stiffens: forward whirl frequencies rise with |Omega|, backward ones
fall (:mod:`gearrotor.fe.analysis`, tests/unit/test_beam.py). Note that the form
-I_p Omega theta_x' theta_y (the dot on the other factor) has the opposite sign.

Element matrices
----------------
Timoshenko beam with the interdependent (shear-locking-free) cubic interpolation, as in
Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines* (CUP 2010), section 5.4, and
Przemieniecki, *Theory of Matrix Structural Analysis* (1968): Phi = 12 E I / (kappa G A l^2).
Torsion: linear interpolation, G J / l and rho J l / 6 [[2, 1], [1, 2]].
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model.elements import Material

#: Index of each DOF within a node.
UX, PSIX, UY, PSIY, THETA = range(5)
#: DOF per node.
N_NODE_DOF = 5
#: Element DOF of the x-z bending plane, the y-z plane and torsion (of the 10 element DOF).
PLANE_X = (0, 1, 5, 6)
PLANE_Y = (2, 3, 7, 8)
TORSION = (4, 9)


# ---------------------------------------------------------------------- sections
def section_properties(diameter: float, inner_diameter: float = 0.0) -> tuple[float, float, float]:
    """Area, second moment and polar moment of a hollow circular section.

    Parameters
    ----------
    diameter : float
        Outer diameter d (m).
    inner_diameter : float
        Bore d_in (m), 0 for a solid section.

    Returns
    -------
    area : float
        A = pi (d^2 - d_in^2) / 4 (m^2).
    inertia : float
        I = pi (d^4 - d_in^4) / 64 (m^4), about a diameter.
    polar : float
        J = 2 I (m^4).
    """
    if not 0.0 <= inner_diameter < diameter:
        raise ValueError(f"expected 0 <= inner diameter < outer diameter, got {inner_diameter!r}, {diameter!r} m")
    area = math.pi * (diameter**2 - inner_diameter**2) / 4.0
    inertia = math.pi * (diameter**4 - inner_diameter**4) / 64.0
    return area, inertia, 2.0 * inertia


def poisson_ratio(material: Material) -> float:
    """nu = E / (2 G) - 1 of an isotropic material (-)."""
    return material.youngs_modulus / (2.0 * material.shear_modulus) - 1.0


def hutchinson(nu: float, diameter: float, inner_diameter: float = 0.0) -> float:
    """Hutchinson's shear coefficient of a hollow circular section (-).

    kappa = 6 (a^2 + b^2)^2 (1 + nu)^2 / [7a^4 + 34a^2b^2 + 7b^4 + nu (12a^4 + 48a^2b^2 + 12b^4)
    + nu^2 (4a^4 + 16a^2b^2 + 4b^4)], a, b the outer and inner radii
    (J. R. Hutchinson, J. Appl. Mech. 68 (2001) 87-92). Solid: 6 (1 + nu)^2 / (7 + 12 nu + 4 nu^2).

    Parameters
    ----------
    nu : float
        Poisson's ratio (-).
    diameter, inner_diameter : float
        Outer and inner diameter (m).
    """
    a2, b2 = (diameter / 2.0) ** 2, (inner_diameter / 2.0) ** 2
    a4, b4, ab = a2 * a2, b2 * b2, a2 * b2
    den = (7 * a4 + 34 * ab + 7 * b4) + nu * (12 * a4 + 48 * ab + 12 * b4) + nu**2 * (4 * a4 + 16 * ab + 4 * b4)
    return 6.0 * (a2 + b2) ** 2 * (1.0 + nu) ** 2 / den


def cowper(nu: float, diameter: float, inner_diameter: float = 0.0) -> float:
    """Cowper's shear coefficient of a hollow circular section (-).

    kappa = 6 (1 + nu)(1 + m^2)^2 / [(7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2], m = d_in / d
    (G. R. Cowper, J. Appl. Mech. 33 (1966) 335-340). Solid: 6 (1 + nu) / (7 + 6 nu).
    The parameters are those of :func:`hutchinson`.
    """
    m2 = (inner_diameter / diameter) ** 2
    return 6.0 * (1.0 + nu) * (1.0 + m2) ** 2 / ((7.0 + 6.0 * nu) * (1.0 + m2) ** 2 + (20.0 + 12.0 * nu) * m2)


@dataclass(frozen=True)
class BeamModel:
    """Which effects the beam elements include.

    Parameters
    ----------
    shear : bool
        Shear deformation (Timoshenko, Phi = 12 E I / (kappa G A l^2)); ``False`` sets Phi = 0
        (Euler-Bernoulli or Rayleigh).
    rotary_inertia : bool
        Rotary inertia of the cross-sections, and with it their gyroscopic matrix (both come
        from the same kinetic energy of the cross-section rotation); ``False`` leaves only the
        translational mass and no shaft gyroscopics (disks keep theirs).
    shear_coefficient : callable or float
        kappa (-): a function (nu, d, d_in) -> kappa such as :func:`hutchinson` (the default)
        or :func:`cowper`, or one number for every element.
    """

    shear: bool = True
    rotary_inertia: bool = True
    shear_coefficient: Callable[[float, float, float], float] | float = hutchinson

    def kappa(self, material: Material, diameter: float, inner_diameter: float) -> float:
        """The shear coefficient of a section (-)."""
        k = self.shear_coefficient
        return float(k) if isinstance(k, (int, float)) else float(k(poisson_ratio(material), diameter, inner_diameter))

    def phi(self, length: float, diameter: float, inner_diameter: float, material: Material) -> float:
        """Shear factor Phi = 12 E I / (kappa G A l^2) of an element (-); 0 without shear."""
        if not self.shear:
            return 0.0
        area, inertia, _ = section_properties(diameter, inner_diameter)
        kappa = self.kappa(material, diameter, inner_diameter)
        return 12.0 * material.youngs_modulus * inertia / (kappa * material.shear_modulus * area * length**2)


#: Shear and rotary inertia (Hutchinson's kappa).
TIMOSHENKO = BeamModel()
#: Rotary inertia without shear.
RAYLEIGH = BeamModel(shear=False)
#: Neither shear nor rotary inertia (nor shaft gyroscopics).
EULER_BERNOULLI = BeamModel(shear=False, rotary_inertia=False)

#: The shear coefficients by name (``Shaft.shear_coefficient``).
SHEAR_COEFFICIENTS = {"hutchinson": hutchinson, "cowper": cowper}
#: The effects of each ``Shaft.beam_theory``: (shear, rotary inertia).
THEORY_EFFECTS = {"timoshenko": (True, True), "rayleigh": (False, True), "shear-beam": (True, False),
                  "euler-bernoulli": (False, False)}  # fmt: skip


def beam_model(shaft) -> BeamModel:
    """The :class:`BeamModel` of a shaft: its ``beam_theory`` with its ``shear_coefficient``.

    Parameters
    ----------
    shaft : gearrotor.Shaft
        ``beam_theory`` one of :data:`THEORY_EFFECTS`; ``shear_coefficient`` ``"hutchinson"``
        (:func:`hutchinson`, the default), ``"cowper"`` (:func:`cowper`, ROSS's default) or a
        number kappa > 0 (-) for every element.

    Returns
    -------
    BeamModel
    """
    shear, rotary = THEORY_EFFECTS[shaft.beam_theory]
    k = getattr(shaft, "shear_coefficient", "hutchinson")
    kappa = SHEAR_COEFFICIENTS[k] if isinstance(k, str) else float(k)
    return BeamModel(shear=shear, rotary_inertia=rotary, shear_coefficient=kappa)



# ---------------------------------------------------------------------- one plane (w, psi at two nodes)
def bending_stiffness(ei: float, length: float, phi: float = 0.0) -> np.ndarray:
    """4x4 bending stiffness of one plane, DOF (w1, psi1, w2, psi2) (N/m, N, N m).

    EI / ((1 + Phi) l^3) [[12, 6l, -12, 6l], [6l, (4+Phi) l^2, -6l, (2-Phi) l^2], ...].

    Parameters
    ----------
    ei : float
        Bending stiffness E I (N m^2).
    length : float
        Element length l (m).
    phi : float
        Shear factor Phi (-), 0 for Euler-Bernoulli.
    """
    l = length
    return (ei / ((1.0 + phi) * l**3)) * np.array(
        [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, (4.0 + phi) * l * l, -6.0 * l, (2.0 - phi) * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, (2.0 - phi) * l * l, -6.0 * l, (4.0 + phi) * l * l],
        ]
    )


def translational_mass(rho_a: float, length: float, phi: float = 0.0) -> np.ndarray:
    """4x4 consistent translational mass of one plane, DOF (w1, psi1, w2, psi2) (kg, kg m, kg m^2).

    rho A l / (1 + Phi)^2 times the Timoshenko coefficients m1 ... m6 (Friswell et al. 2010,
    eq. 5.113); Phi = 0 gives rho A l / 420 [[156, 22l, 54, -13l], ...].

    Parameters
    ----------
    rho_a : float
        Mass per unit length rho A (kg/m).
    length : float
        Element length l (m).
    phi : float
        Shear factor Phi (-).
    """
    l, p = length, phi
    m1 = 13 / 35 + 7 * p / 10 + p * p / 3
    m2 = 11 / 210 + 11 * p / 120 + p * p / 24
    m3 = 9 / 70 + 3 * p / 10 + p * p / 6
    m4 = 13 / 420 + 3 * p / 40 + p * p / 24
    m5 = 1 / 105 + p / 60 + p * p / 120
    m6 = 1 / 140 + p / 60 + p * p / 120
    return (rho_a * l / (1.0 + p) ** 2) * np.array(
        [
            [m1, m2 * l, m3, -m4 * l],
            [m2 * l, m5 * l * l, m4 * l, -m6 * l * l],
            [m3, m4 * l, m1, -m2 * l],
            [-m4 * l, -m6 * l * l, -m2 * l, m5 * l * l],
        ]
    )


def rotary_mass(rho_i: float, length: float, phi: float = 0.0) -> np.ndarray:
    """4x4 consistent rotary inertia of one plane, DOF (w1, psi1, w2, psi2).

    rho I / (l (1 + Phi)^2) times the coefficients m7 ... m10 (Friswell et al. 2010, eq. 5.113),
    i.e. rho I times the integral of N_psi^T N_psi over the element; Phi = 0 gives
    rho I / (30 l) [[36, 3l, -36, 3l], [3l, 4l^2, -3l, -l^2], ...].

    Parameters
    ----------
    rho_i : float
        Diametral inertia per unit length rho I (kg m).
    length : float
        Element length l (m).
    phi : float
        Shear factor Phi (-).
    """
    l, p = length, phi
    m7 = 6 / 5
    m8 = 1 / 10 - p / 2
    m9 = 2 / 15 + p / 6 + p * p / 3
    m10 = 1 / 30 + p / 6 - p * p / 6
    return (rho_i / (l * (1.0 + p) ** 2)) * np.array(
        [
            [m7, m8 * l, -m7, m8 * l],
            [m8 * l, m9 * l * l, -m8 * l, -m10 * l * l],
            [-m7, -m8 * l, m7, -m8 * l],
            [m8 * l, -m10 * l * l, -m8 * l, m9 * l * l],
        ]
    )


# ---------------------------------------------------------------------- the 10-DOF element
def _element_data(length, diameter, inner_diameter, material, model):
    area, inertia, polar = section_properties(diameter, inner_diameter)
    phi = model.phi(length, diameter, inner_diameter, material)
    return area, inertia, polar, phi


def _place(out: np.ndarray, block: np.ndarray, rows, cols) -> None:
    out[np.ix_(rows, cols)] += block


def element_stiffness(
    length: float, diameter: float, inner_diameter: float, material: Material, model: BeamModel = TIMOSHENKO
) -> np.ndarray:
    """10x10 stiffness of a shaft element: bending in both planes and torsion G J / l.

    Parameters
    ----------
    length : float
        Element length (m).
    diameter, inner_diameter : float
        Outer diameter and bore (m).
    material : Material
        E (Pa), G (Pa), density (kg/m^3).
    model : BeamModel
        Shear on or off.

    Returns
    -------
    (10, 10) ndarray
        DOF (ux, psix, uy, psiy, theta) of node 1, then of node 2 (SI).
    """
    _, inertia, polar, phi = _element_data(length, diameter, inner_diameter, material, model)
    k = np.zeros((10, 10))
    kb = bending_stiffness(material.youngs_modulus * inertia, length, phi)
    _place(k, kb, PLANE_X, PLANE_X)
    _place(k, kb, PLANE_Y, PLANE_Y)
    kt = material.shear_modulus * polar / length
    _place(k, kt * np.array([[1.0, -1.0], [-1.0, 1.0]]), TORSION, TORSION)
    return k


def element_mass(
    length: float, diameter: float, inner_diameter: float, material: Material, model: BeamModel = TIMOSHENKO
) -> np.ndarray:
    """10x10 consistent mass of a shaft element: translational + rotary (if on) + torsion.

    Torsion: rho J l / 6 [[2, 1], [1, 2]]. Parameters and DOF as :func:`element_stiffness`.
    """
    area, inertia, polar, phi = _element_data(length, diameter, inner_diameter, material, model)
    rho = material.density
    mb = translational_mass(rho * area, length, phi)
    if model.rotary_inertia:
        mb = mb + rotary_mass(rho * inertia, length, phi)
    m = np.zeros((10, 10))
    _place(m, mb, PLANE_X, PLANE_X)
    _place(m, mb, PLANE_Y, PLANE_Y)
    _place(m, rho * polar * length / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]]), TORSION, TORSION)
    return m


def element_gyroscopic(
    length: float,
    diameter: float,
    inner_diameter: float,
    material: Material,
    model: BeamModel = TIMOSHENKO,
    speed: float = 1.0,
) -> np.ndarray:
    """10x10 gyroscopic matrix Omega G_e of a shaft element at spin speed ``speed``.

    With the polar inertia per unit length rho J = 2 rho I and R the integral of
    N_psi^T N_psi (so that rho I R is :func:`rotary_mass`), G_e couples the planes:
    ``Omega 2 rho I R`` in the (x-plane rows, y-plane columns) block and its negative in the
    (y, x) block; skew-symmetric. Sign convention: see the module docstring (forward whirl
    stiffens). Zero when the model has no rotary inertia.

    Parameters
    ----------
    speed : float
        Spin speed Omega (rad/s, CCW about +z positive); 1 gives G per unit speed (kg m^2).
    Other parameters as :func:`element_stiffness`.
    """
    g = np.zeros((10, 10))
    if not model.rotary_inertia:
        return g
    _, inertia, _, phi = _element_data(length, diameter, inner_diameter, material, model)
    block = speed * rotary_mass(2.0 * material.density * inertia, length, phi)
    _place(g, block, PLANE_X, PLANE_Y)
    _place(g, -block, PLANE_Y, PLANE_X)
    return g


__all__ = [
    "EULER_BERNOULLI",
    "N_NODE_DOF",
    "PLANE_X",
    "PLANE_Y",
    "PSIX",
    "PSIY",
    "RAYLEIGH",
    "THETA",
    "TIMOSHENKO",
    "TORSION",
    "UX",
    "UY",
    "BeamModel",
    "SHEAR_COEFFICIENTS",
    "THEORY_EFFECTS",
    "beam_model",
    "bending_stiffness",
    "cowper",
    "element_gyroscopic",
    "element_mass",
    "element_stiffness",
    "hutchinson",
    "poisson_ratio",
    "rotary_mass",
    "section_properties",
    "translational_mass",
]  # fmt: skip
