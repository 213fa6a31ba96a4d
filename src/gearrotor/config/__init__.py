"""TOML configuration files: :func:`load`, :func:`loads`, :func:`dumps`."""

from .schema import from_dict, load, loads
from .writer import dumps

__all__ = ["load", "loads", "dumps", "from_dict"]
