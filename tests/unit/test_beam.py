"""Beam finite-element shaft model (gearrotor.fe), against answers the package does not produce.

- the element matrices against a quadrature, written here, of the Timoshenko interdependent
  shape functions (Friswell, Penny, Garvey & Lees, Dynamics of Rotating Machines, 2010, §5.4);
- natural frequencies against the closed forms of Euler-Bernoulli beams (pinned-pinned
  (n pi / L)^2 sqrt(EI / rho A); free-free beta_n L = 4.7300, 7.8532, 10.9956) and Timoshenko's
  pinned-pinned frequency equation (and its Rayleigh and shear-only reductions);
- static deflections P L^3 / (48 E I) + P L / (4 kappa G A) and a stepped hollow cantilever by
  the unit-load method;
- MODEL.md §12 B6: the 12EI/l^3 chain (built here) at about 4959 Hz against 566 / 2264 / 5099 Hz;
- gyroscopics: an overhung disc on a massless cantilever (its 2-DOF characteristic equation
  derived below) and a spinning pinned-pinned Rayleigh shaft (closed form derived below);
- torsion: (2n - 1) pi / (2L) sqrt(G / rho) fixed-free, n pi / L sqrt(G / rho) free-free;
- the bow as nodal displacements and slopes: the chain's nodal values, and Rayleigh quotients
  of the half and full sine equal to the first and second pinned-pinned eigenvalues.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

import gearrotor as gr
from gearrotor import fe
from gearrotor.model.bow import bow_shape

E, G_MOD, RHO = 2.06e11, 7.92e10, 7850.0
STEEL = gr.Material(youngs_modulus=E, shear_modulus=G_MOD, density=RHO)
NU = E / (2 * G_MOD) - 1
PINNED_PINNED = {0: fe.Support.PINNED, -1: fe.Support.PINNED}


def section(d, di=0.0):
    """A, I of a hollow circle, written out here."""
    return math.pi * (d * d - di * di) / 4, math.pi * (d**4 - di**4) / 64


def kappa_hutchinson(nu, d, di=0.0):
    """Hutchinson (2001) for a hollow circle, as tabulated (e.g. Wikipedia, Timoshenko beam theory)."""
    a, b = d / 2, di / 2
    num = 6 * (a * a + b * b) ** 2 * (1 + nu) ** 2
    den = (7 * a**4 + 34 * a * a * b * b + 7 * b**4 + nu * (12 * a**4 + 48 * a * a * b * b + 12 * b**4)
           + nu**2 * (4 * a**4 + 16 * a * a * b * b + 4 * b**4))  # fmt: skip
    return num / den


# ---------------------------------------------------------------------- element matrices
def timoshenko_shape_functions(x, l, phi):
    """w = N q, psi = Nr q, and dw/dz, dpsi/dz at xi = x, for q = (w1, psi1, w2, psi2)."""
    p = 1 + phi
    n = np.array([1 - 3 * x**2 + 2 * x**3 + phi * (1 - x), l * (x - 2 * x**2 + x**3 + phi * (x - x**2) / 2),
                  3 * x**2 - 2 * x**3 + phi * x, l * (-(x**2) + x**3 + phi * (x**2 - x) / 2)]) / p  # fmt: skip
    nr = np.array([6 * (x**2 - x) / l, 1 - 4 * x + 3 * x**2 + phi * (1 - x), -6 * (x**2 - x) / l,
                   -2 * x + 3 * x**2 + phi * x]) / p  # fmt: skip
    dn = np.array([(-6 * x + 6 * x**2 - phi) / l, 1 - 4 * x + 3 * x**2 + phi * (1 - 2 * x) / 2,
                   (6 * x - 6 * x**2 + phi) / l, -2 * x + 3 * x**2 + phi * (2 * x - 1) / 2]) / p  # fmt: skip
    dnr = np.array([6 * (2 * x - 1) / l, -4 + 6 * x - phi, -6 * (2 * x - 1) / l, -2 + 6 * x + phi]) / (p * l)
    return n, nr, dn, dnr


@pytest.mark.parametrize("di", [0.0, 0.025])
@pytest.mark.parametrize("length", [0.01, 0.05, 0.3])
def test_element_matrices_are_the_integrals_of_the_shape_functions(length, di):
    d = 0.04
    model = fe.TIMOSHENKO
    area, inertia = section(d, di)
    kappa = kappa_hutchinson(NU, d, di)
    phi = 12 * E * inertia / (kappa * G_MOD * area * length**2)
    xg, wg = np.polynomial.legendre.leggauss(6)
    xg, wg = (xg + 1) / 2, wg / 2
    mt, mr, kb = np.zeros((4, 4)), np.zeros((4, 4)), np.zeros((4, 4))
    for x, w in zip(xg, wg):
        n, nr, dn, dnr = timoshenko_shape_functions(x, length, phi)
        gamma = dn - nr  # shear strain, constant along the element
        mt += w * length * RHO * area * np.outer(n, n)
        mr += w * length * RHO * inertia * np.outer(nr, nr)
        kb += w * length * (E * inertia * np.outer(dnr, dnr) + kappa * G_MOD * area * np.outer(gamma, gamma))
    k = fe.element_stiffness(length, d, di, STEEL, model)
    m = fe.element_mass(length, d, di, STEEL, model)
    g = fe.element_gyroscopic(length, d, di, STEEL, model, speed=1.0)
    px, py, tor = [0, 1, 5, 6], [2, 3, 7, 8], [4, 9]
    for plane in (px, py):
        np.testing.assert_allclose(k[np.ix_(plane, plane)], kb, rtol=1e-12, atol=1e-12 * abs(kb).max())
        np.testing.assert_allclose(m[np.ix_(plane, plane)], mt + mr, rtol=1e-12, atol=1e-12 * abs(mt).max())
    # the gyroscopic coupling is the rotary inertia with rho J = 2 rho I, x rows / y columns
    np.testing.assert_allclose(g[np.ix_(px, py)], 2 * mr, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(g, -g.T, atol=0)
    np.testing.assert_allclose(k, k.T, atol=0)
    np.testing.assert_allclose(m, m.T, atol=0)
    jp = 2 * inertia
    np.testing.assert_allclose(k[np.ix_(tor, tor)], G_MOD * jp / length * np.array([[1, -1], [-1, 1]]), rtol=1e-12)
    np.testing.assert_allclose(m[np.ix_(tor, tor)], RHO * jp * length / 6 * np.array([[2, 1], [1, 2]]), rtol=1e-12)
    # the planes do not couple in K and M
    assert not np.any(k[np.ix_(px, py)]) and not np.any(m[np.ix_(px, py)])


def test_shear_and_rotary_inertia_switch_off():
    d, l = 0.04, 0.05
    eb = fe.element_mass(l, d, 0.0, STEEL, fe.EULER_BERNOULLI)
    rho_a_l = RHO * section(d)[0] * l
    consistent = rho_a_l / 420 * np.array([[156, 22 * l, 54, -13 * l], [22 * l, 4 * l * l, 13 * l, -3 * l * l],
                                           [54, 13 * l, 156, -22 * l], [-13 * l, -3 * l * l, -22 * l, 4 * l * l]])  # fmt: skip
    np.testing.assert_allclose(eb[np.ix_([0, 1, 5, 6], [0, 1, 5, 6])], consistent, rtol=1e-12)
    ei = E * section(d)[1]
    k_eb = fe.element_stiffness(l, d, 0.0, STEEL, fe.EULER_BERNOULLI)
    assert k_eb[0, 0] == pytest.approx(12 * ei / l**3, rel=1e-12)
    assert k_eb[1, 1] == pytest.approx(4 * ei / l, rel=1e-12)
    assert not np.any(fe.element_gyroscopic(l, d, 0.0, STEEL, fe.EULER_BERNOULLI))


def test_shear_coefficients():
    assert fe.hutchinson(0.3, 0.02) == pytest.approx(6 * 1.3**2 / (7 + 12 * 0.3 + 4 * 0.09), rel=1e-12)
    assert fe.cowper(0.3, 0.02) == pytest.approx(6 * 1.3 / (7 + 6 * 0.3), rel=1e-12)
    assert fe.hutchinson(0.3, 0.05, 0.03) == pytest.approx(kappa_hutchinson(0.3, 0.05, 0.03), rel=1e-12)
    # thin-walled tube limits: Hutchinson (1 + nu) / (2 + nu), Cowper 2 (1 + nu) / (4 + 3 nu)
    assert fe.hutchinson(0.3, 1.0, 1 - 1e-9) == pytest.approx(1.3 / 2.3, rel=1e-6)
    assert fe.cowper(0.3, 1.0, 1 - 1e-9) == pytest.approx(2.6 / 4.9, rel=1e-6)
    assert fe.poisson_ratio(STEEL) == pytest.approx(NU)
    assert fe.BeamModel(shear_coefficient=5 / 6).kappa(STEEL, 0.02, 0.0) == 5 / 6


def test_free_shaft_stiffness_has_the_five_rigid_body_modes():
    shaft = gr.Shaft("s", (0.03, 0.05, 0.04), (0.03, 0.04, 0.02), (0.0, 0.01, 0.0), STEEL)
    m = fe.assemble_shaft(shaft, fe.TIMOSHENKO, elements_per_segment=2)
    n = m.n_nodes
    rigid = np.zeros((5, m.n_dof))
    for i, z in enumerate(m.z):
        rigid[0, 5 * i + fe.UX] = 1.0
        rigid[1, 5 * i + fe.UY] = 1.0
        rigid[2, [5 * i + fe.UX, 5 * i + fe.PSIX]] = z, 1.0
        rigid[3, [5 * i + fe.UY, 5 * i + fe.PSIY]] = z, 1.0
        rigid[4, 5 * i + fe.THETA] = 1.0
    assert np.abs(m.K @ rigid.T).max() < 1e-6 * np.abs(m.K).max()
    assert np.linalg.matrix_rank(m.K, tol=1e-9 * np.abs(m.K).max()) == 5 * n - 5
    assert np.all(np.linalg.eigvalsh(m.M) > 0)
    # total mass and polar inertia
    lengths, d, di = np.array(shaft.segment_lengths), np.array(shaft.outer_diameters), np.array(shaft.inner_diameters)
    mass = np.sum(RHO * math.pi * (d**2 - di**2) / 4 * lengths)
    assert rigid[0] @ m.M @ rigid[0] == pytest.approx(mass, rel=1e-12)
    assert rigid[4] @ m.M @ rigid[4] == pytest.approx(np.sum(RHO * math.pi * (d**4 - di**4) / 32 * lengths), rel=1e-12)
    M, K, G = m
    assert M is m.M and K is m.K and G is m.G
    np.testing.assert_array_equal(m.shaft_nodes, [0, 2, 4, 6])


# ---------------------------------------------------------------------- Euler-Bernoulli closed forms
@pytest.mark.parametrize("di", [0.0, 0.012])
def test_pinned_pinned_frequencies_against_euler_bernoulli(di):
    L, d = 0.4, 0.02
    area, inertia = section(d, di)
    r = fe.beam_modes(fe.assemble_shaft(gr.Shaft.uniform("s", 9, L, d, di, STEEL), fe.EULER_BERNOULLI), PINNED_PINNED)
    f = r.lateral_frequencies
    exact = np.array(
        [(n * math.pi / L) ** 2 * math.sqrt(E * inertia / (RHO * area)) / (2 * math.pi) for n in (1, 2, 3)]
    )
    np.testing.assert_allclose(f[0:6:2], exact, rtol=5e-3)
    np.testing.assert_allclose(f[1:6:2], exact, rtol=5e-3)
    # 8 cubic elements: the error grows with the mode and is far inside 0.5 % (0.00 / 0.02 / 0.14 %)
    err = f[0:6:2] / exact - 1
    assert np.all(err > 0) and np.all(np.diff(err) > 0) and err[2] < 2e-3


def test_free_free_frequencies_against_euler_bernoulli():
    L, d = 0.5, 0.03
    area, inertia = section(d)
    r = fe.beam_modes(fe.assemble_shaft(gr.Shaft.uniform("s", 9, L, d, material=STEEL), fe.EULER_BERNOULLI))
    assert np.count_nonzero(r.rigid) == 5  # 2 translations, 2 tilts, 1 rotation
    beta_l = np.array([4.730040745, 7.853204624, 10.99560784])
    exact = beta_l**2 / L**2 * math.sqrt(E * inertia / (RHO * area)) / (2 * math.pi)
    f = r.lateral_frequencies
    np.testing.assert_allclose(f[0:6:2], exact, rtol=5e-3)
    np.testing.assert_allclose(f[1:6:2], exact, rtol=5e-3)


def test_point_mass_on_a_light_pinned_shaft():
    """48 E I / L^3 at mid-span, with Rayleigh's 17/35 of the shaft mass (exact to O((m_s/m)^2))."""
    L, d, m = 0.3, 0.02, 2.0
    light = gr.Material(E, G_MOD, RHO * 1e-3)
    shaft = fe.add_disk(fe.assemble_shaft(gr.Shaft.uniform("s", 5, L, d, material=light), fe.EULER_BERNOULLI), 2, m)
    f = fe.beam_modes(shaft, PINNED_PINNED).lateral_frequencies[0]
    m_shaft = light.density * section(d)[0] * L
    assert f == pytest.approx(math.sqrt(48 * E * section(d)[1] / ((m + 17 / 35 * m_shaft) * L**3)) / (2 * math.pi),
                              rel=1e-7)  # fmt: skip


