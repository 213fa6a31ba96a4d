"""xarray without the import of dask.array at the first Dataset.

xarray asks, for every array it wraps, whether it is a dask array (``isinstance(data,
array_type("dask"))`` in ``xarray.core.variable.as_compatible_data``), and answering that the
first time imports ``dask.array`` whenever dask is installed: about 1 to 2 s of a command that
never uses dask (gearrotor installs dask for its clusters). No object can be a dask array
before ``dask.array`` is imported, so :func:`defer_dask` gives xarray a record of the dask
module whose array types are the real ones once ``dask.array`` is in ``sys.modules`` and an
empty class before; every other attribute (module, version, availability) imports dask and
is the real one. xarray's behaviour is unchanged (``tests/unit/test_imports.py``).
"""

from __future__ import annotations

import sys


class _NoDaskArrayYet:
    """The type no object is an instance of (dask.array is not imported)."""


class _DeferredDask:
    """Stands for xarray's ``DuckArrayModule("dask")`` until something needs more than its types."""

    def __init__(self, pycompat):
        self._pycompat = pycompat
        self._real = None

    def _resolve(self):
        if self._real is None:
            self._real = self._pycompat.DuckArrayModule("dask")
            self._pycompat._cached_duck_array_modules["dask"] = self._real
        return self._real

    @property
    def type(self):
        if self._real is None and "dask.array" not in sys.modules:
            return (_NoDaskArrayYet,)
        return self._resolve().type

    def __getattr__(self, name):  # module, version, available
        return getattr(self._resolve(), name)


def defer_dask() -> None:
    """Install the deferred record of dask in xarray (once; nothing if xarray's layout differs)."""
    try:
        from xarray.namedarray import pycompat
    except ImportError:  # pragma: no cover - another xarray layout: leave it alone
        return
    cache = getattr(pycompat, "_cached_duck_array_modules", None)
    if not isinstance(cache, dict) or "dask" in cache or not hasattr(pycompat, "DuckArrayModule"):
        return
    cache["dask"] = _DeferredDask(pycompat)
