"""Mesh stiffness models (gearrotor.mesh.stiffness), their use in the kernel and the config.

Literature values: MODEL.md B7 (ISO 6336-1 and the potential-energy method for the paper's
pair) and Chen & Shao (2011) for the single-pair minimum.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib

import numpy as np
import pytest

import gearrotor as gr
from gearrotor import ConfigError
from gearrotor.config import dumps, from_dict, loads
from gearrotor.dynamics.assembly import assemble
from gearrotor.dynamics.linear import mesh_outputs, static_equilibrium
from gearrotor.mesh import kinematics as mk
from gearrotor.mesh.stiffness import (
    ISO6336,
    Fourier,
    PairGeometry,
    PotentialEnergy,
    Rectangular,
    Table,
    stiffness_curve,
    tooth_compliance,
)
from gearrotor.model.presets import PAPER_CASES

ALPHA0 = math.radians(20.0)
#: The paper's pair (MODEL.md section 11), gears clamped on their 20 mm shafts (bore radius 10 mm).
PAPER_PAIR = PairGeometry(25, 30, 2e-3, ALPHA0, 20e-3, shaft_diameter_a=20e-3, shaft_diameter_b=20e-3)


def with_stiffness(model, system: gr.System | None = None, **mesh_changes) -> gr.System:
    """The paper preset (or ``system``) with ``model`` as the stiffness of its mesh."""
    system = system or gr.presets.paper()
    mesh = dataclasses.replace(system.meshes[0], k_single=None, k_double=None, stiffness=model, **mesh_changes)
    return dataclasses.replace(system, meshes=(mesh,))


# ------------------------------------------------------------------------------------ ISO 6336
def test_iso6336_reproduces_b7():
    """MODEL.md B7: c' = 12.571 N/(mm um), c'B = 2.514e8 N/m, c_gamma_alpha B = 3.707e8 N/m."""
    v = ISO6336().values(PAPER_PAIR)
    assert v.q_min == pytest.approx(0.04723 + 0.15551 / 25 + 0.25791 / 30, rel=1e-12)
    assert v.factors == {"C_M": 0.8, "C_R": 1.0, "C_B": 0.975, "cos_beta": 1.0}
    assert v.c_single == pytest.approx(12.571, abs=5e-4)
    assert v.k_single == pytest.approx(2.514e8, rel=2e-4)
    assert v.k_mean == pytest.approx(3.707e8, rel=2e-4)
    assert v.contact_ratio == pytest.approx(1.6326, abs=1e-4)
    assert v.c_gamma_alpha == pytest.approx(v.c_single * (0.75 * v.contact_ratio + 0.25), rel=1e-12)


def test_iso6336_waves_share_levels_and_mean():
    v = ISO6336().values(PAPER_PAIR)
    eps = v.contact_ratio
    rect = ISO6336().curve(PAPER_PAIR, 4000)
    smooth = ISO6336(wave="smooth", smoothing=0.2).curve(PAPER_PAIR, 4000)
    k_double = (v.k_mean - (2 - eps) * v.k_single) / (eps - 1)
    assert ISO6336().rectangular_levels(PAPER_PAIR) == pytest.approx((v.k_single, k_double, eps), rel=1e-12)
    assert ISO6336(wave="smooth").rectangular_levels(PAPER_PAIR) is None
    assert rect.k[(rect.s > 0.1) & (rect.s < eps - 1.1)] == pytest.approx(k_double, rel=1e-12)
    single = (smooth.s > eps - 1 + 0.1) & (smooth.s < 0.9)
    assert smooth.k[single] == pytest.approx(v.k_single, rel=1e-12)
    assert smooth.mean() == pytest.approx(v.k_mean, rel=1e-9) and rect.mean() == pytest.approx(v.k_mean, rel=1e-3)
    assert np.max(np.abs(np.diff(smooth.k))) < 0.01 * (k_double - v.k_single)  # no jump left
    # profile shift lowers the flexibility q' through C4..C9 (ISO 6336-1 eq. 71)
    assert ISO6336(profile_shift_a=0.3).values(PAPER_PAIR).q_min < v.q_min


# ------------------------------------------------------------------------------------ potential energy
def test_potential_energy_paper_pair_reproduces_b7():
    """MODEL.md B7: 2.41-4.33e8 N/m, mean 3.60e8 with a 10 mm bore (radius: the gears sit on the
    20 mm shafts). Plane strain (wide face, B = 10 m), the model's default."""
    model = PotentialEnergy()
    assert model.bores(PAPER_PAIR) == (20e-3, 20e-3)
    c = model.curve(PAPER_PAIR)
    assert c.contact_ratio == pytest.approx(1.63258, abs=1e-5)
    assert c.mean() == pytest.approx(3.60e8, rel=0.02)  # 3.542e8
    assert c.min() == pytest.approx(2.41e8, rel=0.02)  # 2.406e8
    assert c.max() == pytest.approx(4.33e8, rel=0.03)  # 4.240e8
    double = c.s < c.contact_ratio - 1
    # single contact: one pair; double contact: the sum of the two pairs, and about twice as stiff
    assert np.all(c.pairs[1][~double] == 0) and np.all(c.pairs[1][double] > 0)
    np.testing.assert_allclose(c.k, c.pairs[0] + c.pairs[1], rtol=1e-14)
    assert 2.40e8 < c.k[~double].min() and c.k[~double].max() < 2.50e8
    assert 4.0e8 < c.k[double].min() and c.k[double].max() < 4.3e8
    # the rectangular values of the paper preset (MODEL.md section 11) match the zone means
    assert c.k[~double].mean() == pytest.approx(2.43e8, rel=0.01)  # 2.439e8
    assert c.k[double].mean() == pytest.approx(4.27e8, rel=0.025)  # 4.182e8


