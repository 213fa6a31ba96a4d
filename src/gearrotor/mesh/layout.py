"""The layout of a mesh's parameter rows and outputs, and the codes of the kinematics and modes.

Plain constants of :mod:`.kinematics` (which re-exports them), importable without numba: the
model, the result layout (:mod:`gearrotor.results.dataset`) and the analyses read them. The
compiled code (njit) reads these constants, so this module is part of the kernel cache key
(:mod:`gearrotor._jit`).
"""

KINEMATICS_CODE = {"involute": 0, "paper": 1, "linear": 2}

# float parameters of a mesh
MF_RBA, MF_RBB, MF_L0, MF_GAMMA0, MF_ALPHA0, MF_B0, MF_ZA, MF_EPS = 0, 1, 2, 3, 4, 5, 6, 7
MF_KS, MF_KD, MF_CS, MF_CD, MF_S0, MF_SIGMA, MF_R, MF_INV0, MF_KMEAN, MF_CMEAN = range(8, 18)
MF_N0X, MF_N0Y = 18, 19  # fixed line of action of the `linear` kinematics
MF_NES = 20  # number of harmonics of the static transmission error
MF_ES = 21  # static transmission error: amplitude, phase of mesh harmonics 1..N_ES
N_ES = 8
# tabulated stiffness (models other than rectangular, gearrotor.mesh.stiffness): the number of
# points (0: rectangular k_single / k_double), then k(j/n) (N/m) and c(j/n) (N s/m), j < n
MF_NTAB = MF_ES + 2 * N_ES
MF_TAB = MF_NTAB + 1
N_TAB = 512
#: Points of the periodic table of k(s) that the compiled kernel interpolates (the default
#: sampling of :mod:`gearrotor.mesh.stiffness`, which re-exports it).
TABLE_POINTS = 512
MF_NESTAB = MF_TAB + 2 * N_TAB  # number of points of a tabulated static transmission error
MF_ESTAB = MF_NESTAB + 1  # e_s at s = j / n, j = 0..n-1 (periodic)
N_ESTAB = 256
# the per-revolution table of a mesh with tooth faults or tooth-wise errors (docs/model.md §5,
# "Tooth faults"), held outside the row in ``ForceRows.mesh_rev``: its number of points (0: none),
# its period P in mesh cycles, and whether it holds k and c (1) or only the static TE (0)
MF_NREV = MF_ESTAB + N_ESTAB
MF_PREV = MF_NREV + 1
MF_REVK = MF_NREV + 2
# helical gears (docs/model.md, "Helical gears"): tan(beta_b) times the sign s_h = -sigma h_a
# (0: spur), and the pitch point relative to the centre of gear a (X_a, Y_a) and of gear b
# (X_b, Y_b) (m), the lever arms of the axial force on the tilts
MF_HEL = MF_NREV + 3
MF_XA, MF_YA, MF_XB, MF_YB = MF_HEL + 1, MF_HEL + 2, MF_HEL + 3, MF_HEL + 4
N_MF = MF_HEL + 5

# int parameters of a mesh: nodes, kinematics; for a helical mesh the axial DOF z and the
# first tilt DOF psi_x (psi_y follows it) of gear a and gear b (-1: spur)
MI_NODE_A, MI_NODE_B, MI_KIN = 0, 1, 2
MI_ZA, MI_PA, MI_ZB, MI_PB = 3, 4, 5, 6
N_MI = 7

# stiffness modes (mesh_eval's ``mode``): decided by the mesh position, or imposed
MODE_AUTO, MODE_SINGLE, MODE_DOUBLE = -1, 0, 1

# contact modes (mesh_eval's ``cmode``): decided by delta and b, or the flanks in contact held
# by an integrator that locates the contact changes (bit flags: drive flank, back flank)
CONTACT_AUTO, CONTACT_DRIVE, CONTACT_BACK = -1, 1, 2

# outputs of mesh_eval: MO_F along (MO_NX, MO_NY) is the force of the flank in contact (the
# drive flank where both are, in a tight mesh with a dynamic half backlash b < 0); MO_FB along
# (MO_NBX, MO_NBY) the back flank's where both are in contact, else 0 (docs/model.md §5)
MO_DTE, MO_TE, MO_B, MO_F, MO_K, MO_CONTACT, MO_L, MO_ALPHA, MO_S, MO_FB, MO_NX, MO_NY, MO_DTED, MO_NBX, MO_NBY = range(15)
N_MO = 15
