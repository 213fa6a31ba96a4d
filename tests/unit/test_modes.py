"""Modes and the Campbell diagram (gearrotor.analysis.modes, .campbell).

Checked against answers the package does not produce: an eigen-solution of a small system
assembled by hand here from MODEL.md sections 4-5 (``linear`` kinematics, so that the mesh is
k_mean g g^T with g written out), the closed-form torsional frequency of a rigid gear pair, and
the paper preset's frequencies of REFERENCE.md.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg

import gearrotor as gr
from gearrotor.analysis import CampbellResult, ModalResult, campbell_diagram, load, modal_analysis

STEEL = gr.Material(youngs_modulus=2.06e11, shear_modulus=7.92e10, density=7850.0)


# ---------------------------------------------------------------------- a small system, by hand
def small_system() -> gr.System:
    """Two short shafts of 3 nodes, one mesh (``linear``), anisotropic bearings (no degenerate modes)."""
    shafts = (
        gr.Shaft.uniform("a", 3, 0.10, 0.020, material=STEEL),
        gr.Shaft.uniform("b", 3, 0.12, 0.024, material=STEEL),
    )
    alpha0 = math.radians(20.0)
    gears = (
        gr.Gear("ga", 2, 25, 2e-3, alpha0, 20e-3, mass=0.31, polar_inertia=0.96e-4),
        gr.Gear("gb", 5, 30, 2e-3, alpha0, 20e-3, mass=0.44, polar_inertia=2.0e-4),
    )
    bearings = (
        gr.Bearing(1, 6.0e8, 4.0e8, 1e3, 1e3), gr.Bearing(3, 5.0e8, 7.0e8, 1e3, 1e3),
        gr.Bearing(4, 3.0e8, 8.0e8, 1e3, 1e3), gr.Bearing(6, 9.0e8, 2.0e8, 1e3, 1e3),
    )  # fmt: skip
    meshes = (gr.Mesh("ga", "gb", k_single=2.4e8, k_double=4.3e8, kinematics="linear", name="m"),)
    drive = gr.Drive(input_node=1, input_speed=gr.rpm(2000.0), input_torque=20.0, output_node=4)
    return gr.System(shafts, gears, bearings, meshes, drive, gravity=9.81, name="small")


def hand_matrices(system: gr.System):
    """M and K of MODEL.md sections 4-5 for ``small_system`` (DOF x, y, theta per node)."""
    n = system.n_nodes
    M = np.zeros((3 * n, 3 * n))
    K = np.zeros((3 * n, 3 * n))
    mass, inertia = np.zeros(n), np.zeros(n)
    parts = {"shaft_lat": [], "shaft_tor": [], "bearing": [], "mesh": []}
    for s, first in zip(system.shafts, system.shaft_first_node):
        E, G, rho = s.material.youngs_modulus, s.material.shear_modulus, s.material.density
        for j, (l, d) in enumerate(zip(s.segment_lengths, s.outer_diameters)):
            a, b = first - 1 + j, first + j
            I = math.pi * d**4 / 64
            m = rho * math.pi * d**2 / 4 * l
            mass[[a, b]] += m / 2
            inertia[[a, b]] += m * d**2 / 16
            kl, kt = 12 * E * I / l**3, G * 2 * I / l
            for c, k in ((0, kl), (1, kl), (2, kt)):
                e = np.zeros((3 * n, 3 * n))
                i1, i2 = 3 * a + c, 3 * b + c
                e[i1, i1] = e[i2, i2] = k
                e[i1, i2] = e[i2, i1] = -k
                parts["shaft_lat" if c < 2 else "shaft_tor"].append(e)
    for g in system.gears:
        mass[g.node - 1] += g.mass
        inertia[g.node - 1] += g.polar_inertia
    for brg in system.bearings:
        e = np.zeros((3 * n, 3 * n))
        i = 3 * (brg.node - 1)
        e[i, i], e[i + 1, i + 1] = brg.kx, brg.ky
        parts["bearing"].append(e)
    # mesh (MODEL.md section 5, `linear`): delta = (u_a - u_b) . n_d + sigma (r_ba theta_a + r_bb theta_b)
    mesh = system.meshes[0]
    ga, gb = system.gear(mesh.gear_a), system.gear(mesh.gear_b)
    alpha0 = ga.pressure_angle
    r_ba, r_bb = ga.module * ga.teeth / 2 * math.cos(alpha0), gb.module * gb.teeth / 2 * math.cos(alpha0)
    r_a, r_b = ga.module * ga.teeth / 2, gb.module * gb.teeth / 2
    r_ta, r_tb = r_a + ga.module, r_b + gb.module
    eps = (math.sqrt(r_ta**2 - r_ba**2) + math.sqrt(r_tb**2 - r_bb**2) - (r_a + r_b) * math.sin(alpha0)) / (
        math.pi * ga.module * math.cos(alpha0))  # fmt: skip
    k_mean = (eps - 1) * mesh.k_double + (2 - eps) * mesh.k_single
    g = np.zeros(3 * n)
    ia, ib = 3 * (ga.node - 1), 3 * (gb.node - 1)
    g[ia : ia + 2] = (math.sin(alpha0), math.cos(alpha0))  # sigma = +1, gamma0 = 0
    g[ib : ib + 2] = (-math.sin(alpha0), -math.cos(alpha0))
    g[ia + 2], g[ib + 2] = r_ba, r_bb
    parts["mesh"].append(k_mean * np.outer(g, g))
    for i in range(n):
        M[3 * i, 3 * i] = M[3 * i + 1, 3 * i + 1] = mass[i]
        M[3 * i + 2, 3 * i + 2] = inertia[i]
    K = sum(sum(v) for v in parts.values())
    return M, K, {k: sum(v) for k, v in parts.items()}


def test_small_system_against_a_hand_assembled_eigen_solution():
    system = small_system()
    M, K, parts = hand_matrices(system)
    lam, V = scipy.linalg.eigh(K, M)
    res = modal_analysis(system)
    f_hand = np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi)
    f = res.frequencies
    assert int(res.ds["rigid_body"].sum()) == 1 and res.ds["rigid_body"].values[0] == 1
    assert f[0] == 0.0 and f_hand[0] < 1e-3 * f_hand[1]
    np.testing.assert_allclose(f[1:], f_hand[1:], rtol=1e-7)
    assert len(f) == 18
    for m in range(1, 18):
        phi_hand = V[:, m]
        phi = res.shape(m + 1).ravel()  # node-major x, y, theta as in hand_matrices
        mac = (phi @ M @ phi_hand) ** 2 / ((phi @ M @ phi) * (phi_hand @ M @ phi_hand))
        assert mac == pytest.approx(1.0, abs=1e-8), m
        U = {k: 0.5 * phi_hand @ Ke @ phi_hand for k, Ke in parts.items()}
        total = sum(U.values())
        sel = res.ds.sel(mode=m + 1)
        assert float(sel["mesh_energy_fraction"]) == pytest.approx(U["mesh"] / total, abs=1e-7)
        assert float(sel["bearing_energy_fraction"]) == pytest.approx(U["bearing"] / total, abs=1e-7)
        assert float(sel["shaft_lateral_energy_fraction"]) == pytest.approx(U["shaft_lat"] / total, abs=1e-7)
        assert float(sel["shaft_torsional_energy_fraction"]) == pytest.approx(U["shaft_tor"] / total, abs=1e-7)
        assert abs(float(sel["geometric_energy_fraction"])) < 1e-7  # linear kinematics: K is the elements' sum
    # mass normalisation
    for m in (2, 5, 18):
        phi = res.shape(m).ravel()
        assert phi @ M @ phi == pytest.approx(1.0, rel=1e-9)


def rigid_gear_pair(k_single=2.4e8, k_double=4.3e8, eps=1.6) -> gr.System:
    """Gears whose inertia dominates, on light shafts, held laterally by very stiff bearings."""
    light = gr.Material(youngs_modulus=2.06e11, shear_modulus=7.92e10, density=1e-2)
    shafts = tuple(gr.Shaft.uniform(name, 2, 0.05, 0.02, material=light) for name in ("a", "b"))
    alpha0 = math.radians(20.0)
    gears = (
        gr.Gear("ga", 1, 25, 2e-3, alpha0, 20e-3, mass=0.31, polar_inertia=0.96e-4),
        gr.Gear("gb", 3, 30, 2e-3, alpha0, 20e-3, mass=0.44, polar_inertia=2.0e-4),
    )
    bearings = (gr.Bearing(1, 1e13, 1e13), gr.Bearing(3, 1e13, 1e13))
    meshes = (gr.Mesh("ga", "gb", k_single=k_single, k_double=k_double, contact_ratio=eps, kinematics="involute"),)
    drive = gr.Drive(input_node=1, input_speed=gr.rpm(2000.0), input_torque=50.0, output_node=3)
    return gr.System(shafts, gears, bearings, meshes, drive, gravity=0.0, name="rigid pair")


def test_rigid_gear_pair_torsional_frequency_is_analytic():
    system = rigid_gear_pair()
    res = modal_analysis(system)
    ga, gb = system.gears
    k = 0.6 * 4.3e8 + 0.4 * 2.4e8
    ratio = ga.base_radius**2 / ga.polar_inertia + gb.base_radius**2 / gb.polar_inertia
    f_exact = math.sqrt(k * ratio) / (2 * math.pi)
    df = res.to_dataframe()
    mesh_mode = df.loc[df["mesh_energy_fraction"].idxmax()]
    assert mesh_mode["mesh_energy_fraction"] > 0.999
    assert mesh_mode["frequency_hz"] == pytest.approx(f_exact, rel=1e-4)
    assert mesh_mode["torsional_kinetic_fraction"] > 0.999


@pytest.mark.parametrize("kinematics", ["linear", "involute"])
def test_paper_frequencies_match_the_reference(kinematics):
    res = modal_analysis(gr.presets.paper(kinematics=kinematics))
    f = res.elastic.frequencies
    ref = [2376.3, 2747.8, 2907.4, 3030.9, 4783.6, 4948.1, 5894.7, 6213.1]
    rtol = 2e-5 if kinematics == "linear" else 5e-4  # involute: preload stiffening, +-0.03 %
    np.testing.assert_allclose(f[:8], ref, rtol=rtol)
    assert f[-1] == pytest.approx(29960, rel=1e-4)
    assert res.frequencies[0] == 0.0 and res.ds["rigid_body"].values[0] == 1


@pytest.mark.parametrize("kinematics", ["linear", "involute", "paper"])
def test_energy_fractions_add_up_to_one(kinematics):
    res = modal_analysis(gr.presets.paper(kinematics=kinematics))
    df = res.to_dataframe()
    el = df[~df["rigid_body"]]
    total = el["mesh_energy_fraction"] + el["shaft_energy_fraction"] + el["bearing_energy_fraction"]
    np.testing.assert_allclose(total, 1.0, atol=1e-12)
    np.testing.assert_allclose(el["shaft_lateral_energy_fraction"] + el["shaft_torsional_energy_fraction"],
                               el["shaft_energy_fraction"], atol=1e-12)  # fmt: skip
    assert ((el[["mesh_energy_fraction", "shaft_energy_fraction", "bearing_energy_fraction"]] >= -1e-12).all()).all()
    rigid = df[df["rigid_body"]]
    assert len(rigid) == 1 and rigid[["mesh_energy_fraction", "shaft_energy_fraction"]].isna().all().all()
    # per-element shares add up to the totals
    ds = res.ds.sel(mode=res.ds["rigid_body"] == 0)
    np.testing.assert_allclose(ds["mesh_energy"].sum("mesh"), ds["mesh_energy_fraction"], atol=1e-12)
    np.testing.assert_allclose(ds["bearing_energy"].sum("bearing"), ds["bearing_energy_fraction"], atol=1e-12)
    assert res.ds.attrs["stiffness_symmetric"] == (0 if kinematics == "paper" else 1)


def test_paper_mode_characters():
    """The lowest modes are lateral; the gear pair's mesh mode is near 11.6 kHz (linear)."""
    df = modal_analysis(gr.presets.paper(kinematics="linear")).to_dataframe()
    first = df.iloc[1]
    assert first["frequency_hz"] == pytest.approx(2376.3, abs=0.05)
    assert first["shaft_energy_fraction"] == pytest.approx(0.768, abs=1e-3)
    assert first["mesh_energy_fraction"] == pytest.approx(0.0267, abs=1e-3)
    # modes 3 and 5 move perpendicular to the line of action only: no mesh strain energy, no torsion
    for i in (2, 4):
        assert df.iloc[i]["mesh_energy_fraction"] < 1e-9 and df.iloc[i]["torsional_kinetic_fraction"] < 1e-9
    top = df.loc[df["mesh_energy_fraction"].idxmax()]
    assert top["frequency_hz"] == pytest.approx(11562.7, rel=1e-4) and top["mesh_energy_fraction"] > 0.5


