"""Start-up: ``import gearrotor``, a preset and the CLI's help load no heavy library.

Each check runs in a fresh interpreter (``sys.modules`` of this test process holds everything
the other tests imported). Nothing here is timed: ``gearrotor bench`` measures the start-up.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import gearrotor
import gearrotor as gr

#: The libraries that ``import gearrotor``, building a system and the CLI's help must not load.
HEAVY = ("numba", "xarray", "pandas", "matplotlib", "dask", "pint", "scipy", "netCDF4", "tqdm")

_SRC = str(Path(gearrotor.__file__).resolve().parent.parent)

_REPORT = f"""
import json, sys
heavy = {HEAVY + ("numpy",)!r}
print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}} & set(heavy))))
"""


def _fresh(code: str) -> list[str]:
    """Run ``code`` in a fresh interpreter (this checkout's gearrotor); the heavy libraries (and
    NumPy) it loaded."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([_SRC] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    proc = subprocess.run([sys.executable, "-c", code + _REPORT], capture_output=True, text=True, env=env,
                          timeout=120)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_import_gearrotor_loads_no_heavy_library():
    assert _fresh("import gearrotor") == []  # not even NumPy: the stiffness models import it on first use


def test_the_model_layer_loads_no_heavy_library():
    code = """
import gearrotor as gr
import gearrotor.config, gearrotor.errors, gearrotor.options, gearrotor.solvers.base
import gearrotor.model.elements, gearrotor.model.system, gearrotor.model.presets
from gearrotor.config import dumps, loads
from gearrotor.model.plausibility import check_plausibility
system = gr.presets.paper(bow={"pinion_shaft": 0.05e-3}).validate()
gr.presets.preset("paper-fe").validate()
check_plausibility(system)
system2, options = loads(dumps(system, gr.SimulationOptions()))
assert system2.validate().meshes == system.meshes
"""
    assert set(_fresh(code)) <= {"numpy"}


def test_cli_help_loads_no_heavy_library():
    code = """
from click.testing import CliRunner
from gearrotor.cli import main
runner = CliRunner()
for args in ([], ["--help"], ["--version"], *([name, "--help"] for name in main.commands)):
    res = runner.invoke(main, args)
    assert res.exit_code in (0, 2), (args, res.output)
    assert "Usage" in res.output or "gearrotor" in res.output, (args, res.output)
assert {"paper", "simulate", "config", "info", "bench", "sweep", "modes", "campbell", "stiffness"} <= set(main.commands)
"""
    assert _fresh(code) == []  # NumPy neither


def test_python_m_cli_help_loads_no_heavy_library():
    code = """
import runpy, sys
sys.argv = ["gearrotor", "paper", "--help"]
try:
    runpy.run_module("gearrotor.cli", run_name="__main__")
except SystemExit as exc:
    assert exc.code in (0, None), exc.code
"""
    assert _fresh(code) == []


def test_lazy_names_resolve_to_the_real_objects_in_a_fresh_process():
    code = """
import gearrotor as gr
got = {name: getattr(gr, name) for name in ("simulate", "Simulation", "Result", "load", "analysis", "studies")}
import gearrotor.analysis, gearrotor.results, gearrotor.simulation, gearrotor.studies
assert got["simulate"] is gearrotor.simulation.simulate
assert got["Simulation"] is gearrotor.simulation.Simulation
assert got["Result"] is gearrotor.results.Result
assert got["load"] is gearrotor.results.load
assert got["analysis"] is gearrotor.analysis and got["studies"] is gearrotor.studies
assert gr.SimulationOptions is gearrotor.simulation.SimulationOptions
"""
    assert "numba" in _fresh(code)  # the engine came with the first use of its names


def test_submodules_once_loaded_by_import_gearrotor_are_still_attributes():
    code = """
import gearrotor as gr
assert gr.mesh.stiffness.TABLE_POINTS == gr.mesh.layout.TABLE_POINTS == 512
assert gr.model.bow.__name__ == "gearrotor.model.bow"
assert gr.dynamics.assembly.__name__ == "gearrotor.dynamics.assembly"
assert gr.fe.analysis.__name__ == "gearrotor.fe.analysis"
assert gr.results.signal.__name__ == "gearrotor.results.signal"
assert gr.mesh.kinematics.MODE_AUTO == gr.mesh.layout.MODE_AUTO
assert gr._jit.CACHE_DIR is not None
for module, name in ((gr.mesh, "nope"), (gr.model, "nope")):
    try:
        getattr(module, name)
    except AttributeError as exc:
        assert str(exc) == f"module {module.__name__!r} has no attribute 'nope'", exc
    else:
        raise AssertionError(name)
"""
    assert "numba" in _fresh(code)


