"""Rolling-element bearings (docs/model.md §13) against closed forms, published numbers and
independent computations done here (docs/validation.md, "Rolling-element bearings")."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

import gearrotor as gr
from gearrotor.config import dumps, loads
from gearrotor.dynamics.assembly import assemble
from gearrotor.dynamics.energy import energy
from gearrotor.dynamics.kernel import evaluate_rhs
from gearrotor.dynamics.linear import generalized_forces, linearise, natural_frequencies, static_equilibrium
from gearrotor.dynamics.reduced_linear import reduced_equilibrium
from gearrotor.dynamics.reduction import Reduction, boundary_dofs, reduce, reduced_params
from gearrotor.errors import ConfigError
from gearrotor.model.rolling import elliptic_integrals, hamrock_brewe_stiffness, hertz_point_stiffness, palmgren_stiffness

INCH = 0.0254
#: CWRU bearing data center, SKF 6205-2RS JEM: 9 balls of 0.3126 in on a 1.537 in pitch diameter.
N_6205, D_6205, DM_6205 = 9, 0.3126 * INCH, 1.537 * INCH


def harris_jr(eps: float, n: float = 1.5) -> float:
    """Harris & Kotzalas' radial load integral J_r(eps) = 1/(2 pi) int (1 - (1 - cos psi)/(2 eps))^n cos psi dpsi
    over the loaded zone (computed here by quadrature)."""
    psi_l = math.acos(1.0 - 2.0 * eps) if eps < 1.0 else math.pi
    return quad(lambda p: (1.0 - (1.0 - math.cos(p)) / (2.0 * eps)) ** n * math.cos(p), -psi_l, psi_l)[0] / (2 * math.pi)


def discrete_load(K: float, n: float, nb: int, delta: float, half_clearance: float, phase: float) -> float:
    """Load (N) of nb elements (element 0 at ``phase`` from the load line) at radial deflection ``delta`` (m)."""
    psi = phase + 2 * math.pi * np.arange(nb) / nb
    d = np.maximum(delta * np.cos(psi) - half_clearance, 0.0)
    return float(np.sum(K * d**n * np.cos(psi)))


def exact_hertz_stiffness(r1: float, r2: float, e_star: float) -> float:
    """Hertz point contact (Johnson, Contact Mechanics §4.2) with SciPy's elliptic integrals and a Brent root."""
    A, B = 0.5 / max(r1, r2), 0.5 / min(r1, r2)
    g = lambda m: (ellipe(m) / (1 - m) - ellipk(m)) / (ellipk(m) - ellipe(m)) - B / A  # noqa: E731
    m = brentq(g, 1e-10, 1 - 1e-14, xtol=1e-16, rtol=1e-15)
    K, E = ellipk(m), ellipe(m)
    a = (3 * (K - E) / (2 * math.pi * A * e_star * m)) ** (1 / 3)
    b = a * math.sqrt(1 - m)
    delta = 3 / (2 * math.pi * a * b) * b * K / e_star
    return delta**-1.5


# ---------------------------------------------------------------------- the element alone
def test_cage_ratio_gives_the_published_ball_pass_frequencies():
    """CWRU bearing data center: BPFO = 3.5848 (6205-2RS JEM) and 3.0530 (6203-2RS JEM) times the shaft
    speed, N_b (1 - D/d_m) / 2 from diameters published to 4 digits (0.3126/1.537 in, 0.2656/1.122 in):
    half a unit of the last digit of D moves the ratio by up to 1.8e-4."""
    for name, bpfo in (("6205", 3.5848), ("6203", 3.0530)):
        g = gr.RollingBearing.designation(name)
        assert g.n_elements * g.cage_ratio == pytest.approx(bpfo, abs=2e-4)