def test_stiff_bearings_act_as_pins():
    L, d = 0.4, 0.02
    m = fe.assemble_shaft(gr.Shaft.uniform("s", 9, L, d, material=STEEL), fe.TIMOSHENKO)
    pinned = fe.beam_modes(m, PINNED_PINNED).lateral_frequencies[:6]
    on_bearings = fe.add_bearing(fe.add_bearing(m, 0, 1e13, 1e13), -1, 1e13, 1e13)
    np.testing.assert_allclose(fe.beam_modes(on_bearings).lateral_frequencies[:6], pinned, rtol=1e-4)
    # soft anisotropic bearings: the rigid shaft bounces at sqrt(2k/m) and rocks at
    # sqrt(2k (L/2)^2 / J_d), J_d = m L^2 / 12 + m d^2 / 16 (rotary inertia), in x and in y
    kx, ky = 10.0, 40.0
    soft = fe.add_bearing(fe.add_bearing(m, 0, kx, ky), -1, kx, ky)
    mass = RHO * section(d)[0] * L
    j_d = mass * L**2 / 12 + mass * d**2 / 16
    expected = np.sort([math.sqrt(2 * k * c) / (2 * math.pi) for k in (kx, ky) for c in (1 / mass, L**2 / 4 / j_d)])
    np.testing.assert_allclose(fe.beam_modes(soft).lateral_frequencies[:4], expected, rtol=1e-4)


