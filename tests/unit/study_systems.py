"""Small, fast systems for the study tests: the Kahraman-Singh oscillator and a light gear pair.

Module-level functions, so that they pickle into worker processes.
"""

from __future__ import annotations

import math

import gearrotor as gr

# ---------------------------------------------------------------------- Kahraman-Singh (B5)
#: MODEL.md B5: x'' + 2 zeta x' + f(x) = F_m + F_ah Omega^2 cos(Omega tau), f the dead zone of half-width 1.
ZETA, F_M, F_AH = 0.05, 0.1, 0.1
#: Physical scales (any consistent choice gives the same nondimensional problem).
B0 = 1e-6  # half backlash = the unit length of x (m)
K_MESH = 1e7  # mesh stiffness, k_single = k_double (N/m)
Z_A, Z_B, MODULE = 25, 30, 2e-3
ALPHA0 = math.radians(20.0)
R_BA = MODULE * Z_A / 2 * math.cos(ALPHA0)  # pinion base radius (m)
R_BB = MODULE * Z_B / 2 * math.cos(ALPHA0)
J_A = 0.01 * R_BA**2  # pinion inertia: equivalent mass J_a / r_ba^2 = 0.01 kg
J_B = 1e4 * J_A * (R_BB / R_BA) ** 2  # gear 1e4 times heavier along the line of action
M_E = 1.0 / (R_BA**2 / J_A + R_BB**2 / J_B)  # equivalent mass of the mesh DOF (kg)
OMEGA_N = math.sqrt(K_MESH / M_E)  # natural frequency of the mesh DOF (rad/s)
K_BEARING = 1e11  # 1e4 k: the lateral compliance changes omega_n by 1e-4


def ks_forcing_amplitude(Omega: float) -> float:
    """Static TE amplitude A (m) that gives F_ah Omega^2 cos(Omega tau) (see :func:`ks_system`)."""
    return F_AH * B0 / math.sqrt(1.0 + (2.0 * ZETA / Omega) ** 2)


def ks_speed(Omega: float) -> float:
    """Input speed (rad/s) at which the mesh frequency is Omega omega_n."""
    return Omega * OMEGA_N / Z_A