def test_hertz_stiffness_against_an_independent_solution_and_closed_forms():
    e_star = 2.08e11 / (2 * (1 - 0.3**2))
    for ratio in (1.0 + 1e-6, 2.0, 21.6, 32.6, 200.0):
        ours = hertz_point_stiffness(1e-3, ratio * 1e-3, 2 * e_star)
        assert ours == pytest.approx(exact_hertz_stiffness(1e-3, ratio * 1e-3, e_star), rel=1e-9)
    # circular contact: P = 4/3 E* sqrt(R) delta^1.5 (Hertz)
    assert hertz_point_stiffness(2e-3, 2e-3, 2 * e_star) == pytest.approx(4 / 3 * e_star * math.sqrt(2e-3), rel=1e-12)
    # Hamrock & Brewe's approximations (a few per cent): within 2 % for the 6205's conformal contacts
    g = gr.RollingBearing.designation("6205")
    for race, rx in (("inner", 0.5 * g.element_diameter * (1 - g.gamma)), ("outer", 0.5 * g.element_diameter * (1 + g.gamma))):
        ry = 0.52 * g.element_diameter / 0.04
        assert g.race_stiffness(race) == pytest.approx(hamrock_brewe_stiffness(rx, ry, 2 * e_star), rel=0.02)
    k, e = elliptic_integrals(0.7)
    assert (k, e) == pytest.approx((ellipk(0.7), ellipe(0.7)), rel=1e-14)


def test_series_contacts_and_palmgren_line_contact():
    g = gr.RollingBearing.designation("6205")
    ki, ko = g.race_stiffness("inner"), g.race_stiffness("outer")
    Q = 300.0  # N: the two deflections add
    assert (Q / g.stiffness) ** (2 / 3) == pytest.approx((Q / ki) ** (2 / 3) + (Q / ko) ** (2 / 3), rel=1e-12)
    # Palmgren (Harris & Kotzalas): delta = 3.84e-5 Q^0.9 / l^0.8 in mm and N, per race contact
    length, Q = 8e-3, 2000.0
    delta_mm = 3.84e-5 * Q**0.9 / 8.0**0.8
    assert palmgren_stiffness(length) * (delta_mm * 1e-3) ** (10 / 9) == pytest.approx(Q, rel=1e-12)
    r = gr.RollingBearing("roller", 12, 7.5e-3, 38.5e-3, roller_length=length)
    assert r.exponent == pytest.approx(10 / 9)
    assert (Q / r.stiffness) ** 0.9 == pytest.approx(2 * delta_mm * 1e-3, rel=1e-12)


def test_reference_stiffness_is_the_tangent_under_the_reference_load():
    """Zero clearance: dF/d delta = 3/2 F / delta, delta the deflection under ``reference_load`` (a root here)."""
    g = gr.RollingBearing.designation("6205", clearance=0.0, reference_load=800.0)
    delta = brentq(lambda d: discrete_load(g.stiffness, 1.5, 9, d, 0.0, 0.0) - 800.0, 1e-9, 1e-3, xtol=1e-16)
    assert g.reference_stiffness() == pytest.approx(1.5 * 800.0 / delta, rel=1e-6)


def test_cage_averaged_load_is_harris_closed_form():
    """The mean over the cage angle of the discrete sum is N_b K delta_max^n J_r(eps) exactly (the
    integral of a periodic function); J_r(0.5) = 0.2288 (Harris & Kotzalas, table of J_r; Stribeck's
    F_r = N_b Q_max / 4.37)."""
    assert harris_jr(0.5) == pytest.approx(0.2288, abs=5e-5)
    g = gr.RollingBearing.designation("6205")
    phases = np.linspace(0.0, 2 * math.pi / g.n_elements, 64, endpoint=False)
    for delta in (15e-6, 30e-6):
        eps = 0.5 * (1 - g.clearance / (2 * delta))
        mean = np.mean([-g.radial_force(delta, 0.0, p)[0] for p in phases])
        closed = g.n_elements * g.stiffness * (delta - 0.5 * g.clearance) ** 1.5 * harris_jr(eps)
        assert mean == pytest.approx(closed, rel=1e-5)  # 64 cage angles: 4e-7 obtained


