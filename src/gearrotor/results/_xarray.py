"""xarray without importing dask and pint when a result is built or written.

xarray asks, for every array it wraps, whether it is a dask, pint, cupy, sparse or cubed
array (``isinstance(data, array_type("dask"))`` in ``xarray.core.variable``,
``is_duck_dask_array`` in ``xarray.namedarray``), and answering that the first time imports
each such library that is installed: dask and pint cost about 1 s of a command that uses
neither (gearrotor installs dask for its clusters and pint for the units of its
configuration files). No object can be an array of a library that is not imported yet, so
:func:`defer_duck_imports` gives xarray

- a record of each such library whose array types are the real ones once the library is in
  ``sys.modules`` (``dask.array`` for dask) and an empty class before, every other attribute
  (module, version, availability) importing the library and being the real one;
- an ``is_dask_collection`` that answers False while dask is not imported, and asks dask
  once it is.

xarray's behaviour is otherwise unchanged: ``tests/unit/test_imports.py`` checks that dask
arrays and pint quantities are recognised as before once they are used.
"""

from __future__ import annotations

import sys

#: The duck-array libraries of xarray's registry, and the module that defines their array types.
_DEFINING_MODULE = {"dask": "dask.array", "pint": "pint", "cupy": "cupy", "sparse": "sparse", "cubed": "cubed"}


class _NotImportedYet:
    """The type no object is an instance of: the library is not imported."""


class _DeferredDuckModule:
    """Stands for xarray's ``DuckArrayModule(mod)`` until something needs more than its types."""

    def __init__(self, pycompat, mod: str):
        self._pycompat = pycompat
        self._mod = mod
        self._real = None

    def _resolve(self):
        if self._real is None:
            self._real = self._pycompat.DuckArrayModule(self._mod)
            self._pycompat._cached_duck_array_modules[self._mod] = self._real
        return self._real

    @property
    def type(self):
        if self._real is None and _DEFINING_MODULE[self._mod] not in sys.modules:
            return (_NotImportedYet,)
        return self._resolve().type

    def __getattr__(self, name):  # module, version, available
        return getattr(self._resolve(), name)


def defer_duck_imports() -> None:
    """Install the deferred records and the dask-collection test in xarray (once; nothing
    where xarray's layout differs from the one this was written for)."""
    try:
        from xarray.namedarray import pycompat, utils
    except ImportError:  # pragma: no cover - another xarray layout: leave it alone
        return
    cache = getattr(pycompat, "_cached_duck_array_modules", None)
    if isinstance(cache, dict) and hasattr(pycompat, "DuckArrayModule"):
        for mod, defining in _DEFINING_MODULE.items():
            if mod not in cache and defining not in sys.modules:
                cache[mod] = _DeferredDuckModule(pycompat, mod)
    original = getattr(utils, "is_dask_collection", None)
    if callable(original) and not getattr(original, "_gearrotor_deferred", False):

        def is_dask_collection(x, _original=original):
            return "dask" in sys.modules and _original(x)

        is_dask_collection._gearrotor_deferred = True
        is_dask_collection.__doc__ = original.__doc__
        utils.is_dask_collection = is_dask_collection
