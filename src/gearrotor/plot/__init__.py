"""All plotting (matplotlib is imported here and nowhere else)."""

from .figures import dte, orbit, spectrum

__all__ = ["dte", "spectrum", "orbit"]