# ---------------------------------------------------------------------- in the engine
def _shaft_on_ball_bearings(model: str, clearance: float = 0.0, phase: float = -math.pi / 2, speed: float = 1e-3,
                            disk: float = 60.0, geo=None):  # fmt: skip
    """A symmetric 5-node shaft on two 6205 (or ``geo``) at its ends, a disk in the middle, under
    gravity: each bearing carries half the weight whatever the stiffnesses (statics)."""
    if geo is None:
        geo = gr.RollingBearing.designation("6205", clearance=clearance, cage_phase=phase)
    shaft = gr.Shaft.uniform("s", 5, 0.2, 0.03, model=model)
    bearings = tuple(gr.Bearing.rolling_element(n, geo, 2e3, 2e3) for n in (1, 5))
    system = gr.System((shaft,), (), bearings, (), gr.Drive(input_node=3, input_speed=speed, law="speed"),
                       disks=(gr.Disk(3, disk, 0.05),), gravity=9.81)  # fmt: skip
    weight = 9.81 * (disk + shaft.material.density * math.pi * 0.03**2 / 4 * 0.2)
    return system, geo, weight


@pytest.mark.parametrize("model", ["chain", "fe"])
@pytest.mark.parametrize("phase", [-math.pi / 2, -math.pi / 2 + math.pi / 9])
def test_static_load_deflection_against_harris(model, phase):
    """Zero clearance: delta_r = (F_r / (N_b K J_r(0.5)))^(2/3) (Harris/Stribeck) within 1 %: the discrete
    sum of 9 balls lies within 0.35 % of the integral at every cage angle (so the deflection within
    0.25 %); and the exact discrete answer (a scalar root here) to 1e-7."""
    system, geo, weight = _shaft_on_ball_bearings(model, phase=phase)
    asm = assemble(system)
    q = static_equilibrium(asm)
    load = weight / 2
    harris = (load / (geo.n_elements * geo.stiffness * harris_jr(0.5))) ** (2 / 3)
    exact = brentq(lambda d: discrete_load(geo.stiffness, 1.5, 9, d, 0.0, phase + math.pi / 2) - load, 1e-9, 1e-3,
                   xtol=1e-16)  # fmt: skip
    for node in (1, 5):
        x, y = q[asm.dof[node - 1, 0]], q[asm.dof[node - 1, 1]]
        assert abs(x) < 1e-9 * abs(y)  # the ball set is symmetric about the load line
        assert -y == pytest.approx(harris, rel=0.01)
        assert -y == pytest.approx(exact, rel=1e-7)


def test_static_load_deflection_of_a_roller_bearing():
    """Line contact, zero clearance: delta_r = (F_r / (N_b K J_r(0.5)))^(1/n), n = 10/9, J_r by quadrature
    here (Harris & Kotzalas tabulate J_r(0.5) = 0.2453 for line contact with their n = 1.1; 0.2448 with
    10/9); 13 rollers lie within 0.2 % of the integral at any cage angle."""
    assert harris_jr(0.5, 1.1) == pytest.approx(0.2453, abs=5e-5)
    phase = -math.pi / 2 + 0.1
    geo = gr.RollingBearing("roller", 13, 7.5e-3, 38.5e-3, roller_length=7.5e-3, cage_phase=phase)
    system, _, weight = _shaft_on_ball_bearings("chain", geo=geo)
    asm = assemble(system)
    q = static_equilibrium(asm)
    n = 10 / 9
    closed = (weight / 2 / (13 * geo.stiffness * harris_jr(0.5, n))) ** (1 / n)
    x, y = q[asm.dof[0, 0]], q[asm.dof[0, 1]]
    assert math.hypot(x, y) == pytest.approx(closed, rel=0.01)
    # the exact discrete answer: the load the elements carry at that deflection balances the reaction
    th = phase + 2 * math.pi * np.arange(13) / 13
    Q = geo.stiffness * np.maximum(x * np.cos(th) + y * np.sin(th), 0.0) ** n
    assert np.sum(Q * np.sin(th)) == pytest.approx(-weight / 2, rel=1e-9)
    assert abs(np.sum(Q * np.cos(th))) < 1e-9 * weight


