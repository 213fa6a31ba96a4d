"""Exceptions raised by gearrotor."""

from __future__ import annotations


class GearRotorError(Exception):
    """Base class of all gearrotor errors."""


class ConfigError(GearRotorError, ValueError):
    """A model or configuration value is wrong.

    Parameters
    ----------
    field : str
        Path of the offending field, e.g. ``"mesh[0].backlash"``.
    message : str
        What was wrong and what is expected.
    """

    def __init__(self, field: str, message: str):
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}")


class SimulationError(GearRotorError, RuntimeError):
    """A simulation could not be completed (it diverged or produced NaN)."""