def test_lazy_names_are_the_real_objects():
    import gearrotor.analysis
    import gearrotor.results
    import gearrotor.simulation
    import gearrotor.studies

    assert gr.simulate is gearrotor.simulation.simulate
    assert gr.Simulation is gearrotor.simulation.Simulation
    assert gr.SimulationOptions is gearrotor.simulation.SimulationOptions
    assert gr.Result is gearrotor.results.Result
    assert gr.load is gearrotor.results.load
    assert gr.analysis is gearrotor.analysis
    assert gr.studies is gearrotor.studies
    assert gr.results is gearrotor.results and gr.simulation is gearrotor.simulation


def test_unknown_attribute_raises_attribute_error():
    with pytest.raises(AttributeError, match=r"^module 'gearrotor' has no attribute 'no_such_name'$"):
        gr.no_such_name  # noqa: B018
    assert not hasattr(gr, "no_such_name")


def test_dir_and_all_list_the_lazy_names():
    names = dir(gr)
    for name in ("simulate", "Simulation", "Result", "load", "analysis", "studies", "presets", "System",
                 "SimulationOptions", "SolverOptions", "__version__", "ConfigError", "rpm"):  # fmt: skip
        assert name in names
        assert name in gr.__all__
    assert len(set(gr.__all__)) == len(gr.__all__)


def test_star_import_gives_every_public_name():
    namespace: dict = {}
    exec("from gearrotor import *", namespace)
    for name in gr.__all__:
        assert namespace[name] is getattr(gr, name)


def test_mesh_constants_are_shared_by_the_kernel_module():
    from gearrotor.mesh import kinematics, layout

    names = [n for n in vars(layout) if n.isupper() and n != "TABLE_POINTS"]  # that one: mesh.stiffness
    assert "KINEMATICS_CODE" in names and "MODE_AUTO" in names and "N_MF" in names
    for name in names:
        assert getattr(kinematics, name) is getattr(layout, name), name


def test_the_mesh_layout_is_part_of_the_kernel_cache_key(tmp_path):
    import shutil

    from gearrotor import _jit

    pkg = Path(gearrotor.__file__).parent
    for sub in _jit.KERNEL_PACKAGES:
        shutil.copytree(pkg / sub, tmp_path / sub, ignore=shutil.ignore_patterns("__pycache__"))
    before = _jit.source_hash(tmp_path)
    with open(tmp_path / "mesh" / "layout.py", "a") as f:
        f.write("\nN_TAB = 1024\n")
    assert _jit.source_hash(tmp_path) != before


def test_paper_sample_dt_is_the_study_default():
    from gearrotor.model.presets import PAPER_SAMPLE_DT
    from gearrotor.studies import paper

    assert paper.PAPER_SAMPLE_DT == PAPER_SAMPLE_DT


def test_a_result_does_not_import_dask_and_dask_arrays_still_work():
    """Building, saving and loading a result leaves dask and pint unimported
    (results/_xarray.py); once they are imported, xarray recognises their arrays as before."""
    code = """
import sys, tempfile, os
import numpy as np
import gearrotor as gr
r = gr.simulate(gr.presets.paper(), transient=0.0, duration=0.0005)
with tempfile.TemporaryDirectory() as d:
    r.save(os.path.join(d, "r.nc"))
    gr.load(os.path.join(d, "r.nc")).summary()
assert "dask" not in sys.modules and "pint" not in sys.modules, [m for m in ("dask", "pint") if m in sys.modules]
import dask.array as da
import xarray as xr
from xarray.namedarray.pycompat import array_type, mod_version
x = xr.DataArray(da.zeros((4, 2), chunks=2), dims=("a", "b"))
assert x.chunks == ((2, 2), (2,)), x.chunks
assert isinstance(x.data, array_type("dask"))
assert mod_version("dask").major > 0
assert float((x + 1).sum().compute()) == 8.0
assert x.chunk({"a": 1}).chunks == ((1, 1, 1, 1), (2,))
import pint
q = xr.DataArray(pint.UnitRegistry().Quantity(np.arange(3.0), "m"), dims="a")
assert isinstance(q.data, array_type("pint")) and str(q.data.units) == "meter"
print("ok")
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().endswith("ok")