# ---------------------------------------------------------------------- Timoshenko
def timoshenko_pinned(n, L, d, shear=True, rotary=True):
    """Lowest root of Timoshenko's pinned-pinned frequency equation for w = W sin kz, psi = Psi cos kz.

    det [[kGA k^2 - rho A w^2, -kGA k], [-kGA k, EI k^2 + kGA - rho I w^2]] = 0, i.e.
    (rho A rho I / kGA) w^4 - (rho A + rho I k^2 + rho A EI k^2 / kGA) w^2 + EI k^4 = 0, with the
    rho I terms dropped without rotary inertia and the 1/kGA terms without shear (Hz).
    """
    area, inertia = section(d)
    k = n * math.pi / L
    rho_i = RHO * inertia if rotary else 0.0
    flex = E * inertia / (kappa_hutchinson(NU, d) * G_MOD * area) if shear else 0.0
    coeffs = [RHO * area * rho_i * flex / (E * inertia), -(RHO * area + rho_i * k * k + RHO * area * flex * k * k),
              E * inertia * k**4]  # fmt: skip
    w2 = np.roots(coeffs) if coeffs[0] else np.array([-coeffs[2] / coeffs[1]])
    return math.sqrt(min(w2[w2 > 0])) / (2 * math.pi)


@pytest.mark.parametrize(
    "model, shear, rotary",
    [
        (fe.TIMOSHENKO, True, True),
        (fe.RAYLEIGH, False, True),
        (fe.BeamModel(rotary_inertia=False), True, False),
        (fe.EULER_BERNOULLI, False, False),
    ],
    ids=["timoshenko", "rayleigh", "shear-only", "euler-bernoulli"],
)
def test_short_thick_shaft_against_timoshenko_frequency_equation(model, shear, rotary):
    """Modes 1-4 of a pinned shaft with L/d = 4, and the order of convergence in the element size.

    With shear the consistent mass of the interdependent element converges at second order
    (its shape functions tend to linear ones as Phi ~ 1/l^2 grows), without shear at fourth.
    """
    L, d = 0.2, 0.05
    exact = np.array([timoshenko_pinned(n, L, d, shear, rotary) for n in (1, 2, 3, 4)])
    errors = []
    for n_el in (20, 40):
        shaft = gr.Shaft.uniform("s", n_el + 1, L, d, material=STEEL)
        errors.append(
            fe.beam_modes(fe.assemble_shaft(shaft, model), PINNED_PINNED).lateral_frequencies[0:8:2] / exact - 1
        )
    np.testing.assert_allclose(errors[1], 0, atol=3e-3)
    assert np.all(errors[1] > 0)  # from above
    order = np.log2(errors[0] / errors[1])
    np.testing.assert_allclose(order, 2 if shear else 4, atol=0.1)