def test_chen_shao_single_pair_minimum():
    """Chen & Shao (2011): single-pair stiffness minimum 1.52e8 N/m for their 30/25 pair (B7).

    Their table could not be consulted here. Assumed, from MODEL.md section 11, which takes
    the paper's pair from Chen & Shao 2011: z = 30 / 25, module 2 mm, alpha0 = 20 deg, face
    width 20 mm, E = 2.06e11 Pa, nu = 0.3, bore radius 10 mm, and their plane-stress form (E,
    as in Tian's equations). The result, 1.536e8, does not depend on the module if the bore
    scales with it (3 mm and a 15 mm bore radius give the same), nor on which gear drives.
    Under plane strain the same pair gives 1.651e8 (+8.6 %).
    """
    pair = PairGeometry(30, 25, 2e-3, ALPHA0, 20e-3)
    model = PotentialEnergy(bore_diameter_a=20e-3, bore_diameter_b=20e-3, poisson_ratio=0.3, plane_strain=False)
    eps = pair.layout().contact_ratio
    roll = np.linspace(0.0, eps, 4001)
    k = model.pair_stiffness(pair, roll)
    assert k.min() == pytest.approx(1.52e8, rel=0.02)
    assert np.argmin(k) in (0, len(k) - 1)  # at an end of the path of contact (a tooth tip)
    scaled = PairGeometry(30, 25, 3e-3, ALPHA0, 20e-3)
    k3 = dataclasses.replace(model, bore_diameter_a=30e-3, bore_diameter_b=30e-3).pair_stiffness(scaled, roll)
    np.testing.assert_allclose(k3, k, rtol=1e-12)
    swapped = model.pair_stiffness(PairGeometry(25, 30, 2e-3, ALPHA0, 20e-3), eps - roll)
    np.testing.assert_allclose(swapped, k, rtol=1e-12)


