"""Damped complex modes, whirl and the gyroscopic Campbell diagram (gearrotor.analysis.damped,
.campbell), against answers the package does not produce:

- a damped oscillator, lambda = -zeta omega +/- i omega sqrt(1 - zeta^2), and its logarithmic
  decrement 2 pi zeta / sqrt(1 - zeta^2);
- an isotropic 2-DOF system with a skew-symmetric velocity coupling g, whose frequencies are
  (sqrt(g^2 + 4k) -/+ g) / 2 with circular orbits turning counter-clockwise / clockwise (derived
  in ``test_skew_coupling_splits_into_circular_whirls``);
- a disk of diametral inertia I_d and polar inertia I_p at mid-span of a light pinned-pinned
  Euler-Bernoulli shaft: its conical modes I_d w^2 -/+ I_p Omega w - k_psi = 0 with
  k_psi = 1 / (L / (12 E I) + 2 / (k_b L^2)) (the shaft's centre-moment stiffness in series with
  the bearings), forward and backward;
- the paper-fe preset at 30000 rpm: the numbers of issue 8 (the system's linearised matrices
  1916.8 / 2019.5 Hz; ROSS 2.3.0 gives 1915.9 / 2018.4 Hz for the same system).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import gearrotor as gr
from gearrotor.analysis import campbell_diagram
from gearrotor.analysis.damped import complex_modes, damped_modal_analysis, mac, match, whirl


# ---------------------------------------------------------------------- closed forms
def test_damped_oscillator():
    m, k, zeta = 2.0, 8.0e4, 0.05
    w = math.sqrt(k / m)
    cm = complex_modes(np.array([[m]]), np.array([[2 * zeta * w * m]]), np.array([[k]]))
    assert cm.eigenvalues.size == 1 and cm.n_rigid == 0
    assert cm.damped_frequency[0] == pytest.approx(w * math.sqrt(1 - zeta**2), rel=1e-12)
    assert cm.natural_frequency[0] == pytest.approx(w, rel=1e-12)
    assert cm.damping_ratio[0] == pytest.approx(zeta, rel=1e-10)
    assert cm.log_decrement[0] == pytest.approx(2 * math.pi * zeta / math.sqrt(1 - zeta**2), rel=1e-10)
    assert abs(np.conj(cm.shapes[:, 0]) @ (m * cm.shapes[:, 0]) - 1) < 1e-12  # mass-normalised
    # overdamped: no oscillating mode, counted as such
    over = complex_modes(np.array([[m]]), np.array([[3 * w * m]]), np.array([[k]]))
    assert over.eigenvalues.size == 0 and over.n_overdamped == 2


def test_skew_coupling_splits_into_circular_whirls():
    """x'' - g y' + k x = 0, y'' + g x' + k y = 0. With x = e^{i w t}, y = a e^{i w t}:
    k - w^2 = i w g a and a (k - w^2) = -i w g, so (k - w^2)^2 = w^2 g^2: k - w^2 = +w g gives
    the lower root w = (sqrt(g^2 + 4k) - g)/2 with a = -i (x = cos, y = sin: counter-clockwise),
    k - w^2 = -w g the upper root (sqrt(g^2 + 4k) + g)/2 with a = +i (clockwise)."""
    k, g = 1.0e6, 300.0
    M, C, K = np.eye(2), g * np.array([[0.0, -1.0], [1.0, 0.0]]), k * np.eye(2)
    cm = complex_modes(M, C, K)
    root = math.sqrt(g * g + 4 * k)
    np.testing.assert_allclose(cm.damped_frequency, [(root - g) / 2, (root + g) / 2], rtol=1e-12)
    np.testing.assert_allclose(cm.damping_ratio, 0.0, atol=1e-12)
    dof = np.array([[0, 1, 0]])
    ratio, labels = whirl(cm.shapes, M, dof, np.array([1.0]))
    np.testing.assert_allclose(ratio, [1.0, -1.0], atol=1e-12)
    assert labels == ["forward", "backward"]
    ratio, labels = whirl(cm.shapes, M, dof, np.array([-1.0]))  # the other spin: the names swap
    assert labels == ["backward", "forward"]
    # a planar mode has no sense of rotation; a mode without lateral motion is torsional
    planar = np.array([[1.0], [0.5], [0.0]], dtype=complex)
    assert whirl(planar, np.eye(3), np.array([[0, 1, 2]]), np.array([1.0]))[1] == ["none"]
    tors = np.array([[0.0], [0.0], [1.0]], dtype=complex)
    assert whirl(tors, np.eye(3), np.array([[0, 1, 2]]), np.array([1.0]))[1] == ["torsional"]


def test_mac_and_matching():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(6, 3)) + 1j * rng.normal(size=(6, 3))
    B = A[:, [2, 0, 1]] * np.array([2.0, -1j, 0.5])  # permuted and rescaled: the same shapes
    assert np.allclose(np.diag(mac(A, A)), 1.0)
    assert np.allclose(mac(A, B)[[0, 1, 2], [1, 2, 0]], 1.0)
    assert list(match(A, B)) == [1, 2, 0]


def disk_on_pinned_shaft(speed: float, i_d: float = 0.08, i_p: float = 0.10):
    E, L, d, kb = 2.06e11, 0.6, 0.03, 1e13
    light = gr.Material(E, 7.92e10, 7850e-6)
    shaft = gr.Shaft.uniform("s", 5, L, d, material=light, model="fe", beam_theory="euler-bernoulli",
                             fe_damping="none", damping_coefficient=0.0)  # fmt: skip
    system = gr.System((shaft,), (), (gr.Bearing(1, kb, kb), gr.Bearing(5, kb, kb)), (),
                       gr.Drive(input_node=1, input_speed=speed), disks=(gr.Disk(3, 10.0, i_p, "disk", i_d),),
                       gravity=0.0)  # fmt: skip
    inertia = math.pi * d**4 / 64
    k_psi = 1.0 / (L / (12 * E * inertia) + 2.0 / (kb * L * L))
    return system, k_psi


def test_conical_whirl_of_a_disk_with_its_diametral_inertia():
    i_d, i_p = 0.08, 0.10  # I_d != I_p / 2: the disk's own diametral inertia is used
    for speed in (1e-6, 1000.0, 3000.0):
        system, k_psi = disk_on_pinned_shaft(speed, i_d, i_p)
        df = damped_modal_analysis(system).to_dataframe()
        root = math.sqrt((i_p * speed) ** 2 + 4 * i_d * k_psi)
        fwd, bwd = (root + i_p * speed) / (2 * i_d), (root - i_p * speed) / (2 * i_d)
        for w, sense in ((fwd, "forward"), (bwd, "backward")):
            row = df.iloc[np.argmin(np.abs(df.angular_frequency_rad_s - w))]
            assert row.angular_frequency_rad_s == pytest.approx(w, rel=2e-5)
            if speed > 1:
                assert row.whirl == sense and abs(abs(row.whirl_ratio) - 1) < 1e-6
    # the default diametral inertia is I_p / 2
    system, k_psi = disk_on_pinned_shaft(1e-6, None, i_p)
    df = damped_modal_analysis(system).to_dataframe()
    w = math.sqrt(k_psi / (i_p / 2))
    assert np.min(np.abs(df.angular_frequency_rad_s / w - 1)) < 2e-5


# ---------------------------------------------------------------------- paper-fe (issue 8)
@pytest.fixture(scope="module")
def paper_fe_campbell():
    return campbell_diagram(gr.presets.paper_fe(kinematics="linear"), gr.rpm(np.array([100.0, 15000.0, 30000.0])))


def test_paper_fe_pair_splits_with_the_speed(paper_fe_campbell):
    res = paper_fe_campbell
    F = res.ds["frequency"].values
    band = np.sort(F[-1][(F[-1] > 1800) & (F[-1] < 2100)])
    # issue 8: 1916.8 / 2019.5 Hz from the linearised matrices; ROSS 2.3.0 1915.9 / 2018.4 Hz
    assert band[0] == pytest.approx(1916.8, rel=5e-3) and band[1] == pytest.approx(2019.5, rel=5e-3)
    assert band[0] == pytest.approx(1915.9, rel=5e-3) and band[1] == pytest.approx(2018.4, rel=5e-3)
    # at 100 rpm the pairs are (nearly) degenerate: 1984.3/1984.7 and 2061.8/2062.1 Hz
    f0 = np.sort(F[0][(F[0] > 1900) & (F[0] < 2100)])
    assert np.ptp(f0[:2]) < 1.0 and np.ptp(f0[2:4]) < 1.0 and f0[2] - f0[1] > 50
    # tracked by MAC: of the 1984 Hz pair the backward mode falls to 1916.8 Hz and the forward
    # one rises (to 2050.6 Hz, crossing the falling backward mode of the 2062 Hz pair, 2019.5 Hz)
    W = res.ds["whirl"].values
    pair = np.flatnonzero(np.abs(F[0] - 1984.5) < 1.0)
    assert pair.size == 2
    fall, rise = sorted(pair, key=lambda m: F[-1, m])
    assert F[-1, fall] == pytest.approx(1916.8, rel=5e-3) and W[-1, fall] == "backward"
    assert F[-1, rise] == pytest.approx(2050.6, rel=5e-3) and W[-1, rise] == "forward"
    assert np.all(np.diff(F[:, fall]) < 0) and np.all(np.diff(F[:, rise]) > 0)


def test_forward_modes_rise_and_backward_modes_fall(paper_fe_campbell):
    """Gyroscopic stiffening: the physics the whirl labels must agree with."""
    F = paper_fe_campbell.ds["frequency"].values
    W = paper_fe_campbell.ds["whirl"].values
    change = (F[-1] - F[0]) / F[0]
    moving = np.abs(change) > 1e-3
    assert moving.sum() >= 20
    for m in np.flatnonzero(moving):
        assert W[-1, m] in ("forward", "backward")
        assert (change[m] > 0) == (W[-1, m] == "forward"), (m, F[:, m], W[:, m])


def test_campbell_damping_columns(paper_fe_campbell, tmp_path):
    df = paper_fe_campbell.to_dataframe()
    assert {"damping_ratio", "whirl", "damped_frequency_hz", "log_decrement"} <= set(df.columns)
    assert np.all(df.damping_ratio > 0)  # damped and not destabilised (linear kinematics: no circulatory terms)
    zeta = df.damping_ratio.to_numpy()
    np.testing.assert_allclose(df.log_decrement, 2 * np.pi * zeta / np.sqrt(1 - zeta**2), rtol=1e-9)
    back = gr.analysis.load(paper_fe_campbell.save(tmp_path / "c.nc"))
    pd.testing.assert_frame_equal(back.to_dataframe(), df)
    import matplotlib

    matplotlib.use("Agg")
    ax = paper_fe_campbell.plot(f_max=3000)
    labels = {c.get_label() for c in ax.collections}
    assert {"forward whirl", "backward whirl"} <= labels


def test_damped_modes_of_the_chain_paper_system():
    """No gyroscopics: the undamped frequencies are modal_analysis's; planar modes have no whirl."""
    system = gr.presets.paper(kinematics="linear")
    dm = damped_modal_analysis(system).to_dataframe()
    um = gr.analysis.modal_analysis(system).elastic.to_dataframe()
    np.testing.assert_allclose(dm.undamped_frequency_hz, um.frequency_hz, rtol=1e-8)
    assert list(dm["mode"]) == list(um["mode"])
    assert set(dm.whirl) <= {"none", "torsional"}
    assert np.all(dm.damping_ratio > 0)


def test_damped_modal_result_files(tmp_path):
    system, _ = disk_on_pinned_shaft(1000.0)
    res = damped_modal_analysis(system)
    back = gr.analysis.load(res.save(tmp_path / "d.nc"))
    assert isinstance(back, gr.analysis.DampedModalResult)
    pd.testing.assert_frame_equal(back.to_dataframe(), res.to_dataframe())
    mode = int(res.ds["mode"].values[2])
    np.testing.assert_array_equal(back.shape(mode), res.shape(mode))
    assert np.iscomplexobj(res.shape(mode)) and res.shape(mode).shape == (system.n_nodes, 3)
    res.to_csv(tmp_path / "d.csv")
    assert list(pd.read_csv(tmp_path / "d.csv").columns)[:3] == ["mode", "undamped_frequency_hz", "frequency_hz"]
