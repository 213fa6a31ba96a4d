"""What keeps the CLI from ending in a traceback or a silent wrong answer (docs/reliability.md).

- :func:`terminate_as_interrupt`: SIGTERM is handled like Ctrl-C (the run stops, its
  temporary file is removed, ``error: terminated`` and exit code 143);
- :func:`one_line`: an unexpected error (a numerical failure on extreme input, memory, a
  netCDF library error) becomes one ``error:`` line instead of a traceback
  (``GEARROTOR_DEBUG=1`` shows the traceback);
- :func:`show_warnings`: every warning (plausibility, small step, speed drift) is printed as
  one ``warning:`` line on stderr;
- :func:`load_result`: ``gearrotor info`` on a temporary, truncated, corrupt or empty file
  names the file and what is wrong with it.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
import warnings
from pathlib import Path
from typing import Iterator

import click

from .errors import ConfigError


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like a Ctrl-C."""


def _raise_terminated(signum, frame):
    raise Terminated(f"signal {signum}")


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """While the CLI runs, SIGTERM raises :class:`Terminated` (a KeyboardInterrupt)."""
    previous = None
    if threading.current_thread() is threading.main_thread():
        with contextlib.suppress(ValueError, OSError):
            previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def one_line(exc: BaseException) -> tuple[str, int] | None:
    """The one-line message and exit code of an unexpected error, or None to let it through."""
    if os.environ.get("GEARROTOR_DEBUG"):
        return None
    import numpy as np

    name = type(exc).__name__
    text = " ".join(str(exc).split())[:300]
    if isinstance(exc, MemoryError):
        return (f"out of memory ({text or 'MemoryError'}): expected a shorter duration, a longer sample_dt or a "
                "smaller model", 1)  # fmt: skip
    if isinstance(exc, (ArithmeticError, np.linalg.LinAlgError, RecursionError, ValueError)):
        return (f"the computation failed on this input ({name}: {text}): check the configuration's values (a part "
                "without support, a zero or extreme stiffness, mass or length); gearrotor cannot compute this model",
                1)  # fmt: skip
    if isinstance(exc, RuntimeError) and ("NetCDF" in text or "HDF" in text):
        return f"a netCDF file could not be read or written ({text})", 1
    if isinstance(exc, Exception):
        return (f"internal error ({name}: {text}); please report it with the command and its input "
                "(GEARROTOR_DEBUG=1 shows the traceback)", 1)  # fmt: skip
    return None


def _showwarning(message, category, filename, lineno, file=None, line=None):
    click.echo(f"warning: {' '.join(str(message).split())}", err=True)


@contextlib.contextmanager
def show_warnings() -> Iterator[None]:
    """Print every warning as one ``warning:`` line on stderr (each message once)."""
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        for noisy in (DeprecationWarning, PendingDeprecationWarning, FutureWarning, ResourceWarning):
            warnings.simplefilter("ignore", noisy)
        warnings.showwarning = _showwarning
        yield


def strict_plausibility(system, strict: bool) -> None:
    """Warn about (or with ``strict`` refuse) implausible values of ``system`` (a unit slip)."""
    from .model.plausibility import check_plausibility

    check_plausibility(system, strict=strict)


def run_limits(force: bool, max_time: float | None) -> None:
    """Set the run-time limit of the estimate for this command and the workers it starts."""
    from .estimate import MAX_RUN_TIME_ENV

    if force:
        os.environ[MAX_RUN_TIME_ENV] = "inf"
    elif max_time is not None:
        os.environ[MAX_RUN_TIME_ENV] = repr(float(max_time))


def load_result(path: Path):
    """The result and its summary metrics, or :class:`ConfigError` naming the file and its defect."""
    from .results import Result

    if not path.is_file():
        raise ConfigError(str(path), "no such result file")
    if path.name.startswith(".") and path.name.endswith(".tmp"):
        raise ConfigError(str(path), "is the temporary file of a run that has not finished (or was killed), not a "
                                     "result: expected the result.nc written at the end of a run")  # fmt: skip
    if path.stat().st_size == 0:
        raise ConfigError(str(path), "is empty (0 bytes): not a gearrotor result file")
    try:
        result = Result.load(path)
    except Exception as exc:  # noqa: BLE001 - netCDF and xarray raise many types for a damaged file
        raise ConfigError(str(path), f"not a readable gearrotor result file ({type(exc).__name__}: "
                                     f"{' '.join(str(exc).split())[:200]})") from None  # fmt: skip
    if "gearrotor_version" not in result.ds.attrs or "time" not in result.ds or "dte" not in result.ds:
        raise ConfigError(str(path), "not a complete gearrotor result file (no gearrotor attributes or variables: "
                                     "another program's netCDF, or an unfinished run)")  # fmt: skip
    n = result.ds.sizes.get("time", 0)
    if n < 2:
        raise ConfigError(str(path), f"holds {n} sample(s) (time axis of length {n}): expected a record of at least "
                                     "two samples")  # fmt: skip
    try:
        summary = result.summary()
    except Exception as exc:  # noqa: BLE001 - damaged values inside a readable file
        raise ConfigError(str(path), f"its data cannot be read back ({type(exc).__name__}: "
                                     f"{' '.join(str(exc).split())[:200]}): the file is damaged") from None  # fmt: skip
    return result, summary


__all__ = ["Terminated", "terminate_as_interrupt", "one_line", "show_warnings", "load_result", "run_limits"]