def _direct_compliance(z, m, x, L, E, nu, roll, n=200001):
    """Bending, shear and axial compliance by a direct integration along the tooth centre line y:
    the involute drawn point by point from its polar form, a parallel-sided root below the base
    circle. Independent of the alpha substitution of :func:`tooth_compliance`."""
    rb = m * z / 2 * math.cos(ALPHA0)
    rf = m * z / 2 - 1.25 * m + x * m
    half_base = math.pi / (2 * z) + math.tan(ALPHA0) - ALPHA0 + 2 * x * math.tan(ALPHA0) / z
    rc = math.hypot(rb, roll)
    psi = lambda r: half_base - (math.tan(math.acos(rb / r)) - math.acos(rb / r))  # noqa: E731
    yc, hc = rc * math.cos(psi(rc)), rc * math.sin(psi(rc))
    a1 = roll / rb - half_base
    r = np.linspace(max(rb, rf), rc, n)
    ps = half_base - (np.tan(np.arccos(rb / r)) - np.arccos(rb / r))
    y, h = r * np.cos(ps), r * np.sin(ps)
    if rf < rb:  # parallel-sided root from the root circle to the base circle
        h1 = rb * math.sin(half_base)
        y_root = math.sqrt(rf * rf - h1 * h1)
        y = np.concatenate([np.linspace(y_root, y[0], n)[:-1], y])
        h = np.concatenate([np.full(n - 1, h1), h])
    G = E / (2 * (1 + nu))
    arm = (yc - y) * math.cos(a1) - hc * math.sin(a1)
    area = 2 * h * L
    bending = np.trapezoid(arm**2 / (E * 2 * h**3 * L / 3), y)
    shear = np.trapezoid(1.2 * math.cos(a1) ** 2 / (G * area), y)
    axial = np.trapezoid(math.sin(a1) ** 2 / (E * area), y)
    return bending, shear, axial


@pytest.mark.parametrize("z, x", [(25, 0.0), (30, 0.25), (41, 0.0), (42, 0.0), (80, -0.2)])
def test_tooth_compliance_against_a_direct_integration(z, x):
    """Tooth bending, shear and compression, root circle inside (z <= 41) and outside the base circle."""
    m, L, E, nu = 2e-3, 20e-3, 2.06e11, 0.3
    rb = m * z / 2 * math.cos(ALPHA0)
    r_tip = m * z / 2 + m * (1 + x)
    for frac in (0.1, 0.5, 0.95):  # contact from near the root to near the tip
        r_low = max(rb, m * z / 2 - m * (1 - x)) * 1.001
        rc = r_low + frac * (r_tip - r_low)
        roll = math.sqrt(rc * rc - rb * rb)
        got = tooth_compliance(z, m, ALPHA0, x, L, E, nu, 20e-3, roll, plane_strain=False)
        want = _direct_compliance(z, m, x, L, E, nu, roll)
        for key, value in zip(("bending", "shear", "axial"), want):
            assert got[key][0] == pytest.approx(value, rel=1e-6), (key, frac)


def test_potential_energy_is_continuous_across_the_base_circle_boundary():
    """z = 41 has its root circle inside the base circle, z = 42 outside: no jump in between."""
    k = []
    for z in (40, 41, 42, 43):
        pair = PairGeometry(z, 60, 2e-3, ALPHA0, 20e-3, shaft_diameter_a=30e-3, shaft_diameter_b=30e-3)
        k.append(PotentialEnergy().curve(pair).mean())
    steps = np.diff(k) / k[1]
    assert np.all(np.abs(steps) < 0.01) and abs(steps[1]) < 2 * max(abs(steps[0]), abs(steps[2]))


def test_potential_energy_profile_shift_and_caching():
    model = PotentialEnergy(profile_shift_a=0.3, profile_shift_b=-0.3)
    lay = PAPER_PAIR.layout(0.3, -0.3)
    assert lay.working_pressure_angle == pytest.approx(ALPHA0, abs=1e-12)  # x_a + x_b = 0
    assert lay.contact_ratio != pytest.approx(PAPER_PAIR.layout().contact_ratio, abs=1e-3)
    c = model.curve(PAPER_PAIR)
    assert c.contact_ratio == pytest.approx(lay.contact_ratio, rel=1e-12)
    assert model.curve(PAPER_PAIR) is c  # computed once per pair and model
    assert not c.k.flags.writeable
    lay2 = PAPER_PAIR.layout(0.2, 0.2)
    assert math.tan(lay2.working_pressure_angle) - lay2.working_pressure_angle == pytest.approx(
        math.tan(ALPHA0) - ALPHA0 + 2 * math.tan(ALPHA0) * 0.4 / 55, rel=1e-12
    )


