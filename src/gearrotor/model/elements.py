"""The parts of a geared rotor system as plain, validated data (SI units).

Shafts, gears, disks, bearings and meshes are here; the drive and its loads
(:mod:`gearrotor.model.drive`) and the bows and eccentricities
(:mod:`gearrotor.model.imperfections`) have modules of their own and are importable from here
too.

Nodes are numbered globally from 1: the nodes of the first shaft first, then those of the
second shaft, and so on (the paper's numbering: 1-10 pinion shaft, 11-20 gear shaft).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..mesh import geometry
from .drive import DRIVE_LAWS, Drive, Load, rpm  # noqa: F401  (re-exported: parts of a system)
from .imperfections import BOW_FORMULATIONS, BOW_SHAPES, Bow, Eccentricity  # noqa: F401  (re-exported)
from .rolling import RollingBearing

if TYPE_CHECKING:  # pragma: no cover - the stiffness models (NumPy) are imported where a mesh uses them
    from ..mesh.faults import ToothFault
    from ..mesh.stiffness import StiffnessModel


@dataclass(frozen=True)
class Material:
    """An isotropic shaft material.

    Parameters
    ----------
    youngs_modulus : float
        E (Pa).
    shear_modulus : float
        G (Pa).
    density : float
        Mass density (kg/m^3).
    """

    youngs_modulus: float = 2.06e11
    shear_modulus: float = 7.92e10
    density: float = 7850.0


#: Shaft models, beam theories of the ``fe`` model and its damping choices.
SHAFT_MODELS = ("chain", "fe")
BEAM_THEORIES = ("timoshenko", "rayleigh", "shear-beam", "euler-bernoulli")
FE_DAMPING = ("stiffness", "modal", "none")
#: Named shear coefficients of the ``fe`` model (:func:`gearrotor.fe.beam.beam_model`); a number is also accepted.
SHEAR_COEFFICIENTS = ("hutchinson", "cowper")
#: Torsional mass of the ``fe`` model's elements.
TORSION_MASSES = ("consistent", "mixed", "lumped")


@dataclass(frozen=True)
class Shaft:
    """A shaft: a chain of nodes joined by segments (docs/model.md §4).

    Parameters
    ----------
    name : str
        Unique name.
    segment_lengths : tuple of float
        Length of each segment (m); the shaft has ``len(segment_lengths) + 1`` nodes.
    outer_diameters : tuple of float
        Outer diameter of each segment (m).
    inner_diameters : tuple of float
        Inner (bore) diameter of each segment (m); 0 for a solid shaft.
    material : Material
        Shaft material.
    damping_coefficient : float
        The paper's lambda': segment damping c = 2 lambda sqrt(k / (1/m_j + 1/m_k)) (-) of the
        ``chain`` model; for ``fe`` the damping ratio of :attr:`fe_damping`.
    model : str
        Shaft model: ``"chain"`` (the paper's 12EI/l^3 springs, 3 DOF per node, docs/model.md
        §4) or ``"fe"`` (beam finite elements of :mod:`gearrotor.fe`, one element per
        segment, 5 DOF per node: x, y, theta and the slopes psi_x, psi_y;
        :mod:`gearrotor.dynamics.shafts`).
    beam_theory : str
        For ``fe``: ``"timoshenko"`` (shear and rotary inertia, the default), ``"rayleigh"``
        (rotary inertia, no shear), ``"shear-beam"`` (shear, no rotary inertia nor shaft
        gyroscopics) or ``"euler-bernoulli"`` (neither).
    fe_damping : str
        For ``fe``: ``"stiffness"`` (stiffness-proportional C = beta K_beam on bending, beta =
        2 lambda / omega_1, omega_1 the lowest bending natural frequency (rad/s) of the shaft
        on its bearings with its gears and disks, the mesh left out, so that mode has the
        damping ratio lambda; its higher modes are overdamped and make RK4's step small),
        ``"modal"`` (ratio lambda on every free-free bending mode of the shaft) or ``"none"``.
        Torsion keeps the chain's segment dampers in all three
        (:mod:`gearrotor.dynamics.shafts`).
    shear_coefficient : str or float
        For ``fe`` with shear: the shear coefficient kappa of the sections, ``"hutchinson"``
        (Hutchinson 2001, the default), ``"cowper"`` (Cowper 1966, ROSS's default) or a
        number > 0 (-) for every element (:func:`gearrotor.fe.beam.beam_model`).
    torsion_mass : str
        For ``fe``: the torsional inertia of the elements, ``"consistent"`` (rho I_p l / 6
        [[2, 1], [1, 2]], the default, as ROSS), ``"lumped"`` (half at each end) or
        ``"mixed"`` (their average: the leading frequency errors of the two cancel, so the
        torsion modes converge at fourth order in the element length instead of second;
        Krieg & Key 1973).
    """

    name: str
    segment_lengths: tuple[float, ...]
    outer_diameters: tuple[float, ...]
    inner_diameters: tuple[float, ...]
    material: Material = field(default_factory=Material)
    damping_coefficient: float = 0.025
    model: str = "chain"
    beam_theory: str = "timoshenko"
    fe_damping: str = "stiffness"
    shear_coefficient: str | float = "hutchinson"
    torsion_mass: str = "consistent"

    @classmethod
    def uniform(
        cls,
        name: str,
        n_nodes: int,
        length: float,
        diameter: float,
        inner_diameter: float = 0.0,
        material: Material | None = None,
        damping_coefficient: float = 0.025,
        model: str = "chain",
        beam_theory: str = "timoshenko",
        fe_damping: str = "stiffness",
        shear_coefficient: str | float = "hutchinson",
        torsion_mass: str = "consistent",
    ) -> "Shaft":
        """A shaft of ``n_nodes`` nodes and equal segments over ``length`` (m)."""
        n_seg = n_nodes - 1
        return cls(
            name=name,
            segment_lengths=(length / n_seg,) * n_seg,
            outer_diameters=(diameter,) * n_seg,
            inner_diameters=(inner_diameter,) * n_seg,
            material=material or Material(),
            damping_coefficient=damping_coefficient,
            model=model,
            beam_theory=beam_theory,
            fe_damping=fe_damping,
            shear_coefficient=shear_coefficient,
            torsion_mass=torsion_mass,
        )

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return len(self.segment_lengths) + 1

    @property
    def node_positions(self) -> tuple[float, ...]:
        """Axial position of each node from the first (m)."""
        z = [0.0]
        for length in self.segment_lengths:
            z.append(z[-1] + length)
        return tuple(z)


#: What :attr:`Gear.radius` gives.
RADIUS_TYPES = ("pitch", "base")


@dataclass(frozen=True)
class Gear:
    """A spur or helical gear attached to a node.

    Parameters
    ----------
    name : str
        Unique name.
    node : int
        Global node number (1-based).
    teeth : int
        Number of teeth z.
    module : float or None
        Module m (m); ``None`` (or any value) when :attr:`radius` is given: the module is then
        derived, m = 2 r_p / z.
    pressure_angle : float
        Standard pressure angle alpha0 (rad).
    face_width : float
        Face width B (m).
    mass : float
        Mass of the gear body m' (kg).
    polar_inertia : float
        Polar moment of inertia of the gear body J' (kg m^2).
    radius : float or None
        Instead of the module: the pitch radius r_p or the base radius r_b = r_p cos(alpha0)
        (m), as :attr:`radius_type` says (ROSS's ``GearElement`` takes either diameter).
    radius_type : str
        ``"pitch"`` or ``"base"``: what :attr:`radius` is.
    diametral_inertia : float or None
        Diametral (transverse) moment of inertia I_d of the gear body (kg m^2), acting on the
        tilts of beam shafts; ``None``: J'/2 (a thin disk), see :attr:`transverse_inertia`.
    material : Material or None
        Material of the gear body (informative; the mesh stiffness models take their own
        moduli); ``None`` for unspecified.
    helix_angle : float
        Helix angle beta at the pitch circle (rad), 0 (the default) for a spur gear, below
        45 deg. For a helical gear :attr:`module` and :attr:`pressure_angle` are the
        **transverse** module m_t and pressure angle alpha_t (the transverse section is the
        spur gear of every formula of docs/model.md §5); the normal ones are
        :attr:`normal_module` and :attr:`normal_pressure_angle` (docs/model.md, "Helical gears").
    hand : str
        ``"right"`` or ``"left"``: the hand of the helix (ignored when ``helix_angle`` is 0).
        The two gears of an external mesh have opposite hands and equal helix angles.
    """

    name: str
    node: int
    teeth: int
    module: float | None
    pressure_angle: float
    face_width: float
    mass: float
    polar_inertia: float
    radius: float | None = None
    radius_type: str = "pitch"
    diametral_inertia: float | None = None
    material: Material | None = None
    helix_angle: float = 0.0
    hand: str = "right"

    def __post_init__(self):
        if self.radius is not None and isinstance(self.teeth, int) and self.teeth > 0:
            rp = self.radius / math.cos(self.pressure_angle) if self.radius_type == "base" else self.radius
            object.__setattr__(self, "module", 2.0 * rp / self.teeth)

    @property
    def pitch_radius(self) -> float:
        """Pitch radius (m)."""
        if self.radius is not None and self.radius_type == "pitch":
            return self.radius
        if self.radius is not None and self.radius_type == "base":
            return self.radius / math.cos(self.pressure_angle)
        return geometry.pitch_radius(self.module, self.teeth)

    @property
    def base_radius(self) -> float:
        """Base radius (m)."""
        if self.radius is not None and self.radius_type == "base":
            return self.radius
        if self.radius is not None:
            return self.radius * math.cos(self.pressure_angle)
        return geometry.base_radius(self.module, self.teeth, self.pressure_angle)

    @property
    def transverse_inertia(self) -> float:
        """The diametral inertia used (kg m^2): :attr:`diametral_inertia`, or J'/2 if not given."""
        return self.polar_inertia / 2.0 if self.diametral_inertia is None else self.diametral_inertia

    @property
    def is_helical(self) -> bool:
        """Whether the gear has a helix (``helix_angle`` != 0)."""
        return self.helix_angle != 0.0

    @property
    def hand_sign(self) -> int:
        """+1 for a right-hand helix, -1 for a left-hand one."""
        return 1 if self.hand == "right" else -1

    @property
    def base_helix_angle(self) -> float:
        """Base helix angle beta_b, tan(beta_b) = tan(beta) cos(alpha_t) (rad)."""
        return math.atan(math.tan(self.helix_angle) * math.cos(self.pressure_angle))

    @property
    def normal_module(self) -> float:
        """Normal module m_n = m_t cos(beta) (m)."""
        return self.module * math.cos(self.helix_angle)

    @property
    def normal_pressure_angle(self) -> float:
        """Normal pressure angle alpha_n, tan(alpha_n) = tan(alpha_t) cos(beta) (rad)."""
        return math.atan(math.tan(self.pressure_angle) * math.cos(self.helix_angle))


@dataclass(frozen=True)
class Disk:
    """A rigid disk (coupling, rotor, pulley) attached to a node.

    Parameters
    ----------
    node : int
        Global node number.
    mass : float
        Mass (kg).
    polar_inertia : float
        Polar moment of inertia (kg m^2).
    name : str
        Name (optional).
    diametral_inertia : float or None
        Diametral moment of inertia I_d (kg m^2), on the tilts of beam shafts; ``None``: the
        polar inertia / 2 (a thin disk), see :attr:`transverse_inertia`.
    """

    node: int
    mass: float
    polar_inertia: float
    name: str = ""
    diametral_inertia: float | None = None

    @property
    def transverse_inertia(self) -> float:
        """The diametral inertia used (kg m^2): :attr:`diametral_inertia`, or polar/2 if not given."""
        return self.polar_inertia / 2.0 if self.diametral_inertia is None else self.diametral_inertia


@dataclass(frozen=True)
class Bearing:
    """A bearing to ground at a node: stiffness (N/m) and damping (N s/m) in x and y.

    Linear (the default): springs kx, ky and dampers cx, cy. A stiffness of 0 makes a pure
    damper to ground. With ``rolling`` (a :class:`~gearrotor.model.rolling.RollingBearing`)
    it is a rolling-element bearing: the Hertz contacts of its elements at their cage angles
    (docs/model.md §13) with the housing dampers cx, cy; kx and ky must then be 0
    (:meth:`rolling_element` builds one).

    ``kz``, ``cz``: the axial (thrust) stiffness (N/m) and damping (N s/m) on the axial DOF z
    of the node, which exists only on the shafts that carry a helical gear (docs/model.md,
    "Helical gears"). ``None`` (the default): kz = max(kx, ky) and cz = max(cx, cy), the
    radial values (a rolling bearing: its tangent stiffness under its reference load). Ignored
    on a shaft without axial DOF.
    """

    node: int
    kx: float
    ky: float
    cx: float = 0.0
    cy: float = 0.0
    name: str = ""
    rolling: RollingBearing | None = None
    kz: float | None = None
    cz: float | None = None

    @property
    def axial_stiffness(self) -> float:
        """The axial stiffness used (N/m): :attr:`kz`, or the larger radial one if not given."""
        if self.kz is not None:
            return self.kz
        if self.rolling is not None:
            return self.rolling.reference_stiffness()
        return max(self.kx, self.ky)

    @property
    def axial_damping(self) -> float:
        """The axial damping used (N s/m): :attr:`cz`, or the larger radial one if not given."""
        return max(self.cx, self.cy) if self.cz is None else self.cz

    @classmethod
    def rolling_element(cls, node: int, geometry: RollingBearing, cx: float = 0.0, cy: float = 0.0,
                        name: str = "") -> "Bearing":  # fmt: skip
        """A rolling-element bearing at ``node`` (kx = ky = 0).

        Parameters
        ----------
        node : int
            Global node number (1-based).
        geometry : RollingBearing
            Elements, diameters, contact angle, clearance (docs/model.md §13).
        cx, cy : float
            Viscous housing dampers (N s/m).
        name : str
            Label.
        """
        return cls(node, 0.0, 0.0, cx, cy, name, geometry)

    @property
    def kind(self) -> str:
        """``"linear"``, ``"ball"`` or ``"roller"``."""
        return "linear" if self.rolling is None else self.rolling.kind


#: The mesh kinematics of docs/model.md §5.
KINEMATICS = ("involute", "paper", "linear")


@dataclass(frozen=True)
class Mesh:
    """A spur-gear mesh between gear ``gear_a`` and gear ``gear_b`` (on another shaft).

    Parameters
    ----------
    gear_a, gear_b : str
        Names of the two gears; ``gear_a`` is the driving member whose angle indexes the mesh.
    k_single, k_double : float or None
        Rectangular mesh stiffness in single- and double-pair contact (N/m), the paper's model
        and the default; ``None`` when ``stiffness`` gives another model.
    damping_ratio : float
        Mesh damping ratio xi (-).
    backlash : float
        Nominal half backlash b0 (m).
    kinematics : str
        ``"involute"`` (default, exact), ``"paper"`` (the seed's equations) or ``"linear"``.
    contact_ratio : float or None
        Contact ratio; ``None`` computes it from the geometry.
    gamma0 : float
        Angle of the line from gear a's centre to gear b's centre (rad).
    mesh_phase : float
        Mesh position s0 at zero gear angle (fraction of a mesh cycle, -).
    static_te : tuple of (float, float)
        Static (unloaded) transmission error e_s as harmonics of the mesh position s:
        e_s = sum_k A_k cos(2 pi k s + phase_k), one (A_k (m), phase_k (rad)) per order
        k = 1, 2, ... (at most 8); empty for none (the paper).
    static_te_table : tuple of (float, float)
        Static transmission error as a table of (s, e_s (m)) points over one mesh cycle,
        s in [0, 1) increasing, interpolated periodically (resampled on 256 points); added to
        the harmonics. Empty for none.
    name : str
        Unique name.
    stiffness : StiffnessModel or None
        The mesh stiffness model (:mod:`gearrotor.mesh.stiffness`); ``None`` (the default) is
        the rectangular wave of ``k_single`` and ``k_double``. A
        :class:`~gearrotor.mesh.stiffness.Rectangular` given here is stored as those two values.
    faults : tuple of ToothFault
        Tooth faults (:mod:`gearrotor.mesh.faults`: ``Crack``, ``Spall``, ``BrokenTooth``), at
        most one per tooth of either gear; empty for none.
    pitch_error_a, pitch_error_b : tuple of float
        Cumulative pitch deviation of each tooth of gear a / b along the line of action (m),
        one per tooth in the order they come into mesh (positive: the flank lies behind its
        nominal place, contact comes later); empty for none.
    runout_a, runout_b : float
        Runout (eccentricity of the pitch circle) of gear a / b projected on the line of
        action (m): a static transmission error e_r sin(2 pi u / z + phase) per revolution.
    runout_phase_a, runout_phase_b : float
        Its phase at mesh position u = 0 (rad).
    slices : int
        Number of face-width slices of a helical mesh's stiffness (docs/model.md, "Helical
        gears"; :mod:`gearrotor.mesh.stiffness.helical`), >= 1; unused by a spur mesh.
    """

    gear_a: str
    gear_b: str
    k_single: float | None = None
    k_double: float | None = None
    damping_ratio: float = 0.07
    backlash: float = 40e-6
    kinematics: str = "involute"
    contact_ratio: float | None = None
    gamma0: float = 0.0
    mesh_phase: float = 0.0
    static_te: tuple[tuple[float, float], ...] = ()
    static_te_table: tuple[tuple[float, float], ...] = ()
    name: str = ""
    stiffness: StiffnessModel | None = None
    faults: tuple[ToothFault, ...] = ()
    pitch_error_a: tuple[float, ...] = ()
    pitch_error_b: tuple[float, ...] = ()
    runout_a: float = 0.0
    runout_phase_a: float = 0.0
    runout_b: float = 0.0
    runout_phase_b: float = 0.0
    slices: int = 32

    def __post_init__(self):
        for key in ("faults", "pitch_error_a", "pitch_error_b"):
            v = getattr(self, key)
            if isinstance(v, list):
                object.__setattr__(self, key, tuple(v))
        s = self.stiffness
        if s is None:
            return
        from ..mesh.stiffness import Rectangular

        if isinstance(s, Rectangular) and self.k_single is None and self.k_double is None:
            object.__setattr__(self, "k_single", s.k_single)
            object.__setattr__(self, "k_double", s.k_double)
            object.__setattr__(self, "stiffness", None)

    @property
    def stiffness_model(self) -> StiffnessModel:
        """The stiffness model: ``stiffness``, or the rectangular wave of k_single, k_double."""
        from ..mesh.stiffness import Rectangular

        return Rectangular(self.k_single, self.k_double) if self.stiffness is None else self.stiffness

    def mean_stiffness(self, contact_ratio: float) -> float:
        """Mean rectangular stiffness (eps-1) k_double + (2-eps) k_single (N/m).

        For the other models the mean is that of the curve,
        :meth:`gearrotor.System.mesh_stiffness` (mesh).mean().
        """
        if self.stiffness is not None:
            raise ValueError(f"mesh {self.name!r} has the {self.stiffness.name} stiffness model: "
                             "use System.mesh_stiffness(mesh).mean()")  # fmt: skip
        return (contact_ratio - 1.0) * self.k_double + (2.0 - contact_ratio) * self.k_single
