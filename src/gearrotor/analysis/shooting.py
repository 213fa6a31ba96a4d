"""Shooting for a periodic orbit: its options, the scaled (multiple) shooting residual and
Jacobian, and the Gauss-Newton iteration (docs/analyses.md, "Periodic orbits, their
continuation and stability").

Newton (Gauss-Newton, least squares) solves the periodicity condition y(t0 + T) = y(t0) of
the period map (:class:`~gearrotor.analysis.period_map.FlowMap`), single or multiple shooting
over ``segments`` arcs, with the Jacobian (the monodromy matrix) by central differences of
the integrated map, component by component, on coordinates scaled by :func:`state_scale`. A
phase condition pins theta of the input node at t0 where the rotation is free (``torque`` and
``motor`` laws); under ``speed`` the input's theta and speed are held and left out of the
unknowns. :func:`gearrotor.analysis.periodic.find_periodic_orbit` drives it, or the
matrix-free Newton-Krylov iteration of :mod:`gearrotor.analysis.krylov` for large systems
(:func:`jacobian_method`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigError, SimulationError

if TYPE_CHECKING:  # pragma: no cover
    from .period_map import FlowMap


# ---------------------------------------------------------------------- options
@dataclass(frozen=True)
class ShootingOptions:
    """How :func:`find_periodic_orbit` solves for a periodic orbit.

    Parameters
    ----------
    segments : int
        Shooting arcs over the period (1: single shooting); must divide the steps per period.
    tol : float
        Convergence: largest periodicity residual, in units of each component's scale (-).
    max_iter : int
        Newton iterations at most.
    fd_step : float
        Central-difference step, relative to each component's scale (-).
    settle_periods : int
        Periods integrated from the start state before the Newton iteration (the start guess).
    samples_per_period : int
        Sets the RK4 step as a time-domain run so sampled (:class:`FlowMap`).
    min_samples : int
        Samples per period of the orbit's record (its metrics).
    mesh : int
        The mesh whose metrics :meth:`PeriodicOrbit.summary` gives.
    stability_tol : float
        A multiplier counts as outside the unit circle above 1 + ``stability_tol`` (-).
    threads : int
        Threads for the columns of the finite-difference Jacobian (the integrator runs
        without the GIL); 1 by default.
    jacobian : str
        ``"dense"``: the monodromy matrix column by column (central differences, 2 x the
        unknowns period integrations), all multipliers. ``"krylov"``: matrix-free
        Newton-Krylov (:mod:`gearrotor.analysis.krylov`: one integration per product, GMRES,
        single shooting only) and the ``krylov_multipliers`` largest multipliers by Arnoldi.
        ``"auto"`` (default): ``"krylov"`` from :data:`KRYLOV_FROM` unknowns on (the paper
        preset's 120) with one segment, ``"dense"`` below (B5's 24: there the dense Jacobian
        is cheap and gives every multiplier).
    krylov_tol : float
        Relative residual at which GMRES stops (-).
    krylov_maxiter : int
        GMRES iterations (products) at most per linear solve.
    krylov_multipliers : int
        Floquet multipliers computed by Arnoldi (the largest in modulus).
    saltation : bool
        Give the orbit's monodromy and multipliers with the saltation matrices of the mesh's
        contact changes (:func:`gearrotor.analysis.saltation.saltation_monodromy`: one more
        dense monodromy, 2 x the unknowns period integrations, on the dense path). Needed for
        the multipliers of a *damped* mesh that changes contact, which the differences of
        the stepped-over map miss (docs/analyses.md, "Limits"); off by default. On the
        Newton-Krylov path of :func:`find_periodic_orbit` the corrected monodromy is only
        applied (:class:`~gearrotor.analysis.saltation.SaltationOperator`, one period
        integration per product) and its ``krylov_multipliers`` largest found by Arnoldi.
    locate_contacts : bool or None
        Locate the mesh's contact changes in the period integrations
        (:class:`~gearrotor.solvers.base.SolverOptions`, :mod:`gearrotor.solvers.rk4`): the
        period map is then continuous in the state and its differences carry the damper's
        force jump (the saltation) themselves. Stepped over, the jumps make the map
        discontinuous where a contact change crosses a stage time of a step, and Newton's
        iterations and the continuation stall there (docs/analyses.md, "Limits"). ``None``
        (default): located, unless ``saltation`` (which corrects the differences of the
        stepped-over map instead; both together are refused).
    stall_tol : float
        Also converged where the residual stops decreasing below this (-): the floor left by
        the kinks of the discrete map (contact changes stepped over, ``locate_contacts=False``)
        or by the slow drift of
        a free mean speed (``torque`` law, whose orbit is periodic only to that drift).
    """

    segments: int = 1
    tol: float = 1e-9
    max_iter: int = 25
    fd_step: float = 1e-6
    settle_periods: int = 20
    samples_per_period: int = 64
    min_samples: int = 256
    mesh: int = 0
    stability_tol: float = 1e-5
    stall_tol: float = 1e-6
    threads: int = 1
    jacobian: str = "auto"
    krylov_tol: float = 1e-5
    krylov_maxiter: int = 80
    krylov_multipliers: int = 8
    saltation: bool = False
    locate_contacts: bool | None = None

    def __post_init__(self):
        if not isinstance(self.saltation, bool):
            raise ConfigError("periodic.saltation", f"expected true or false, got {self.saltation!r}")
        if self.locate_contacts is not None and not isinstance(self.locate_contacts, bool):
            raise ConfigError("periodic.locate_contacts", f"expected true, false or None, got {self.locate_contacts!r}")
        if self.locate_contacts and self.saltation:
            raise ConfigError("periodic.locate_contacts", "the located contact changes already carry the damper's "
                              "jump that saltation adds to the stepped-over map: set one of them to false")  # fmt: skip
        if self.jacobian not in ("auto", "dense", "krylov"):
            raise ConfigError("periodic.jacobian", f"expected 'auto', 'dense' or 'krylov', got {self.jacobian!r}")
        if not (math.isfinite(self.krylov_tol) and 0 < self.krylov_tol < 1):
            raise ConfigError("periodic.krylov_tol", f"expected a number in (0, 1), got {self.krylov_tol!r}")
        for key in ("segments", "max_iter", "samples_per_period", "min_samples", "threads", "krylov_maxiter",
                    "krylov_multipliers"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ConfigError(f"periodic.{key}", f"expected an integer >= 1, got {v!r}")
        if not (isinstance(self.settle_periods, int) and self.settle_periods >= 0):
            raise ConfigError("periodic.settle_periods", f"expected an integer >= 0, got {self.settle_periods!r}")
        for key in ("tol", "fd_step"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"periodic.{key}", f"expected a positive number, got {v!r}")

    @property
    def contacts(self) -> bool:
        """Whether the period integrations locate the contact changes (``locate_contacts``
        resolved)."""
        return (not self.saltation) if self.locate_contacts is None else self.locate_contacts


# ---------------------------------------------------------------------- the shooting problem
def state_scale(flow: FlowMap, y0: np.ndarray, t0: float) -> np.ndarray:
    """A scale (SI) per state component: its peak-to-peak over one period from ``y0``, at least
    the physical scale of its kind: L (the largest peak-to-peak of a DTE over the period, at
    least 1 nm) for displacements, L / r_b (r_b the largest base radius) for rotations, L / l
    (l the shortest shaft) for tilts, and those times the mesh frequency (rad/s) for the rates.

    Tolerances and differencing steps are relative to it: a component that hardly moves (a
    support 10^4 times stiffer than the mesh) is solved to the accuracy of the mesh's motion,
    not of its own, so that the small kinks of the discrete period map where a contact change
    crosses an RK4 stage (where the contact changes are stepped over) stay below the tolerance.
    """
    from ..mesh.kinematics import MO_DTE

    _, out = flow.sample_raw(y0, t0, min_samples=64)
    n = flow.n
    asm = flow.assembly
    sys = flow.system
    ptp = np.concatenate([np.ptp(out.q, axis=0), np.ptp(out.qd, axis=0)])
    L = max(float(np.max(np.ptp(out.mesh[:, :, MO_DTE], axis=0))) if out.mesh.size else 0.0, 1e-9)
    rb = max((float(g.base_radius) for g in sys.gears), default=0.05)
    length = min((float(np.sum(sh.segment_lengths)) for sh in sys.shafts), default=0.1)
    wm = 2 * math.pi * max((sys.mesh_geometry(m).mesh_frequency for m in sys.meshes), default=1.0 / flow.period)
    floors = [(asm.dof[:, :2].ravel(), L), (asm.dof[:, 2], L / rb)]
    if asm.tilt.size and np.any(asm.tilt >= 0):
        floors.append((asm.tilt[asm.tilt >= 0].ravel(), L / max(length, 1e-3)))
    s = np.zeros(2 * n)
    for idx, floor in floors:
        idx = np.asarray(idx, dtype=int)
        s[idx] = np.maximum(ptp[idx], floor)
        s[idx + n] = np.maximum(ptp[idx + n], floor * wm)
    return s


class _Shooting:
    """Residual and Jacobian of (multiple) shooting on the free, scaled components."""

    def __init__(self, flow: FlowMap, t0: float, scale: np.ndarray, segments: int, fd_step: float,
                 fixed: np.ndarray, threads: int = 1):  # fmt: skip
        if flow.steps % segments:
            raise ConfigError("periodic.segments",
                              f"{segments} segments do not divide the {flow.steps} steps per period")
        self.flow, self.t0, self.D, self.m, self.h = flow, t0, scale, segments, fd_step
        self.N = 2 * flow.n
        held = flow.held
        self.free = np.array([i for i in range(self.N) if i not in held])
        self.fixed = fixed.copy()  # the full state's held components come from here
        self.seg_steps = flow.steps // segments
        self.pin = flow.phase_index
        self.nf = self.free.size
        self.threads = max(1, int(threads))

    def full(self, x: np.ndarray) -> np.ndarray:
        y = self.fixed.copy()
        y[self.free] = x * self.D[self.free]
        return y

    def times(self) -> list[float]:
        return [self.t0 + j * self.seg_steps * self.flow.dt for j in range(self.m)]

    def segment(self, x: np.ndarray, j: int) -> np.ndarray:
        """Scaled free end state of segment j from scaled free start x."""
        y = self.flow(self.full(x), self.times()[j], self.seg_steps)
        return y[self.free] / self.D[self.free]

    def residual(self, X: np.ndarray) -> np.ndarray:
        """Periodicity (and continuity) residuals, scaled; X holds the m segment starts."""
        xs = X.reshape(self.m, self.nf)
        r = [self.segment(xs[j], j) - xs[(j + 1) % self.m] for j in range(self.m)]
        return np.concatenate(r)

    def segment_jacobian(self, x: np.ndarray, j: int) -> np.ndarray:
        """Central differences, column by column (in ``threads`` threads: the compiled
        integrator releases the GIL; the columns are the same whatever the number)."""
        def column(k):
            xp, xm = x.copy(), x.copy()
            xp[k] += self.h
            xm[k] -= self.h
            return (self.segment(xp, j) - self.segment(xm, j)) / (2 * self.h)

        J = np.empty((self.nf, self.nf))
        if self.threads > 1:
            from concurrent.futures import ThreadPoolExecutor

            self.flow._simulation(self.seg_steps, 0)  # built before the threads share it
            with ThreadPoolExecutor(self.threads) as pool:
                for k, col in enumerate(pool.map(column, range(self.nf))):
                    J[:, k] = col
        else:
            for k in range(self.nf):
                J[:, k] = column(k)
        return J

    def jacobian(self, X: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        xs = X.reshape(self.m, self.nf)
        blocks = [self.segment_jacobian(xs[j], j) for j in range(self.m)]
        nf, m = self.nf, self.m
        J = np.zeros((m * nf, m * nf))
        for j in range(m):
            J[j * nf:(j + 1) * nf, j * nf:(j + 1) * nf] = blocks[j]
            jj = (j + 1) % m
            J[j * nf:(j + 1) * nf, jj * nf:(jj + 1) * nf] -= np.eye(nf)
        return J, blocks

    def phase_row(self) -> np.ndarray | None:
        """The row of the phase condition (theta of the input node at t0 fixed), or None."""
        if self.pin < 0:
            return None
        row = np.zeros(self.m * self.nf)
        row[int(np.nonzero(self.free == self.pin)[0][0])] = 1.0
        return row


def monodromy_from(blocks: list[np.ndarray]) -> np.ndarray:
    """The monodromy matrix: the product of the segment Jacobians, last segment first."""
    M = blocks[0]
    for B in blocks[1:]:
        M = B @ M
    return M


#: Unknowns from which ``jacobian = "auto"`` picks the Newton-Krylov path.
KRYLOV_FROM = 100


def jacobian_method(options: ShootingOptions, n_unknowns: int) -> str:
    """``"dense"`` or ``"krylov"``: ``options.jacobian``, with ``"auto"`` resolved (see
    :class:`ShootingOptions`)."""
    if options.jacobian != "auto":
        if options.jacobian == "krylov" and options.segments != 1:
            raise ConfigError("periodic.segments", "the Newton-Krylov shooting (jacobian = 'krylov') is single "
                              f"shooting: expected segments = 1, got {options.segments}")  # fmt: skip
        return options.jacobian
    return "krylov" if options.segments == 1 and n_unknowns >= KRYLOV_FROM else "dense"


def _gauss_newton_step(J: np.ndarray, r: np.ndarray) -> np.ndarray:
    return np.linalg.lstsq(J, -r, rcond=None)[0]


def backtrack(X: np.ndarray, dX: np.ndarray, err: float, evaluate):
    """Backtracking on the largest residual along the Newton step ``dX`` from ``X``.

    The step is halved (at most six times, not below 0.1) until the residual falls below
    ``err`` (a failed integration counts as an infinite residual). ``evaluate(Z)`` returns
    (whatever goes with the residual, the residual). Returns (Z, that, residual, its largest
    component, inf if not finite) at the step taken.
    """
    lam = 1.0
    for _ in range(6):
        Xn = X + lam * dX
        try:
            extra, rn = evaluate(Xn)
        except SimulationError:
            extra, rn = None, np.array([np.inf])
        if np.all(np.isfinite(rn)) and np.max(np.abs(rn)) < err * (1 - 1e-4 * lam) or lam < 0.1:
            break
        lam *= 0.5
    return Xn, extra, rn, (float(np.max(np.abs(rn))) if np.all(np.isfinite(rn)) else math.inf)


def newton(sh: _Shooting, X: np.ndarray, tol: float, max_iter: int, stall_tol: float = 1e-6):
    """Gauss-Newton on the shooting residuals and the phase condition; returns
    (X, J, blocks, residual, iterations) with J and blocks at the returned X.

    Converged when the largest scaled residual is at most ``tol``, or when it stalls (a step
    that reduces it by less than a tenth) at most ``stall_tol``: the floor that the kinks of
    the discrete map, or the slow drift of a free mean speed (``torque`` law), leave.
    """
    row = sh.phase_row()
    target = X[row.astype(bool)].copy() if row is not None else None
    r = sh.residual(X)
    for it in range(max_iter + 1):
        if not np.all(np.isfinite(r)):
            raise SimulationError("shooting diverged (a non-finite state)")
        err = float(np.max(np.abs(r)))
        J, blocks = sh.jacobian(X)
        if err <= tol:
            return X, J, blocks, err, it
        if it == max_iter:
            break
        if row is not None:
            A = np.vstack([J, row])
            b = np.concatenate([r, X[row.astype(bool)] - target])
        else:
            A, b = J, r
        dX = _gauss_newton_step(A, b)
        Xn, _, rn, en = backtrack(X, dX, err, lambda Z: (None, sh.residual(Z)))
        if en > 0.9 * err and err <= stall_tol:
            return X, J, blocks, err, it  # stalled at the floor
        X, r = Xn, rn
    raise SimulationError(f"shooting did not converge in {max_iter} Newton iterations (residual {err:.3g} of the "
                          "state scale): start closer to the orbit (more settle_periods) or use more segments")  # fmt: skip


__all__ = ["ShootingOptions", "state_scale", "monodromy_from", "jacobian_method", "KRYLOV_FROM", "backtrack", "newton"]