# ------------------------------------------------------------------------------------ fourier, table
def test_fourier_and_table_reproduce_a_given_curve():
    s = np.arange(512) / 512
    w = 2 * np.pi * s
    given = 3.6e8 - 0.8e8 * np.cos(w) + 0.2e8 * np.sin(2 * w) + 0.1e8 * np.cos(3 * w)
    fourier = Fourier(3.6e8, cos=(-0.8e8, 0.0, 0.1e8), sin=(0.0, 0.2e8))
    s_f, k_f = stiffness_curve(fourier)
    np.testing.assert_allclose(s_f, s)
    np.testing.assert_allclose(k_f, given, rtol=1e-13)
    assert fourier.curve().mean() == pytest.approx(3.6e8, rel=1e-13)
    # a table of 64 points of the same curve, interpolated back to 512 points
    knots = np.arange(64) / 64
    table = Table(tuple(knots), tuple(fourier.evaluate(knots)))
    s_t, k_t = stiffness_curve(table)
    np.testing.assert_allclose(k_t[::8], fourier.evaluate(knots), rtol=1e-13)  # exact at the knots
    np.testing.assert_allclose(k_t, given, rtol=2e-3)  # linear in between
    # periodic: from the last knot back to the first
    t2 = Table((0.25, 0.75), (2e8, 4e8))
    assert t2.evaluate([0.0, 0.5, 0.9, 1.25]) == pytest.approx([3e8, 3e8, 3.4e8, 2e8])


def test_curve_object():
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    c = PotentialEnergy().curve(PAPER_PAIR)
    df = c.to_dataframe()
    assert list(df.columns) == ["s", "k_single_pair", "k_second_pair", "k_mesh"]
    assert list(Fourier(3e8).curve().to_dataframe().columns) == ["s", "k_mesh"]
    assert c(np.array([0.0, 1.0, -1.0])) == pytest.approx([c.k[0]] * 3)
    assert c(0.5 / 512) == pytest.approx(0.5 * (c.k[0] + c.k[1]))
    ax = c.plot()
    assert ax.get_xlabel() == "mesh position s [-]"
    m_e = 1e-4 / 0.0235**2
    assert c.damping(0.07, m_e) == pytest.approx(2 * 0.07 * np.sqrt(c.k * m_e))


# ------------------------------------------------------------------------------------ model and kernel
def test_system_curve_uses_the_shaft_and_the_mesh_contact_ratio():
    system = gr.presets.paper()
    geo = system.pair_geometry(system.meshes[0])
    assert (geo.shaft_diameter_a, geo.shaft_diameter_b, geo.youngs_modulus_a) == (20e-3, 20e-3, 2.06e11)
    rect = system.mesh_stiffness(system.meshes[0])
    assert rect.contact_ratio == system.mesh_geometry(system.meshes[0]).contact_ratio
    assert set(np.unique(rect.k)) == {2.43e8, 4.27e8}
    m = dataclasses.replace(system.meshes[0], k_single=None, k_double=None, stiffness=Rectangular(2.5e8, 4e8))
    assert (m.k_single, m.k_double, m.stiffness) == (2.5e8, 4e8, None)  # stored as the two values