def test_linearised_stiffness_at_zero_clearance():
    """dF/d delta = 3/2 F / delta exactly at zero clearance (F = S(cage) delta^1.5), and the cross
    stiffness sum_j 3/2 K delta_j^0.5 cos^2 theta_j, against dynamics.linear's linearisation."""
    system, geo, weight = _shaft_on_ball_bearings("chain")
    asm = assemble(system)
    q0 = static_equilibrium(asm)
    _, _, K = linearise(asm, q0)
    Kb = K - asm.K.toarray()  # the bearings' part
    th = -math.pi / 2 + 2 * math.pi * np.arange(9) / 9
    for node in (1, 5):
        ix, iy = asm.dof[node - 1, 0], asm.dof[node - 1, 1]
        delta = -q0[iy]
        assert Kb[iy, iy] == pytest.approx(1.5 * (weight / 2) / delta, rel=1e-5)
        d = np.maximum(-delta * np.sin(th), 0.0)
        kxx = float(np.sum(1.5 * geo.stiffness * np.sqrt(d) * np.cos(th) ** 2))
        assert Kb[ix, ix] == pytest.approx(kxx, rel=1e-5)
        assert abs(Kb[ix, iy]) < 1e-6 * Kb[iy, iy]


def test_modes_count_the_rolling_bearings_strain_energy():
    """The element energies (the bearing's from its analytic tangent stiffness) add up to phi^T K phi of
    the central-difference linearisation: the geometric remainder (the cage's coupling to the node's
    angle, here at rest) vanishes; the disk's bounce mode stores its energy in the bearings."""
    from gearrotor.analysis.modes import modal_analysis

    system, _, _ = _shaft_on_ball_bearings("chain", clearance=5e-6, phase=0.2)
    ds = modal_analysis(system).elastic.ds
    lateral = ds["bearing_energy_fraction"].values > 0.5
    assert lateral.any()
    assert np.nanmax(np.abs(ds["geometric_energy_fraction"].values)) < 1e-5


def test_varying_compliance_at_the_ball_pass_frequency():
    """A shaft at 50 Hz under gravity on two 6205 (no other load): the bearing's vertical displacement
    oscillates at N_b f_cage = 3.5848 x 50 Hz (CWRU's BPFO), the spectral peak within one bin (1 / 0.5 s).
    Its lateral modes (linearised, 287 and 328 Hz) lie away from f_vc and 2 f_vc, so no resonance of a
    harmonic outgrows the fundamental."""
    f_shaft = 50.0
    system, geo, weight = _shaft_on_ball_bearings("chain", speed=2 * math.pi * f_shaft, disk=20.0)
    f_vc = 3.5848 * f_shaft
    fn = natural_frequencies(assemble(system))
    assert np.all(np.abs(fn[fn > 1.0][:2, None] / np.array([f_vc, 2 * f_vc]) - 1) > 0.05)
    r = gr.simulate(system, duration=0.5, transient=0.05, sample_dt=1e-4)
    y = r.ds["y"].sel(node=1).values.astype(float)
    spec = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(y.size)))
    freq = np.fft.rfftfreq(y.size, 1e-4)
    band = (freq > 5.0) & (freq < 2000.0)
    peak = freq[band][np.argmax(spec[band])]
    assert abs(peak - f_vc) <= freq[1]
    assert np.max(spec[band]) > 1e4 * np.median(spec[band])
    # the bearing loads are the Hertz loads: their mean carries half the weight
    assert float(r.ds["bearing_fy"].isel(bearing=0).mean()) == pytest.approx(-0.5 * weight, rel=1e-3)


def test_energy_holds_the_hertz_potential():
    """-dU/dq of dynamics.energy (central differences here) is the kernel's force on the bearing DOF."""
    system, _, _ = _shaft_on_ball_bearings("chain", clearance=5e-6, phase=0.3)
    asm = assemble(replace(system, gravity=0.0))
    q = np.zeros(asm.n_dof)
    ix, iy = asm.dof[0, 0], asm.dof[0, 1]
    q[ix], q[iy] = 8e-6, -11e-6
    f = generalized_forces(asm, 0.0, q, np.zeros(asm.n_dof))
    for i in (ix, iy):
        h = 1e-10
        qp, qm = q.copy(), q.copy()
        qp[i] += h
        qm[i] -= h
        dU = (energy(asm, 0.0, qp, 0 * q)[1] - energy(asm, 0.0, qm, 0 * q)[1]) / (2 * h)
        assert -dU == pytest.approx(f[i], rel=1e-6)