def test_shear_correction_grows_with_the_mode():
    L, d = 0.2, 0.05
    shaft = gr.Shaft.uniform("s", 21, L, d, material=STEEL)
    f_t = fe.beam_modes(fe.assemble_shaft(shaft, fe.TIMOSHENKO), PINNED_PINNED).lateral_frequencies[0:8:2]
    f_eb = fe.beam_modes(fe.assemble_shaft(shaft, fe.EULER_BERNOULLI), PINNED_PINNED).lateral_frequencies[0:8:2]
    ratio = f_t / f_eb
    assert np.all(ratio < 1) and np.all(np.diff(ratio) < 0)
    exact = [timoshenko_pinned(n, L, d) / timoshenko_pinned(n, L, d, False, False) for n in (1, 2, 3, 4)]
    np.testing.assert_allclose(ratio, exact, rtol=1e-2)  # 0.935, 0.80, 0.66, 0.55
    # Cowper's kappa is smaller than Hutchinson's: more shear flexibility, lower frequencies
    cowper = fe.BeamModel(shear_coefficient=fe.cowper)
    f_c = fe.beam_modes(fe.assemble_shaft(shaft, cowper), PINNED_PINNED).lateral_frequencies[0:8:2]
    assert np.all(f_c < f_t)


# ---------------------------------------------------------------------- statics
@pytest.mark.parametrize("di", [0.0, 0.014])
@pytest.mark.parametrize("model", [fe.EULER_BERNOULLI, fe.TIMOSHENKO], ids=["eb", "timoshenko"])
def test_simply_supported_midspan_load(model, di):
    L, d, P = 0.12, 0.02, 1000.0
    m = fe.assemble_shaft(gr.Shaft.uniform("s", 9, L, d, di, STEEL), model)
    q = fe.static_deflection(m, fe.point_load(m, 4, fy=-P), {0: "pinned", 8: "pinned"})
    area, inertia = section(d, di)
    expected = P * L**3 / (48 * E * inertia)
    if model.shear:
        expected += P * L / (4 * kappa_hutchinson(NU, d, di) * G_MOD * area)
    assert -q[m.index(4, fe.UY)] == pytest.approx(expected, rel=1e-10)
    assert q[m.index(0, fe.PSIY)] == pytest.approx(-P * L**2 / (16 * E * inertia), rel=1e-10)  # slope at the support
    # the x plane and the torsion (free on pins, but unloaded) do not move
    assert np.abs(q[m.dof[:, [fe.UX, fe.PSIX]]]).max() < 1e-12 * np.abs(q).max()
    assert np.abs(q[m.dof[:, fe.THETA]]).max() < 1e-12  # rad: round-off