def test_kernel_interpolates_the_table_and_has_no_switches():
    system = with_stiffness(PotentialEnergy(), mesh_phase=0.123)
    asm = assemble(system)
    row = asm.mesh_f[0]
    curve = system.mesh_stiffness(system.meshes[0])
    assert row[mk.MF_NTAB] == mk.N_TAB == 512
    np.testing.assert_array_equal(row[mk.MF_TAB : mk.MF_TAB + 512], curve.k)
    assert row[mk.MF_KMEAN] == pytest.approx(curve.mean(), rel=1e-15)
    m_e = 0.96e-4 * 2.0e-4 / (0.96e-4 * asm.mesh_f[0, mk.MF_RBB] ** 2 + 2.0e-4 * asm.mesh_f[0, mk.MF_RBA] ** 2)
    assert row[mk.MF_CMEAN] == pytest.approx(2 * 0.07 * math.sqrt(curve.mean() * m_e), rel=1e-14)
    q = np.zeros(asm.n_dof)
    qd = np.zeros(asm.n_dof)
    for t in np.random.default_rng(3).uniform(0.0, 0.01, 25):
        mo = mesh_outputs(asm, t, q, qd)[0]
        assert mo[mk.MO_K] == pytest.approx(curve(mo[mk.MO_S]), rel=1e-12)
    P = asm.params()
    assert mk.next_switch(P.rows.mesh_f[0], P.rows.mesh_i[0], 0.0, q, qd, P.node_f, P.dof) == math.inf
    assert mk.mode_ahead(P.rows.mesh_f[0], P.rows.mesh_i[0], 0.0, q, qd, P.node_f, P.dof, 1e-6) == mk.MODE_AUTO
    paper = assemble(gr.presets.paper())
    assert paper.mesh_f[0, mk.MF_NTAB] == 0.0
    assert mk.next_switch(paper.mesh_f[0], paper.mesh_i[0], 0.0, q, qd, paper.node_f, paper.dof) < math.inf


def test_iso_rectangular_goes_to_the_kernel_as_two_values():
    system = with_stiffness(ISO6336())
    row = assemble(system).mesh_f[0]
    v = ISO6336().values(system.pair_geometry(system.meshes[0]))
    assert row[mk.MF_NTAB] == 0 and row[mk.MF_KS] == v.k_single
    assert row[mk.MF_KMEAN] == pytest.approx(v.k_mean, rel=1e-14)


def test_static_equilibrium_uses_the_curve_mean():
    system = with_stiffness(PotentialEnergy())
    asm = assemble(system)
    q0 = static_equilibrium(asm)
    mo = mesh_outputs(asm.healthy().static(), 0.0, q0, np.zeros_like(q0))[0]
    k_mean = system.mesh_stiffness(system.meshes[0]).mean()
    assert mo[mk.MO_K] == k_mean
    assert mo[mk.MO_DTE] - mo[mk.MO_B] == pytest.approx(mo[mk.MO_F] / k_mean, rel=1e-12)
    assert mo[mk.MO_F] == pytest.approx(50.0 / system.gear("pinion").base_radius, rel=2e-3)


@pytest.mark.parametrize(
    "model",
    [PotentialEnergy(), Fourier(3.6e8, cos=(-0.5e8, 0.2e8), sin=(0.3e8,)), ISO6336(wave="smooth")],
    ids=["potential-energy", "fourier", "iso6336-smooth"],
)
def test_simulation_with_a_curve_balances_the_input_torque(model):
    """Steady state over 10 mesh periods: the mean mesh force carries T_in = 50 N m on r_ba."""
    system = with_stiffness(model)
    result = gr.simulate(system, gr.SimulationOptions(transient=0.024, duration=0.012, sample_dt=1e-5))
    force = result.ds["mesh_force"].isel(mesh=0).values
    k = result.ds["mesh_stiffness"].isel(mesh=0).values
    curve = system.mesh_stiffness(system.meshes[0])
    assert force.mean() == pytest.approx(50.0 / system.gear("pinion").base_radius, rel=2e-3)
    assert curve.min() * (1 - 1e-9) <= k.min() and k.max() <= curve.max() * (1 + 1e-9)
    assert k.mean() == pytest.approx(curve.mean(), rel=0.01)
    assert result.ds["contact"].isel(mesh=0).values.min() == 1  # no separation


#: DTE (m) of a short run of the paper preset computed before the stiffness models existed
#: (transient 2 ms, 30 samples every 0.1 ms): samples 0, 7, 15, 29 and the mean.
PAPER_DTE_BEFORE = {
    ("healthy", "involute"): (4.7468310950904e-05, 4.688553131412882e-05, 5.158575749412693e-05,
                              4.7784990514049595e-05, 4.8912827904833694e-05),
    ("pinion-0.05mm", "involute"): (4.132373225050762e-05, 3.5048794136564316e-05, 3.216034562290255e-05,
                                    3.8632673688784295e-05, 3.61163712406718e-05),
    ("healthy", "paper"): (4.746363212372179e-05, 4.691816621237522e-05, 5.166326537813765e-05,
                           4.7952439919811263e-05, 4.893527164173047e-05),
}  # fmt: skip


