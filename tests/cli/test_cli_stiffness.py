"""``gearrotor stiffness``: the mesh stiffness curve of a preset or a configuration, as CSV and PNG."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

import gearrotor as gr
from tests.cli.helpers import run
from gearrotor.config import dumps
from gearrotor.mesh.stiffness import Fourier, PotentialEnergy




def test_paper_preset_rectangular(tmp_path):
    res = run("stiffness", "paper", "--out", str(tmp_path))
    assert res.exit_code == 0, res.stderr
    assert "mesh: rectangular, contact ratio 1.6326" in res.stdout
    df = pd.read_csv(tmp_path / "stiffness_mesh.csv")
    assert list(df.columns) == ["s", "k_mesh"] and len(df) == 512
    assert set(df["k_mesh"]) == {2.43e8, 4.27e8}
    assert (tmp_path / "stiffness_mesh.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_paper_preset_with_the_potential_energy_model(tmp_path):
    res = run("stiffness", "paper", "--model", "potential-energy", "--points", "256", "--out", str(tmp_path))
    assert res.exit_code == 0, res.stderr
    df = pd.read_csv(tmp_path / "stiffness_mesh.csv")
    assert list(df.columns) == ["s", "k_single_pair", "k_second_pair", "k_mesh"] and len(df) == 256
    np.testing.assert_allclose(df["k_mesh"], df["k_single_pair"] + df["k_second_pair"], rtol=1e-9)
    assert df["k_mesh"].mean() == pytest.approx(3.60e8, rel=0.02)
    assert "potential-energy" in res.stdout and "mean 3.542e+08 N/m" in res.stdout


def test_configuration_file(tmp_path):
    paper = gr.presets.paper()
    model = Fourier(3.6e8, cos=(-0.6e8,), sin=(0.1e8,))
    mesh = dataclasses.replace(paper.meshes[0], k_single=None, k_double=None, stiffness=model, name="stage 1")
    path = tmp_path / "fourier.toml"
    path.write_text(dumps(dataclasses.replace(paper, meshes=(mesh,))))
    res = run("stiffness", str(path), "--out", str(tmp_path / "out"))
    assert res.exit_code == 0, res.stderr
    df = pd.read_csv(tmp_path / "out" / "stiffness_stage_1.csv")
    np.testing.assert_allclose(df["k_mesh"], model.evaluate(df["s"].to_numpy()), rtol=1e-9)
    assert (tmp_path / "out" / "stiffness_stage_1.png").is_file()


@pytest.mark.parametrize(
    "args, message",
    [
        (["nothing.toml"], "no such configuration file, and not a preset"),
        (["paper", "--model", "hertz"], "Invalid value for '--model'"),
    ],
)
def test_bad_input_is_one_line(tmp_path, args, message):
    res = run("stiffness", *args, "--out", str(tmp_path))
    assert res.exit_code == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], res.stderr


def test_bad_model_in_a_configuration(tmp_path):
    paper = gr.presets.paper()
    mesh = dataclasses.replace(paper.meshes[0], k_single=None, k_double=None, stiffness=PotentialEnergy())
    text = dumps(dataclasses.replace(paper, meshes=(mesh,))).replace("poisson_ratio = 0.3", "poisson_ratio = 0.7")
    path = tmp_path / "bad.toml"
    path.write_text(text)
    res = run("stiffness", str(path), "--out", str(tmp_path / "out"))
    assert res.exit_code == 2
    assert res.stderr.strip().startswith(f"error: {path}: mesh[0].poisson_ratio: must be a Poisson ratio")