def test_stepped_hollow_cantilever_tip_load():
    """Unit-load method: w = P [(L^3 - b^3) / (3 E I1) + b^3 / (3 E I2)] + P [a / (k1 G A1) + b / (k2 G A2)]."""
    a, b, P = 0.10, 0.06, 500.0
    (d1, di1), (d2, di2) = (0.03, 0.012), (0.02, 0.0)
    shaft = gr.Shaft("s", (a, b), (d1, d2), (di1, di2), STEEL)
    m = fe.assemble_shaft(shaft, fe.TIMOSHENKO, elements_per_segment=3)
    q = fe.static_deflection(m, fe.point_load(m, -1, fx=P, torque=2.0), {0: fe.Support.FIXED})
    (A1, I1), (A2, I2) = section(d1, di1), section(d2, di2)
    L = a + b
    bend = P * ((L**3 - b**3) / (3 * E * I1) + b**3 / (3 * E * I2))
    shear = P * (a / (fe.hutchinson(NU, d1, di1) * G_MOD * A1) + b / (fe.hutchinson(NU, d2, di2) * G_MOD * A2))
    assert q[m.index(-1, fe.UX)] == pytest.approx(bend + shear, rel=1e-10)
    assert q[m.index(-1, fe.PSIX)] == pytest.approx(P * ((L**2 - b**2) / (2 * E * I1) + b**2 / (2 * E * I2)), rel=1e-10)
    assert q[m.index(-1, fe.THETA)] == pytest.approx(2.0 * (a / (G_MOD * 2 * I1) + b / (G_MOD * 2 * I2)), rel=1e-10)


def test_static_deflection_refuses_a_free_shaft():
    m = fe.assemble_shaft(gr.Shaft.uniform("s", 5, 0.2, 0.02, material=STEEL))
    with pytest.raises(ValueError, match="rigid-body"):
        fe.static_deflection(m, fe.point_load(m, 2, fx=1.0), {0: "pinned"})


