"""File output that never leaves a half-written file: write to a temporary name, then rename."""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    If the block raises (or the process is interrupted), the temporary file is removed and an
    existing file at ``path`` is left untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        # mkstemp creates the file 0600; give it the mode a plain open() would have.
        os.chmod(tmp_path, 0o666 & ~_umask())
        os.replace(tmp_path, path)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def _umask() -> int:
    """The process's file-creation mask."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def no_cluster_lock() -> Iterator[None]:
    """While xarray writes netCDF, use a local lock even if a ``distributed.Client`` is open.

    With a Client open, ``Dataset.to_netcdf`` takes a cluster-wide ``distributed.Lock``
    through the scheduler; a driver interrupted (SIGTERM) while it waits for that lock, or a
    scheduler that is gone, deadlocks it. The studies write their files from the driver only,
    so a process-local lock is all that is needed. (dask's ``scheduler`` setting is what xarray
    consults to choose its lock.)
    """
    try:
        import dask
    except ImportError:  # pragma: no cover - a dependency
        yield
        return
    with dask.config.set(scheduler="synchronous"):
        yield


def write_netcdf(ds, path: str | os.PathLike, **kwargs) -> Path:
    """Write the :class:`xarray.Dataset` ``ds`` to ``path`` atomically, without a cluster lock.

    ``kwargs`` go to :meth:`xarray.Dataset.to_netcdf` (engine netcdf4).
    """
    path = Path(path)
    with atomic_path(path) as tmp, no_cluster_lock():
        ds.to_netcdf(tmp, engine="netcdf4", **kwargs)
    return path
