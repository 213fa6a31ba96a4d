"""How far one right-hand-side evaluation is from the machine's limit (``gearrotor bench``).

:func:`rhs_nanoseconds` times the compiled right-hand side inside the integrator (best of
several repeats). :func:`work` counts, from the kernel's arrays, the floating-point operations
and the bytes one evaluation reads and writes (an estimate: each loop of
:mod:`gearrotor.dynamics.kernel` and :mod:`gearrotor.dynamics.mass` by its operations per
item; a transcendental function counted as :data:`TRANSCENDENTAL_FLOPS`). :func:`peaks`
measures one core: the double-precision peak as a one-thread matrix product, and the read
bandwidth of an array the size of the kernel's working set (which stays in cache), summed
with vector instructions. The
roofline time is the larger of flops / peak and bytes / bandwidth; the ratio measured /
roofline says how far the kernel is from the limit (docs/performance.md).
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the kernel cache location, before the first njit)

#: Flops counted for one sqrt, acos, atan2, cos or sin.
TRANSCENDENTAL_FLOPS = 20


def rhs_nanoseconds(system, span: float = 0.02, repeats: int = 3) -> float:
    """Time of one right-hand-side evaluation inside the compiled RK4 (ns): the integrator's
    time over its evaluations, on a run sampled once per step (so that no sample costs an
    extra evaluation); best of ``repeats``. It includes the few operations per step of RK4
    itself (the stage sums), about 6 n_dof flops per evaluation."""
    from ..simulation import Simulation, SimulationOptions

    sim = Simulation(system, SimulationOptions(transient=0.0, duration=span))
    sim = Simulation(system, SimulationOptions(transient=0.0, duration=span, sample_dt=sim.dt))
    sim.run()
    best = np.inf
    for _ in range(repeats):
        st = sim.run().stats
        best = min(best, st["kernel_s"] / st["rhs_evaluations"])
    return best * 1e9


def work(asm) -> dict:
    """Floating-point operations and bytes of one evaluation (estimates, see the module docstring)."""
    P = asm.params()
    n, nd = asm.n_nodes, asm.n_dof
    ecc = int(np.count_nonzero(asm.node_f[:, 2]))
    bowed = int(P.bowed.shape[0])
    pairs = 1 + int(np.any(asm.tilt >= 0))
    springs = int(P.spr_i.shape[0])
    nnz_k, nnz_g, nnz_m = int(P.kv.shape[0]), int(P.gv.shape[0]), int(P.mv.shape[0])
    meshes, brg, trq = int(asm.mesh_i.shape[0]), int(asm.brg_i.shape[0]), int(asm.trq_i.shape[0])
    nodal = P.mass_kind.ndim == 1
    flops = (
        nd * 1  # f = gravity, scratch
        + n * 14 + 2 * 2 * TRANSCENDENTAL_FLOPS  # node angles: phi, the rotation series; fresh cos/sin per shaft
        + ecc * 8  # eccentric gravity
        + bowed * pairs * 10 + bowed * pairs * 4  # rotated bow and its rates; the bow torques
        + springs * 8  # two-DOF springs and dampers
        + nnz_k * 4 + nnz_g * 2 + nd * 2  # CSR K and C; gyroscopic moments
        + brg * 8 + trq * 3
        + meshes * (90 + 4 * TRANSCENDENTAL_FLOPS)  # kinematics: sqrt, acos, atan2, floor
        + (n * 12 + ecc * 20 if nodal else nnz_m * 2 + nd * 2 + ecc * 60 + ecc * ecc * 40)  # mass solve
        + nd  # dq/dt = qd
        + 6 * 2 * nd  # the RK4 stage sums, per evaluation
    )
    arrays = [P.node_f, P.dof, P.bow0, P.spr_i, P.spr_f, P.kp, P.kc, P.kv, P.cv, P.gp, P.gc, P.gv, P.row_node,
              P.grav, P.acc_nom, P.mp, P.mc, P.mv]  # read once
    read = sum(a.nbytes for a in arrays) + 2 * nd * 8 + meshes * 40 * 8
    written = nd * 8 * 2 + n * 8 * 8 + nd * 4 * 8 * 2  # f, dy; the work rows; the scratch (read back)
    return {"flops": float(flops), "bytes": float(read + written), "working_set_bytes": float(read + written)}


@njit(cache=True, error_model="numpy", nogil=True, fastmath=True)
def _read_sum(a, repeats):
    """Sum ``a`` ``repeats`` times (reassociated, so vectorised: it measures reading, not the
    latency of one chain of additions)."""
    s = 0.0
    for _ in range(repeats):
        for i in range(a.shape[0]):
            s += a[i]
        a[0] += 1e-300
    return s


def peaks(working_set_bytes: float) -> dict:
    """One core: double-precision peak (flop/s, one-thread matrix product) and the read
    bandwidth (byte/s) of an array of ``working_set_bytes``."""
    from threadpoolctl import threadpool_limits

    a = np.random.default_rng(0).random((512, 512))
    with threadpool_limits(1):
        a @ a
        best = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            a @ a
            best = min(best, time.perf_counter() - t0)
    flops = 2 * 512**3 / best
    v = np.ones(max(1024, int(working_set_bytes // 8)))
    reps = max(1, int(2e8 // v.nbytes))
    _read_sum(v, 1)
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        _read_sum(v, reps)
        best = min(best, time.perf_counter() - t0)
    return {"peak_flops": flops, "bandwidth_bytes_per_s": v.nbytes * reps / best}


def roofline(system, span: float = 0.02) -> dict:
    """Measured ns per evaluation, the roofline estimate and their ratio for ``system``."""
    from ..dynamics.assembly import assemble

    w = work(assemble(system))
    pk = peaks(w["working_set_bytes"])
    ns = rhs_nanoseconds(system, span)
    limit = max(w["flops"] / pk["peak_flops"], w["bytes"] / pk["bandwidth_bytes_per_s"]) * 1e9
    return {"ns_per_rhs": ns, "roofline_ns": limit, "ratio": ns / limit, "gflops_achieved": w["flops"] / ns,
            **w, **pk}  # fmt: skip


def run(quick: bool = False) -> dict:
    """The roofline figures of the ``paper`` and ``paper-fe`` presets (0.05 mm pinion bow)."""
    from ..model.presets import paper, paper_fe

    span = 0.002 if quick else 0.02
    bow = {"pinion_shaft": 0.05e-3}
    return {name: roofline(system, span) for name, system in (("paper", paper(bow=bow)), ("paper-fe", paper_fe(bow=bow)))}


__all__ = ["rhs_nanoseconds", "work", "peaks", "roofline", "run", "TRANSCENDENTAL_FLOPS"]