@pytest.mark.parametrize("case, kinematics", sorted(PAPER_DTE_BEFORE))
def test_paper_preset_is_unchanged(case, kinematics):
    """The default rectangular model is untouched: the same numbers to round-off (1e-12; the
    last bits may differ with another libm or a reordered kernel)."""
    system = gr.presets.paper(kinematics=kinematics, bow=PAPER_CASES[case])
    # the step of the run that made the numbers (1e-4 / 18 s), fixed: the default-step rule may change
    opts = gr.SimulationOptions(transient=0.002, duration=0.003, sample_dt=1e-4, solver=gr.SolverOptions(dt=1e-4 / 18))
    result = gr.simulate(system, opts)
    d = result.ds["dte"].isel(mesh=0).values
    got = tuple(float(x) for x in d[[0, 7, 15, 29]]) + (float(d.mean()),)
    np.testing.assert_allclose(got, PAPER_DTE_BEFORE[case, kinematics], rtol=1e-12, atol=0)


# ------------------------------------------------------------------------------------ configuration
def _paper_doc(**mesh_keys) -> dict:
    doc = tomllib.loads(dumps(gr.presets.paper()))
    mesh = doc["mesh"][0]
    for key in ("k_single", "k_double", "stiffness"):
        mesh.pop(key)
    mesh.update(mesh_keys)
    return doc


def _error(doc) -> ConfigError:
    with pytest.raises(ConfigError) as info:
        from_dict(doc)
    return info.value


@pytest.mark.parametrize(
    "model",
    [
        Fourier(3.6e8, cos=(-0.5e8, 0.25e8), sin=(1.5e7,)),
        Table((0.0, 0.3, 0.6), (4.2e8, 4.1e8, 2.4e8)),
        ISO6336(wave="smooth", smoothing=0.05, profile_shift_a=0.1, profile_shift_b=-0.1, blank_factor=0.9),
        PotentialEnergy(bore_diameter_a=0.02, poisson_ratio=0.29, plane_strain=False, profile_shift_a=0.2),
        PotentialEnergy(),
    ],
    ids=lambda m: m.name,
)
def test_round_trip(model):
    system = with_stiffness(model)
    system.validate()
    text = dumps(system)
    back, _ = loads(text)
    assert back == system
    assert dumps(back) == text
    assert f'stiffness = "{model.name}"' in text


def test_rectangular_is_the_default_and_is_written_out():
    text = dumps(gr.presets.paper())
    assert 'stiffness = "rectangular"' in text
    doc = tomllib.loads(text)
    doc["mesh"][0].pop("stiffness")
    assert from_dict(doc)[0] == gr.presets.paper()


def test_config_with_units_and_defaults():
    system, _ = from_dict(_paper_doc(stiffness="potential-energy", bore_diameter_a="24 mm"))
    model = system.meshes[0].stiffness
    assert model == PotentialEnergy(bore_diameter_a=0.024)
    assert system.mesh_stiffness(system.meshes[0]).mean() > PotentialEnergy().curve(PAPER_PAIR).mean()
    system, _ = from_dict(_paper_doc(stiffness="fourier", stiffness_mean="3.6e8 N/m", stiffness_cos=["1e7 N/m"]))
    assert system.meshes[0].stiffness == Fourier(3.6e8, (1e7,), ())


