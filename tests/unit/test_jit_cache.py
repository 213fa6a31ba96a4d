"""The kernel cache is keyed by the source of every compiled module (numba alone is not)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numba

import gearrotor
from gearrotor import _jit


def test_cache_dir_is_in_use_and_named_by_the_source_hash():
    assert numba.config.CACHE_DIR == str(_jit.CACHE_DIR)
    assert _jit.CACHE_DIR.name == f"kernels-{_jit.source_hash()}"


def test_an_edit_of_a_called_module_changes_the_cache(tmp_path):
    pkg = Path(gearrotor.__file__).parent
    for sub in _jit.KERNEL_PACKAGES:
        shutil.copytree(pkg / sub, tmp_path / sub, ignore=shutil.ignore_patterns("__pycache__"))
    before = _jit.source_hash(tmp_path)
    assert before == _jit.source_hash(pkg)
    with open(tmp_path / "mesh" / "kinematics.py", "a") as f:
        f.write("\n# edited\n")
    assert _jit.source_hash(tmp_path) != before


def test_base_directory_from_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("GEARROTOR_CACHE_DIR", str(tmp_path))
    assert _jit.cache_dir().parent == tmp_path
