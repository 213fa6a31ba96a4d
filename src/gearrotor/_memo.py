"""A small least-recently-used memo for what a study's cases share (assembly, equilibrium, step)."""

from __future__ import annotations

from collections import OrderedDict
from typing import Any, Callable, Hashable


class Memo:
    """Up to ``size`` values by hashable key; unhashable keys are computed every time."""

    def __init__(self, size: int = 8):
        self.size = size
        self._data: OrderedDict = OrderedDict()
        self.hits = 0
        self.misses = 0

    def get(self, key: Hashable, compute: Callable[[], Any]) -> Any:
        """The value for ``key``, computed by ``compute()`` on a miss."""
        try:
            value = self._data[key]
        except KeyError:
            pass
        except TypeError:  # unhashable: no reuse
            self.misses += 1
            return compute()
        else:
            self._data.move_to_end(key)
            self.hits += 1
            return value
        self.misses += 1
        value = compute()
        self._data[key] = value
        if len(self._data) > self.size:
            self._data.popitem(last=False)
        return value

    def clear(self) -> None:
        """Forget everything."""
        self._data.clear()
        self.hits = self.misses = 0