@pytest.fixture(scope="module")
def rolling_presets():
    out = {}
    for name in ("paper", "paper-fe"):
        s = gr.presets.preset(name)
        geo = gr.RollingBearing.designation("6205")
        out[name] = replace(s, bearings=tuple(gr.Bearing.rolling_element(b.node, geo, b.cx, b.cy) for b in s.bearings))
    return out


@pytest.mark.parametrize("name", ["paper", "paper-fe"])
def test_presets_on_ball_bearings_run_and_carry_the_weight(rolling_presets, name):
    """Both shaft models: the bearings' loads at the static state (the first sample) carry the weight
    of shafts and gears computed here from their dimensions; a short run stays bounded."""
    s = rolling_presets[name]
    weight = s.gravity * (sum(g.mass for g in s.gears) + sum(
        sh.material.density * math.pi / 4 * sum((d * d - di * di) * l for d, di, l in
                                                zip(sh.outer_diameters, sh.inner_diameters, sh.segment_lengths))
        for sh in s.shafts))  # fmt: skip
    r = gr.simulate(s, duration=0.004, transient=0.0, sample_dt=1e-4)
    fy0 = r.ds["bearing_fy"].isel(time=0).values.astype(float)
    fx0 = r.ds["bearing_fx"].isel(time=0).values.astype(float)
    assert float(np.sum(fy0)) == pytest.approx(-weight, rel=1e-4)  # float32 output
    assert abs(float(np.sum(fx0))) < 1e-4 * weight + 1e-3 * np.max(np.abs(fx0))
    assert np.all(np.isfinite(r.ds["dte"].values)) and float(np.max(np.abs(r.ds["y"].values))) < 1e-3


@pytest.mark.parametrize("name", ["paper", "paper-fe"])
def test_reduced_model_keeps_rolling_bearings_on_the_boundary(rolling_presets, name):
    s = rolling_presets[name]
    asm = assemble(s)
    bearing_dofs = {int(asm.dof[b.node - 1, c]) for b in s.bearings for c in range(3)}
    assert bearing_dofs <= set(boundary_dofs(asm, "nonlinear").tolist())
    basis = reduce(asm, Reduction(cutoff=math.inf), s)  # all modes: the reduced rhs is the full one
    q0 = static_equilibrium(asm)
    rng = np.random.default_rng(5)
    q = q0 + rng.normal(scale=1e-7, size=asm.n_dof)
    qd = rng.normal(scale=1e-4, size=asm.n_dof)
    dyf = evaluate_rhs(asm, 0.0123, np.concatenate([q, qd]))
    Ti = np.linalg.inv(basis.T)
    dyr = evaluate_rhs(asm, 0.0123, np.concatenate([Ti @ (q - basis.c), Ti @ qd]), reduced_params(asm, basis))
    nr = basis.n_r
    acc = basis.T @ dyr[nr:]
    assert np.max(np.abs(acc - dyf[asm.n_dof:])) <= 1e-8 * np.max(np.abs(dyf[asm.n_dof:]))
    red = reduce(asm, Reduction(), s)
    q_r = reduced_equilibrium(asm, red, q0)
    assert np.max(np.abs(red.expand(q_r) - q0)) <= 1e-9 * np.max(np.abs(q0))


def test_preloaded_bearing_stiffness_without_load():
    """No load: the shaft rests centred. A preload (negative clearance: every element compressed by
    delta_0 = -P_d/2 at rest) gives the isotropic stiffness sum_j 3/2 K delta_0^0.5 cos^2 theta_j
    = 3/4 N_b K delta_0^0.5 (sum of cos^2 over N_b >= 3 equally spaced angles = N_b/2)."""
    system, geo, _ = _shaft_on_ball_bearings("chain", phase=0.37)
    free = assemble(replace(system, gravity=0.0))
    assert np.max(np.abs(static_equilibrium(free))) == 0.0
    pre = replace(geo, clearance=-4e-6)
    asm = assemble(replace(system, gravity=0.0, bearings=tuple(replace(b, rolling=pre) for b in system.bearings)))
    q0 = static_equilibrium(asm)
    assert np.max(np.abs(q0)) < 1e-15
    Kb = linearise(asm, q0)[2] - asm.K.toarray()
    k = 0.75 * 9 * geo.stiffness * math.sqrt(2e-6)
    for c in (0, 1):
        assert Kb[asm.dof[0, c], asm.dof[0, c]] == pytest.approx(k, rel=1e-6)
    assert abs(Kb[asm.dof[0, 0], asm.dof[0, 1]]) < 1e-6 * k