def ks_system(speed: float) -> gr.System:
    """The Kahraman-Singh backlash oscillator (MODEL.md B5) built from gearrotor's elements.

    A pinion (teeth z_a, base radius r_ba, inertia J_a) drives a gear 1e4 times heavier (as seen
    along the line of action) through a mesh of constant stiffness k (k_single = k_double),
    half backlash b0 and ``linear`` kinematics, on bearings 1e4 k stiff with light shaft stubs
    (density 1 kg/m^3; shear and Young's moduli 1e3 Pa, so the stubs neither add inertia nor
    couple), gravity off. With the gear's rotation negligible, the pinion's rotation carries the
    transmission error p = r_ba theta_a, and delta = p - e_s, e_s = A cos(z_a phi_a) the static
    transmission error (``Mesh.static_te``), at the mesh frequency omega = z_a Omega_in.

    Damping: B5's damper acts always, also while the teeth are separated, whereas the mesh
    damper acts only in contact. So the mesh damping ratio is 0 and the damper is the motor
    slope of the ``motor`` drive law, c_d (N m s/rad) on the pinion's speed. Along the line of
    action this is c = c_d / r_ba^2 on p' = delta' + e_s'. The pinion's equation,
    J_a theta_a'' = T_in - c_d theta_a' - r_ba F, divided by r_ba, is

        m delta'' + c delta' + k f(delta) = T_in / r_ba - m e_s'' - c e_s'
                                          = F_m + A (m omega^2 cos(omega t) + c omega sin(omega t)),

    m = J_a / r_ba^2 (= M_E to 1e-4), f the dead zone of half-width b0. With x = delta / b0,
    tau = omega_n t, omega_n^2 = k / m, Omega = omega / omega_n:

        x'' + 2 zeta x' + f(x) = F_m / (k b0) + (A / b0) Omega^2 sqrt(1 + (2 zeta / Omega)^2) cos(Omega tau - psi),

    so zeta = c / (2 m omega_n), i.e. c_d = 2 zeta omega_n m r_ba^2; the input torque
    T_in = F_m k b0 r_ba (the load on the gear balances it); and A = F_ah b0 / sqrt(1 +
    (2 zeta / Omega)^2), which depends on the speed, so the system is a function of it. The phase
    psi does not change a steady state. X, B5's amplitude, is half the peak-to-peak of x.
    The mesh position, hence e_s, is indexed by the actual pinion angle; its deviation z_a
    theta_a ~ z_a b0 / r_ba = 1e-3 rad is negligible.
    """
    Omega = speed * Z_A / OMEGA_N
    stub = gr.Material(youngs_modulus=1e3, shear_modulus=1e3, density=1.0)
    shafts = (gr.Shaft.uniform("pinion_shaft", 2, 0.1, 0.02, material=stub, damping_coefficient=0.0),
              gr.Shaft.uniform("gear_shaft", 2, 0.1, 0.02, material=stub, damping_coefficient=0.0))  # fmt: skip
    gears = (gr.Gear("pinion", 1, Z_A, MODULE, ALPHA0, 0.02, mass=1.0, polar_inertia=J_A),
             gr.Gear("gear", 3, Z_B, MODULE, ALPHA0, 0.02, mass=1.0, polar_inertia=J_B))  # fmt: skip
    c_brg = 2 * 0.1 * math.sqrt(K_BEARING * 1.0)
    bearings = (gr.Bearing(1, K_BEARING, K_BEARING, c_brg, c_brg), gr.Bearing(2, 1e3, 1e3, 0.01, 0.01),
                gr.Bearing(3, K_BEARING, K_BEARING, c_brg, c_brg), gr.Bearing(4, 1e3, 1e3, 0.01, 0.01))  # fmt: skip
    mesh = gr.Mesh("pinion", "gear", k_single=K_MESH, k_double=K_MESH, damping_ratio=0.0, backlash=B0,
                   kinematics="linear", static_te=((ks_forcing_amplitude(Omega), 0.0),), name="mesh")  # fmt: skip
    drive = gr.Drive(input_node=1, input_speed=speed, input_torque=F_M * K_MESH * B0 * R_BA, output_node=3,
                     law="motor", motor_slope=2 * ZETA * OMEGA_N * M_E * R_BA**2)  # fmt: skip
    return gr.System(shafts, gears, bearings, (mesh,), drive, gravity=0.0, name="Kahraman-Singh").validate()


# ---------------------------------------------------------------------- a light gear pair
def small_pair(bow: float = 0.0, phase: float = 0.0, speed_rpm: float = 2000.0) -> gr.System:
    """The paper's gear pair on two 3-node shafts (bearings at the ends, gears mid-span), kink
    bow ``bow`` (m) at phase ``phase`` (rad) at the pinion: 18 DOF, a few ms per short run."""
    shafts = (gr.Shaft.uniform("pinion_shaft", 3, 0.2, 0.02), gr.Shaft.uniform("gear_shaft", 3, 0.2, 0.02))
    alpha0 = math.radians(20.0)
    gears = (gr.Gear("pinion", 2, 25, 2e-3, alpha0, 20e-3, mass=0.3083, polar_inertia=0.96e-4),
             gr.Gear("gear", 5, 30, 2e-3, alpha0, 20e-3, mass=0.4439, polar_inertia=2.0e-4))  # fmt: skip
    bearings = tuple(gr.Bearing(n, 6.56e8, 6.56e8, 1.8e3, 1.8e3) for n in (1, 3, 4, 6))
    mesh = gr.Mesh("pinion", "gear", k_single=2.43e8, k_double=4.27e8, damping_ratio=0.07, backlash=40e-6, name="mesh")
    drive = gr.Drive(input_node=2, input_speed=gr.rpm(speed_rpm), input_torque=20.0, output_node=5, law="speed")
    bows = (gr.Bow("pinion_shaft", bow, phase, shape="kink", node=2),) if bow > 0 else ()
    return gr.System(shafts, gears, bearings, (mesh,), drive, bows=bows, gravity=9.81, name="small pair").validate()
