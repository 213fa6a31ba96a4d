"""Beam finite-element shaft model: Timoshenko elements, assembly, modes and statics.

The groundwork for a shaft model with slopes (u_x, psi_x, u_y, psi_y, theta per node) in
place of the 12EI/l^3 chain of docs/model.md §4, which is about 9x too stiff in bending
(docs/model.md §12, B6). It stands alone: the time-domain kernel does not use it yet.

- :mod:`gearrotor.fe.beam`: DOF layout and sign conventions, sections, shear coefficients,
  the element matrices (Timoshenko, Rayleigh, Euler-Bernoulli; torsion; gyroscopics).
- :mod:`gearrotor.fe.shaft`: the global matrices of one shaft (:func:`assemble_shaft`),
  disks, bearings, loads, the bow as nodal displacements and slopes.
- :mod:`gearrotor.fe.analysis`: natural frequencies (with forward and backward whirl at a
  spin speed) and static deflection under boundary conditions.

A short example::

    import gearrotor as gr
    from gearrotor import fe

    shaft = fe.assemble_shaft(gr.Shaft.uniform("s", 9, 0.4, 0.02))
    modes = fe.beam_modes(shaft, {0: fe.Support.PINNED, -1: fe.Support.PINNED}, speed=1000.0)
    modes.forward, modes.backward     # Hz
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
    SHEAR_COEFFICIENTS,
    THEORY_EFFECTS,
    beam_model,
    bending_stiffness,
    cowper,
    element_gyroscopic,
    element_mass,
    element_stiffness,
    hutchinson,
    poisson_ratio,
    rotary_mass,
    section_properties,
    translational_mass,
)
from .shaft import ShaftMatrices, add_bearing, add_disk, assemble_shaft, bow_dofs, point_load, rotate_lateral

__all__ = [
    "EULER_BERNOULLI", "N_NODE_DOF", "PSIX", "PSIY", "RAYLEIGH", "THETA", "TIMOSHENKO", "UX", "UY", "BeamModel", "SHEAR_COEFFICIENTS", "THEORY_EFFECTS", "beam_model",
    "BeamModes", "ShaftMatrices", "Support", "add_bearing", "add_disk", "assemble_shaft", "beam_modes",
    "bending_stiffness", "bow_dofs", "cowper", "element_gyroscopic", "element_mass", "element_stiffness",
    "held_dofs", "hutchinson", "point_load", "poisson_ratio", "rotary_mass", "rotate_lateral",
    "section_properties", "static_deflection", "translational_mass",
]  # fmt: skip