# ---------------------------------------------------------------------- MODEL.md B6
def test_b6_chain_is_nine_times_too_stiff():
    """Pinned span 0.267 m (8 of the paper's 9 segments of 0.3/9 m), d = 20 mm, steel."""
    n_seg, L, d = 8, 0.30 * 8 / 9, 0.020
    l = L / n_seg
    area, inertia = section(d)
    # the paper's chain: lumped rho A l at the 7 inner nodes, springs 12 E I / l^3 between nodes
    k = 12 * E * inertia / l**3
    stiff = k * (2 * np.eye(n_seg - 1) - np.eye(n_seg - 1, k=1) - np.eye(n_seg - 1, k=-1))
    chain = np.sqrt(scipy.linalg.eigvalsh(stiff, RHO * area * l * np.eye(n_seg - 1))) / (2 * math.pi)
    assert chain[0] == pytest.approx(4959, abs=1)
    exact = math.pi / (2 * L**2) * math.sqrt(E * inertia / (RHO * area))
    assert exact == pytest.approx(566, abs=0.5)
    shaft = gr.Shaft.uniform("s", n_seg + 1, L, d, material=STEEL)
    f = fe.beam_modes(fe.assemble_shaft(shaft, fe.EULER_BERNOULLI), PINNED_PINNED).lateral_frequencies[0:6:2]
    np.testing.assert_allclose(f, [566, 2264, 5099], atol=0.5)
    assert chain[0] / f[0] == pytest.approx(8.76, abs=0.01)
    # Timoshenko barely moves a slender span (L/d = 13): -0.6 % on the first mode
    f_t = fe.beam_modes(fe.assemble_shaft(shaft, fe.TIMOSHENKO), PINNED_PINNED).lateral_frequencies[0:6:2]
    assert np.all(f_t < f) and f_t[0] / f[0] == pytest.approx(0.9935, abs=0.002)


# ---------------------------------------------------------------------- gyroscopics
def overhung_disc_whirl(k, m, i_d, i_p, omega):
    """Forward and backward frequencies (Hz) of a rigid disc on a massless shaft, tip stiffness k (2x2).

    With U = u_x + i u_y and P = psi_x + i psi_y, the disc's angular momentum
    H = I_p Omega (psi_x, psi_y, 1) + I_d (-psi_y', psi_x', 0) (spin axis along (psi_x, psi_y, 1),
    tilts theta_x = -psi_y, theta_y = psi_x) gives the moments I_d P'' - i I_p Omega P' (in the
    coordinates conjugate to psi). For U, P ~ exp(i w t), w > 0 a forward (counter-clockwise)
    orbit, the characteristic equation is
    (k11 - m w^2)(k22 - I_d w^2 + I_p Omega w) - k12^2 = 0; positive roots are forward whirls,
    negative roots backward ones.
    """
    (k11, k12), (_, k22) = k
    coeffs = [m * i_d, -m * i_p * omega, -(m * k22 + i_d * k11), k11 * i_p * omega, k11 * k22 - k12 * k12]
    w = np.roots(coeffs).real
    return np.sort(w[w > 0]) / (2 * math.pi), np.sort(-w[w < 0]) / (2 * math.pi)


def test_overhung_disc_forward_and_backward_whirl():
    L, d, mass, i_p, i_d = 0.25, 0.03, 10.0, 0.10, 0.05
    area, inertia = section(d)
    # tip flexibility of a Timoshenko cantilever under a tip force and a tip moment
    flex = np.array([[L**3 / (3 * E * inertia) + L / (kappa_hutchinson(NU, d) * G_MOD * area), L**2 / (2 * E * inertia)],
                     [L**2 / (2 * E * inertia), L / (E * inertia)]])  # fmt: skip
    k_tip = np.linalg.inv(flex)
    light = gr.Material(E, G_MOD, RHO * 1e-6)  # shaft 1.4e-8 of the disc's mass
    base = fe.assemble_shaft(gr.Shaft.uniform("s", 4, L, d, material=light), fe.TIMOSHENKO)
    rotor = fe.add_disk(base, -1, mass, i_p, i_d)
    fixed = {0: fe.Support.FIXED}
    last_fwd, last_bwd = None, None
    for omega in (0.0, 100.0, 300.0, 1000.0, 3000.0):
        r = fe.beam_modes(rotor, fixed, speed=omega)
        fwd, bwd = overhung_disc_whirl(k_tip, mass, i_d, i_p, omega)
        np.testing.assert_allclose(r.forward[:2], fwd, rtol=1e-6)
        np.testing.assert_allclose(r.backward[:2], bwd, rtol=1e-6)
        assert np.all(np.abs(np.abs(r.whirl[r.lateral][:4]) - 1) < 1e-6)  # circular orbits (round shaft)
        if omega == 0.0:
            np.testing.assert_allclose(r.forward[:2], r.backward[:2], rtol=1e-9)  # no split at rest
        else:
            assert np.all(r.forward[:2] > last_fwd) and np.all(r.backward[:2] < last_bwd)
        last_fwd, last_bwd = r.forward[:2], r.backward[:2]
    # a negative speed spins the other way: the same frequencies, the orbits reversed in space
    r_neg = fe.beam_modes(rotor, fixed, speed=-1000.0)
    r_pos = fe.beam_modes(rotor, fixed, speed=1000.0)
    np.testing.assert_allclose(r_neg.forward[:2], r_pos.forward[:2], rtol=1e-9)
    ux, uy = rotor.index(-1, fe.UX), rotor.index(-1, fe.UY)
    j_pos = np.flatnonzero(r_pos.lateral & (r_pos.whirl > 0))[0]
    j_neg = np.flatnonzero(r_neg.lateral & (r_neg.whirl > 0))[0]
    turn = [np.sign(-np.imag(np.conj(r.shapes[ux, j]) * r.shapes[uy, j])) for r, j in ((r_pos, j_pos), (r_neg, j_neg))]
    assert turn == [1.0, -1.0]  # counter-clockwise with a counter-clockwise spin, and back


