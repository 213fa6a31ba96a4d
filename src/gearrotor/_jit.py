"""Where the compiled kernels are cached, keyed by their source code.

numba's own cache checks only the timestamp of the file that holds a function, not of the
functions it calls in other modules: after an edit of ``mesh/kinematics.py`` (or an upgrade
that changes it but not ``dynamics/kernel.py``) it would silently run the old mesh code. The
cache directory is therefore made specific to a hash of every source file of the compiled
code, so that any change compiles afresh, once, and unchanged code never recompiles.

The base directory is ``$GEARROTOR_CACHE_DIR``, else ``$NUMBA_CACHE_DIR``, else
``$XDG_CACHE_HOME/gearrotor`` (``~/.cache/gearrotor``).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

#: Sub-packages whose modules hold compiled code.
KERNEL_PACKAGES = ("mesh", "dynamics", "solvers")


def source_hash(root: Path | None = None) -> str:
    """Hash of the compiled modules of :data:`KERNEL_PACKAGES` under ``root`` (16 hex digits).

    A module counts if it holds compiled code (it mentions ``njit``); the compiled modules take
    their constants only from each other, so editing a pure-Python module beside them does
    not force a recompilation.
    """
    root = Path(__file__).parent if root is None else Path(root)
    h = hashlib.sha256()
    for pkg in KERNEL_PACKAGES:
        for path in sorted((root / pkg).glob("*.py")):
            text = path.read_bytes()
            if b"njit" in text:
                h.update(path.name.encode())
                h.update(text)
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    """The directory for this source version's compiled kernels."""
    base = os.environ.get("GEARROTOR_CACHE_DIR") or os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = os.path.join(xdg, "gearrotor")
    return Path(base) / f"kernels-{source_hash()}"


def _writable(path: Path) -> bool:
    """Whether ``path`` exists and is writable, or could be created below its nearest existing parent."""
    p = path
    while not p.exists():
        if p.parent == p:
            return False
        p = p.parent
    return os.access(p, os.W_OK)


def configure() -> Path | None:
    """Point numba's cache at :func:`cache_dir`, or a folder under the temporary directory
    where that is not writable. Called by the modules that hold compiled code, before their
    first ``njit``; numba creates the folder when it first writes to it (nothing is written
    at ``import gearrotor``)."""
    import numba

    path = cache_dir()
    if not _writable(path):
        path = Path(tempfile.gettempdir()) / "gearrotor" / path.name
        if not _writable(path):
            return None
    numba.config.CACHE_DIR = str(path)
    return path


CACHE_DIR = configure()
