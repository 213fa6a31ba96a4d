"""Beam finite-element shaft model: Timoshenko elements, assembly, modes and statics.

The groundwork for a shaft model with slopes (u_x, psi_x, u_y, psi_y, theta per node) in
place of the 12EI/l^3 chain of MODEL.md section 4, which is about 9x too stiff in bending
(MODEL.md section 12, B6). It stands alone: the time-domain kernel does not use it yet.

- :mod:`gearrotor.fe.beam`: sections, shear coefficients, element matrices, the global
  matrices of a shaft (:func:`assemble_shaft`), disks, bearings, loads, the bow as nodal
  displacements and slopes.
- :mod:`gearrotor.fe.analysis`: natural frequencies (with forward and backward whirl at a
  spin speed) and static deflection under boundary conditions.
"""

from .analysis import BeamModes, Support, beam_modes, held_dofs, static_deflection
from .beam import (
    EULER_BERNOULLI,
    N_NODE_DOF,
    PSIX,
    PSIY,
    RAYLEIGH,
    THETA,
    TIMOSHENKO,
    UX,
    UY,
    BeamModel,
    ShaftMatrices,
    add_bearing,
    add_disk,
    assemble_shaft,
    bending_stiffness,
    bow_dofs,
    cowper,
    element_gyroscopic,
    element_mass,
    element_stiffness,
    hutchinson,
    point_load,
    poisson_ratio,
    rotary_mass,
    rotate_lateral,
    section_properties,
    translational_mass,
)

__all__ = [
    "BeamModes", "Support", "beam_modes", "held_dofs", "static_deflection", "EULER_BERNOULLI", "N_NODE_DOF", "PSIX",
    "PSIY", "RAYLEIGH", "THETA", "TIMOSHENKO", "UX", "UY", "BeamModel", "ShaftMatrices", "add_bearing", "add_disk",
    "assemble_shaft", "bending_stiffness", "bow_dofs", "cowper", "element_gyroscopic", "element_mass",
    "element_stiffness", "hutchinson", "point_load", "poisson_ratio", "rotary_mass", "rotate_lateral",
    "section_properties", "translational_mass",
]  # fmt: skip
