"""gearrotor: nonlinear dynamics of geared rotor-bearing systems with shaft bow.

The happy path::

    import gearrotor as gr
    result = gr.simulate(gr.presets.paper(bow={"pinion_shaft": 0.05e-3}))
    result.summary()["dte_rms"]
    result.plot()

Every layer below is public: :mod:`gearrotor.model` (the description), :mod:`gearrotor.config`
(TOML), :mod:`gearrotor.dynamics` (assembly, compiled kernel, equilibrium, linearisation),
:mod:`gearrotor.solvers`, :mod:`gearrotor.results`, :mod:`gearrotor.analysis` (modes,
Campbell diagram, spectra, Poincaré sections, indicators), :mod:`gearrotor.studies`,
:mod:`gearrotor.plot`.
"""

from ._version import __version__
from .errors import ConfigError, GearRotorError, SimulationError
from .model import presets
from .model.elements import Bearing, Bow, Disk, Drive, Eccentricity, Gear, Material, Mesh, Shaft, rpm
from .model.system import System
from .results import Result, load
from .simulation import Simulation, SimulationOptions, simulate
from .solvers.base import SolverOptions
from .dynamics.reduction import Reduction


def __getattr__(name: str):
    """The sub-packages ``analysis`` and ``studies`` are imported on first use (start-up time)."""
    if name in ("analysis", "studies"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'gearrotor' has no attribute {name!r}")


__all__ = [
    "__version__", "analysis", "studies", "ConfigError", "GearRotorError", "SimulationError", "presets", "Bearing", "Bow", "Disk",
    "Drive", "Eccentricity", "Gear", "Material", "Mesh", "Shaft", "rpm", "System", "Result", "load",
    "Simulation", "SimulationOptions", "simulate", "SolverOptions", "Reduction",
]  # fmt: skip
