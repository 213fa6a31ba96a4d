"""The integrators compiled against another right-hand side (the FE kernel).

:mod:`.rk4` and :mod:`.dopri5` call :func:`gearrotor.dynamics.kernel.rhs` and ``record`` as
compiled globals. For a system with beam finite-element shafts the same integrator code is
recompiled here with the globals ``rhs`` and ``record`` taken from
:mod:`gearrotor.dynamics.fe_kernel`; the chain path and its cache are untouched. The rebound
functions are not cached on disk (their names would collide with the chain's entries), so the
first FE run of a process compiles them (seconds).
"""

from __future__ import annotations

import functools
import types

from numba import njit


def _rebind(fn, glb: dict):
    """A fresh (uncompiled) copy of the Python function ``fn`` over the globals ``glb``."""
    py = fn.py_func if hasattr(fn, "py_func") else fn
    return types.FunctionType(py.__code__, glb, py.__name__, py.__defaults__, py.__closure__)


@functools.cache
def fe_solvers() -> tuple:
    """(rk4_samples, dopri5_samples) calling the FE kernel."""
    from ..dynamics import fe_kernel
    from . import dopri5, rk4

    opts = {"error_model": "numpy", "nogil": True}
    g_rk4 = dict(vars(rk4))
    g_rk4["rhs"] = fe_kernel.rhs
    g_rk4["_rk4"] = njit(**opts)(_rebind(rk4._rk4, g_rk4))
    rk4_samples = njit(**opts)(_rebind(rk4.rk4_samples, g_rk4))
    g_dp = dict(vars(dopri5))
    g_dp["rhs"] = fe_kernel.rhs
    g_dp["record"] = fe_kernel.record
    dopri5_samples = njit(**opts)(_rebind(dopri5.dopri5_samples, g_dp))
    return rk4_samples, dopri5_samples


__all__ = ["fe_solvers"]