def rayleigh_spinning_pinned(n, L, d, omega):
    """Forward and backward whirl (Hz) of mode n of a spinning pinned-pinned Rayleigh shaft.

    EI u'''' + rho A u'' (time) - d/dz[rho I u_tt' - i 2 rho I Omega u_t'] = 0 for u = u_x + i u_y
    (the disc moments above per unit length, I_d = rho I, I_p = 2 rho I); u = sin(kz) exp(i w t):
    (rho A + rho I k^2) w^2 - 2 rho I k^2 Omega w - EI k^4 = 0.
    """
    area, inertia = section(d)
    k = n * math.pi / L
    a, b, c = RHO * area + RHO * inertia * k * k, -2 * RHO * inertia * k * k * omega, -E * inertia * k**4
    disc = math.sqrt(b * b - 4 * a * c)
    return (-b + disc) / (2 * a) / (2 * math.pi), (b + disc) / (2 * a) / (2 * math.pi)


def test_spinning_rayleigh_shaft_against_closed_form():
    L, d = 0.3, 0.06  # thick, so that the gyroscopic split is visible
    rotor = fe.assemble_shaft(gr.Shaft.uniform("s", 25, L, d, material=STEEL), fe.RAYLEIGH)
    for omega in (0.0, 2000.0, 10000.0):
        r = fe.beam_modes(rotor, PINNED_PINNED, speed=omega)
        exact = np.array([rayleigh_spinning_pinned(n, L, d, omega) for n in (1, 2, 3)])
        np.testing.assert_allclose(r.forward[:3], exact[:, 0], rtol=5e-4)
        np.testing.assert_allclose(r.backward[:3], exact[:, 1], rtol=5e-4)
    split = r.forward[:3] - r.backward[:3]
    assert np.all(split > 0) and np.all(np.diff(split) > 0)  # at 10000 rad/s, growing with the mode


# ---------------------------------------------------------------------- torsion
def test_torsional_frequencies():
    """Continuous: c k, k = (2n - 1) pi / (2L) fixed-free, n pi / L free-free, c = sqrt(G / rho).

    Linear elements with consistent mass reproduce the sampled modes exactly, at the discrete
    frequency w^2 = 6 c^2 / l^2 (1 - cos kl) / (2 + cos kl), about (kl)^2 / 24 above c k.
    """
    L, d, n_el = 0.5, 0.02, 30
    c, l = math.sqrt(G_MOD / RHO), L / n_el
    shaft = fe.assemble_shaft(gr.Shaft.uniform("s", n_el + 1, L, d, 0.01, STEEL))
    fixed_free = fe.beam_modes(shaft, {0: "fixed"}).torsional_frequencies[:3]
    free_free = fe.beam_modes(shaft).torsional_frequencies[:3]
    for f, k in ((fixed_free, [(2 * n - 1) * math.pi / (2 * L) for n in (1, 2, 3)]),
                 (free_free, [n * math.pi / L for n in (1, 2, 3)])):  # fmt: skip
        k = np.array(k)
        np.testing.assert_allclose(f, c * k / (2 * math.pi), rtol=5e-3)
        discrete = np.sqrt(6 * c * c / l**2 * (1 - np.cos(k * l)) / (2 + np.cos(k * l))) / (2 * math.pi)
        np.testing.assert_allclose(f, discrete, rtol=1e-10)


# ---------------------------------------------------------------------- bow
def single_shaft_system(shaft, bearing_nodes, bow):
    bearings = tuple(gr.Bearing(n, 1e8, 1e8) for n in bearing_nodes)
    return gr.System((shaft,), (), bearings, (), gr.Drive(input_node=1, input_speed=100.0), bows=(bow,))