def test_speed_drive_has_no_rigid_body_mode():
    base = gr.presets.paper(kinematics="linear")
    system = replace(base, drive=replace(base.drive, law="speed"))
    res = modal_analysis(system)
    assert int(res.ds["rigid_body"].sum()) == 0 and len(res.frequencies) == 59
    assert np.all(res.ds["shape_theta"].sel(node=1).values == 0.0)
    assert np.all(res.frequencies > 100)


def test_modal_result_files_and_plot(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    res = modal_analysis(gr.presets.paper(kinematics="linear"))
    df = res.to_dataframe()
    for col in ("mode", "frequency_hz", "mesh_energy_fraction", "shaft_energy_fraction", "bearing_energy_fraction"):
        assert col in df.columns
    csv = res.to_csv(tmp_path / "modes.csv")
    import pandas as pd

    back = pd.read_csv(csv)
    np.testing.assert_allclose(back["frequency_hz"], df["frequency_hz"], rtol=1e-12)
    nc = res.save(tmp_path / "modes.nc")
    again = load(nc)
    assert isinstance(again, ModalResult)
    np.testing.assert_array_equal(again.ds["shape_x"].values, res.ds["shape_x"].values)
    assert ModalResult.load(nc).ds.attrs["analysis"] == "modes"
    with pytest.raises(ValueError):
        CampbellResult.load(nc)
    fig = res.plot(mode=[2, 6])
    assert len(fig.axes) == 4
    assert len(res.plot().axes) == 8  # default: the first four elastic modes
    with pytest.raises(ValueError):
        res.plot(mode=99)
    assert not list(tmp_path.glob(".*")), "temporary files left behind"


# ---------------------------------------------------------------------- Campbell
def test_campbell_frequencies_and_crossings():
    system = gr.presets.paper(kinematics="linear")
    speeds = np.linspace(gr.rpm(500), gr.rpm(6500), 13)
    res = campbell_diagram(system, speeds, mesh_harmonics=2)
    F = res.ds["frequency"].values
    # chain shafts, no gyroscopics: the same frequencies at every speed
    np.testing.assert_allclose(F, np.broadcast_to(F[0], F.shape), rtol=1e-9)
    assert res.ds["mode"].values[0] == 2  # numbered as by modal_analysis (mode 1 is the rigid body)
    f2 = F[0, 0]
    cross = res.crossings
    row = cross[(cross.excitation == "f_m") & (cross["mode"] == 2)].iloc[0]
    # f_m = 25 f_in crosses mode 2 at omega = 2 pi f_2 / 25
    assert row.speed_rad_s == pytest.approx(2 * math.pi * f2 / 25, rel=1e-9)
    assert row.speed_rpm == pytest.approx(5703.2, abs=0.1)
    assert row.frequency_hz == pytest.approx(f2, rel=1e-9)
    row = cross[(cross.excitation == "2f_m") & (cross["mode"] == 2)].iloc[0]
    assert row.speed_rpm == pytest.approx(5703.2 / 2, abs=0.1)
    assert list(cross.columns) == ["excitation", "order", "mode", "speed_rad_s", "speed_rpm", "frequency_hz"]
    assert np.all(np.diff(cross.speed_rad_s) >= 0)
    orders = dict(zip(res.ds["excitation"].values, res.ds["excitation_order"].values))
    assert orders == pytest.approx({"f_m": 25.0, "2f_m": 50.0, "1x pinion_shaft": 1.0, "1x gear_shaft": 25 / 30})


def test_campbell_files_and_refusals(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    system = gr.presets.paper(kinematics="linear")
    res = campbell_diagram(system, [gr.rpm(1000), gr.rpm(3000), gr.rpm(6000)])
    df = res.to_dataframe()
    assert list(df.columns) == ["speed_rad_s", "speed_rpm", "mode", "frequency_hz", "damping_ratio", "whirl",
                                "damped_frequency_hz", "log_decrement"] and len(df) == 3 * 59  # fmt: skip
    back = load(res.save(tmp_path / "c.nc"))
    assert isinstance(back, CampbellResult)
    assert back.crossings.equals(res.crossings)
    res.crossings_to_csv(tmp_path / "x.csv")
    ax = res.plot(f_max=8000)
    assert ax.get_ylim()[1] == 8000
    for bad in ([gr.rpm(1000)], [gr.rpm(2000), gr.rpm(1000)], [0.0, 100.0]):
        with pytest.raises(gr.ConfigError):
            campbell_diagram(system, bad)