@pytest.mark.parametrize(
    "keys, field, message",
    [
        ({"stiffness": "hertz"}, "mesh[0].stiffness", "unknown value 'hertz'"),
        ({"stiffness": "fourier"}, "mesh[0].stiffness_mean", "is missing"),
        ({"stiffness": "fourier", "stiffness_mean": 3e8, "k_single": 2e8}, "mesh[0].k_single",
         "is a key of stiffness = 'rectangular'"),
        ({"stiffness_mean": 3e8}, "mesh[0].stiffness_mean", "(the default)"),
        ({"stiffness": "fourier", "stiffness_mean": -3e8}, "mesh[0].stiffness_mean", "positive stiffness"),
        ({"stiffness": "fourier", "stiffness_mean": 3e8, "stiffness_cos": [4e8]}, "mesh[0].stiffness_cos",
         "stays positive"),
        ({"stiffness": "fourier", "stiffness_mean": 3e8, "stiffness_sin": "1e7"}, "mesh[0].stiffness_sin",
         "expected a list"),
        ({"stiffness": "fourier", "stiffness_mean": 3e8, "stiffness_cos": ["1 mm"]}, "mesh[0].stiffness_cos[0]",
         "stiffness"),
        ({"stiffness": "table", "stiffness_table_s": [0.0, 0.5], "stiffness_table_k": [3e8]},
         "mesh[0].stiffness_table_k", "one stiffness per mesh position"),
        ({"stiffness": "table", "stiffness_table_s": [0.0, 0.5, 0.5], "stiffness_table_k": [3e8] * 3},
         "mesh[0].stiffness_table_s[2]", "increase strictly"),
        ({"stiffness": "table", "stiffness_table_s": [0.0, 1.0], "stiffness_table_k": [3e8] * 2},
         "mesh[0].stiffness_table_s[1]", "in [0, 1)"),
        ({"stiffness": "table", "stiffness_table_s": [0.0, 0.5], "stiffness_table_k": [3e8, 0.0]},
         "mesh[0].stiffness_table_k[1]", "positive stiffness"),
        ({"stiffness": "iso6336", "iso_wave": "sine"}, "mesh[0].iso_wave", "unknown value 'sine'"),
        ({"stiffness": "iso6336", "iso_wave": "smooth", "iso_smoothing": 0.5}, "mesh[0].iso_smoothing", "overlap"),
        ({"stiffness": "iso6336", "iso_blank_factor": 1.5}, "mesh[0].iso_blank_factor", "C_R in (0, 1]"),
        ({"stiffness": "iso6336", "bore_diameter_a": 0.01}, "mesh[0].bore_diameter_a",
         "is a key of stiffness = 'potential-energy'"),
        ({"stiffness": "potential-energy", "bore_diameter_b": "60 mm"}, "mesh[0].bore_diameter_b",
         "inside the root circle"),
        ({"stiffness": "potential-energy", "poisson_ratio": 0.6}, "mesh[0].poisson_ratio", "Poisson ratio"),
        ({"stiffness": "potential-energy", "plane_strain": "yes"}, "mesh[0].plane_strain", "true or false"),
        ({"stiffness": "potential-energy", "profile_shift_a": 1.5}, "mesh[0].profile_shift_a", "pointed"),
        ({"stiffness": "potential-energy", "contact_ratio": 1.6}, "mesh[0].contact_ratio", '"auto"'),
    ],
)
def test_bad_stiffness_config(keys, field, message):
    err = _error(_paper_doc(**keys))
    assert err.field == field, err
    assert message in err.message, err


def test_bad_stiffness_in_python():
    paper = gr.presets.paper()

    def error(**mesh_changes) -> ConfigError:
        mesh = dataclasses.replace(paper.meshes[0], **mesh_changes)
        with pytest.raises(ConfigError) as info:
            dataclasses.replace(paper, meshes=(mesh,)).validate()
        return info.value

    err = error(stiffness=Fourier(3e8))  # k_single and k_double left in place
    assert err.field == "mesh[0].k_single" and "expected k_single = None" in err.message
    err = error(k_single=None, k_double=None, stiffness="fourier")
    assert err.field == "mesh[0].stiffness" and "gearrotor.mesh.stiffness" in err.message
    assert error(k_single=None).field == "mesh[0].k_single"
    err = error(k_single=None, k_double=None, stiffness=PotentialEnergy(bore_diameter_a=-1.0))
    assert err.field == "mesh[0].bore_diameter_a"