@pytest.mark.parametrize("shape", ["single-bend", "double-bend"])
def test_bow_nodal_values_match_the_chain(shape):
    system = gr.presets.paper()
    bow = gr.Bow("pinion_shaft" if "pinion_shaft" in [s.name for s in system.shafts] else system.shafts[0].name,
                 0.05e-3, phase=0.7, shape=shape)  # fmt: skip
    system = system.with_bows(bow)
    rho, psi = bow_shape(system, bow)
    q = fe.bow_dofs(system, bow).reshape(-1, 5)
    np.testing.assert_allclose(q[:, fe.UX], rho * np.cos(psi), rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(q[:, fe.UY], rho * np.sin(psi), rtol=1e-12, atol=1e-16)
    assert np.all(q[:, fe.THETA] == 0)
    # the paper shaft: bearings at its 2nd and 10th node, overhang before them straight at zero
    assert q[0, fe.UX] == 0 and q[0, fe.PSIX] == 0
    span = system.shafts[0].node_positions[9] - system.shafts[0].node_positions[1]
    n_half = 1 if shape == "single-bend" else 2
    c = 0.05e-3 / np.max(np.abs(np.sin(n_half * np.pi * np.arange(9) / 8)))
    assert q[1, fe.PSIX] == pytest.approx(c * n_half * math.pi / span * math.cos(0.7), rel=1e-12)
    # a finer FE mesh takes the same values at the shaft's nodes
    finer = fe.assemble_shaft(system.shafts[0], elements_per_segment=3)
    q3 = fe.bow_dofs(system, bow, finer).reshape(-1, 5)
    np.testing.assert_allclose(q3[finer.shaft_nodes], q, rtol=1e-12, atol=1e-16)
    # turning with the shaft
    turned = fe.rotate_lateral(q.reshape(-1), math.pi / 2).reshape(-1, 5)
    np.testing.assert_allclose(turned[:, fe.UX], -q[:, fe.UY], atol=1e-18)
    np.testing.assert_allclose(turned[:, fe.PSIY], q[:, fe.PSIX], atol=1e-18)


@pytest.mark.parametrize("shape, mode", [("single-bend", 1), ("double-bend", 2)])
def test_bow_slopes_are_those_of_the_mode_shape(shape, mode):
    """The half (full) sine is the first (second) pinned-pinned mode: its nodal u and psi give the
    Rayleigh quotient (n pi / L)^4 EI / (rho A). A wrong slope (sign or scale) misses it by far."""
    L, d = 0.4, 0.02
    shaft = gr.Shaft.uniform("s", 9, L, d, material=STEEL)
    bow = gr.Bow("s", 1e-4, phase=0.3, shape=shape)
    system = single_shaft_system(shaft, (1, 9), bow)
    m = fe.assemble_shaft(shaft, fe.EULER_BERNOULLI)
    q = fe.bow_dofs(system, bow, m)
    free = np.setdiff1d(np.arange(m.n_dof), fe.held_dofs(m, PINNED_PINNED))
    quotient = (q[free] @ m.K[np.ix_(free, free)] @ q[free]) / (q[free] @ m.M[np.ix_(free, free)] @ q[free])
    area, inertia = section(d)
    assert quotient == pytest.approx((mode * math.pi / L) ** 4 * E * inertia / (RHO * area), rel=2e-3)
    wrong = q.copy().reshape(-1, 5)
    wrong[:, [fe.PSIX, fe.PSIY]] *= -1
    wrong = wrong.reshape(-1)
    assert (wrong[free] @ m.K[np.ix_(free, free)] @ wrong[free]) / (
        wrong[free] @ m.M[np.ix_(free, free)] @ wrong[free]
    ) > 10 * quotient


def test_kink_bow_needs_the_shaft_nodes():
    shaft = gr.Shaft.uniform("s", 5, 0.2, 0.02, material=STEEL)
    bow = gr.Bow("s", 1e-5, shape="kink", node=3)
    system = single_shaft_system(shaft, (1, 5), bow)
    q = fe.bow_dofs(system, bow).reshape(-1, 5)
    assert q[2, fe.UX] == 1e-5 and q[2, fe.PSIX] == pytest.approx(0, abs=1e-15) and q[1, fe.PSIX] > 0 > q[3, fe.PSIX]
    with pytest.raises(ValueError, match="elements_per_segment"):
        fe.bow_dofs(system, bow, fe.assemble_shaft(shaft, elements_per_segment=2))
