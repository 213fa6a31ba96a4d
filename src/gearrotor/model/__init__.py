"""What the system is: shafts, gears, bearings, meshes, bows, drive, presets."""

from .elements import Bearing, Bow, Disk, Drive, Eccentricity, Gear, Material, Mesh, Shaft, rpm
from .presets import PAPER_CASES, PRESETS, paper, preset
from .system import MeshGeometry, System

__all__ = [
    "Bearing", "Bow", "Disk", "Drive", "Eccentricity", "Gear", "Material", "Mesh", "Shaft", "System",
    "MeshGeometry", "rpm", "paper", "preset", "PRESETS", "PAPER_CASES",
]  # fmt: skip