def test_numpy_baseline_refuses_rolling_bearings(rolling_presets):
    from gearrotor.benchmarks.baseline import BaselineModel

    with pytest.raises(NotImplementedError, match="rolling-element"):
        BaselineModel(rolling_presets["paper"])


# ---------------------------------------------------------------------- configuration
_TOML = """
[[shaft]]
name = "s"
nodes = 5
length = "200 mm"
outer_diameter = "30 mm"

[[disk]]
node = 3
mass = 60.0
polar_inertia = 0.05

[[bearing]]
node = 1
type = "ball"
designation = "6205"
clearance = "20 um"
cx = 2000.0
cy = 2000.0

[[bearing]]
node = 5
type = "roller"
n_elements = 13
element_diameter = "7.5 mm"
pitch_diameter = "38.5 mm"
roller_length = "7.5 mm"

[drive]
input_node = 3
input_speed = "3000 rpm"
law = "speed"
"""


def test_config_keys_and_round_trip():
    """Read with units, written back by ``gearrotor.config.dumps``, read again to the same bearings."""
    system, options = loads(_TOML)
    b0, b1 = system.bearings
    assert b0.kind == "ball" and b0.rolling.n_elements == 9 and b0.rolling.clearance == pytest.approx(20e-6)
    assert b0.rolling.element_diameter == pytest.approx(D_6205) and b0.cx == 2000.0
    assert b1.kind == "roller" and b1.rolling.roller_length == pytest.approx(7.5e-3) and b1.kx == 0.0
    system2, _ = loads(dumps(system, options))
    assert system2.bearings == system.bearings


def test_studies_vary_the_geometry_by_config_path():
    """A study's parameter ``bearing[0].clearance`` (gearrotor.studies.parameters) reaches the element."""
    from gearrotor.studies.parameters import base_config, build

    system, _ = loads(_TOML)
    varied, _ = build(base_config(system), {"bearing[0].clearance": "35 um", "bearing[1].n_elements": 14})
    assert varied.bearings[0].rolling.clearance == pytest.approx(35e-6)
    assert varied.bearings[1].rolling.n_elements == 14
    assert varied.bearings[0].rolling.n_elements == 9


@pytest.mark.parametrize(
    ("old", "new", "field", "words"),
    [('type = "ball"\ndesignation = "6205"', 'type = "ball"\ndesignation = "6205"\nkx = 1e8', "bearing[0].kx", "unknown"),
     ('designation = "6205"', 'designation = "9999"', "bearing[0].designation", "6205"),
     ('type = "ball"', 'type = "needle"', "bearing[0].type", "roller"),
     ('n_elements = 13', 'n_elements = 2', "bearing[1].n_elements", ">= 3"),
     ('clearance = "20 um"', 'clearance = "20 mm"', "bearing[0].clearance", "units"),
     ('roller_length = "7.5 mm"', '', "bearing[1].roller_length", "missing"),
     ('pitch_diameter = "38.5 mm"', 'pitch_diameter = "5 mm"', "bearing[1].pitch_diameter", "exceed"),
     ('designation = "6205"', 'designation = "6205"\ninner_conformity = 0.45', "bearing[0].inner_conformity", "(0.5, 1)")],
)  # fmt: skip
def test_bad_rolling_bearing_names_the_field(old, new, field, words):
    text = _TOML.replace(old, new, 1)
    assert text != _TOML
    with pytest.raises(ConfigError) as e:
        loads(text)
    assert e.value.field == field and words in e.value.message
