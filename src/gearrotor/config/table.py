"""A TOML table being read: every key taken once, quantities with units, errors naming the field.

The reader of every table of a configuration (:mod:`gearrotor.config.schema`): a key is asked
for once (what is left at :meth:`TomlTable.finish` is unknown and refused); a quantity may carry
its unit (``"0.05 mm"``) and is converted to SI; a bad value raises
:class:`~gearrotor.errors.ConfigError` naming the field (``mesh[0].backlash``).
"""

from __future__ import annotations

from typing import Any

from ..errors import ConfigError
from ..units import describe as _expected
from ..units import to_si

REQUIRED = object()


class TomlTable:
    """A TOML table being read: every key must be taken once; what is left is unknown."""

    def __init__(self, data: Any, path: str):
        if not isinstance(data, dict):
            raise ConfigError(path or "file", f"expected a table, got {type(data).__name__} {data!r}")
        self.data = dict(data)
        self.path = path
        self.known: list[str] = []  # every key asked for, in order, for the unknown-key message

    def field(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def raw(self, key: str, default: Any = REQUIRED, expected: str = "a value") -> Any:
        if key not in self.known:
            self.known.append(key)
        if key not in self.data:
            if default is REQUIRED:
                raise ConfigError(self.field(key), f"is missing: expected {expected}")
            return default
        value = self.data.pop(key)
        if value is None:  # TOML has no null; a dict from Python may: never let it stand for "absent"
            raise ConfigError(self.field(key), f"expected {expected}, got None")
        return value

    def quantity(self, key: str, dimension: str, default: Any = REQUIRED) -> float:
        v = self.raw(key, default, _expected(dimension))
        return v if v is None else to_si(v, dimension, self.field(key))

    def auto(self, key: str, dimension: str) -> float | None:
        """A quantity that may be the string "auto" (the default), giving None."""
        v = self.raw(key, "auto")
        if isinstance(v, str) and v.strip() == "auto":
            return None
        try:
            return to_si(v, dimension, self.field(key))
        except ConfigError:
            raise ConfigError(self.field(key), f'expected "auto" or {_expected(dimension)}, got {v!r}') from None

    def quantities(self, key: str, dimension: str, n: int, default: Any = REQUIRED) -> tuple[float, ...]:
        v = self.raw(key, default, f"{_expected(dimension)}, or a list of {n} (one per segment)")
        if isinstance(v, list):
            if len(v) != n:
                raise ConfigError(self.field(key), f"expected {n} values (one per segment), got {len(v)}")
            return tuple(to_si(x, dimension, f"{self.field(key)}[{i}]") for i, x in enumerate(v))
        return (to_si(v, dimension, self.field(key)),) * n

    def integer(self, key: str, default: Any = REQUIRED) -> int | None:
        v = self.raw(key, default, "an integer")
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, int):
            raise ConfigError(self.field(key), f"expected an integer, got {v!r}")
        return v

    def string(self, key: str, default: Any = REQUIRED, choices: tuple[str, ...] | None = None) -> str:
        v = self.raw(key, default, "a string" if choices is None else f"one of {list(choices)}")
        if not isinstance(v, str):
            what = "a string" if choices is None else f"a string, one of {list(choices)}"
            raise ConfigError(self.field(key), f"expected {what}, got {v!r}")
        if choices is not None and v not in choices:
            raise ConfigError(self.field(key), f"unknown value {v!r}; expected one of {list(choices)}")
        return v

    def boolean(self, key: str, default: Any = REQUIRED) -> bool:
        v = self.raw(key, default, "true or false")
        if not isinstance(v, bool):
            raise ConfigError(self.field(key), f"expected true or false, got {v!r}")
        return v

    def quantity_list(self, key: str, dimension: str, default: Any = REQUIRED) -> tuple[float, ...]:
        v = self.raw(key, default, f"a list of values, each {_expected(dimension)}")
        if not isinstance(v, list):
            raise ConfigError(self.field(key), f"expected a list of values, each {_expected(dimension)}, got {v!r}")
        return tuple(to_si(x, dimension, f"{self.field(key)}[{i}]") for i, x in enumerate(v))

    def array(self, key: str) -> list:
        v = self.raw(key, [])
        if not isinstance(v, list):
            raise ConfigError(self.field(key), f"expected an array of tables ([[{key}]]), got {type(v).__name__}")
        return v

    def finish(self) -> None:
        if self.data:
            keys = ", ".join(sorted(self.data))
            where = f"in [{self.path}]" if self.path else "at the top level"
            raise ConfigError(
                self.field(sorted(self.data)[0]),
                f"unknown key(s) {keys} {where}; expected keys: {', '.join(self.known)}",
            )


__all__ = ["TomlTable", "REQUIRED"]
