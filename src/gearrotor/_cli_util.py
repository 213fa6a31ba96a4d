"""Helpers shared by the command modules of the CLI (:mod:`gearrotor.cli`, :mod:`gearrotor.cli_analysis`)."""

from __future__ import annotations

from pathlib import Path

import click

from .errors import ConfigError


def _out_option(help_text: str):
    return click.option("--out", "-o", "out", required=True, type=click.Path(file_okay=False, path_type=Path),
                        metavar="DIR", help=help_text)  # fmt: skip


def _ready_out(out: Path) -> Path:
    """Create the output folder (before anything runs), so that an unwritable place fails at once."""
    out.mkdir(parents=True, exist_ok=True)
    return out


def _read(loader, path: Path):
    """``loader(path)``, with the file's name in front of any field it names."""
    try:
        return loader(path)
    except ConfigError as exc:
        if exc.field == str(path):
            raise
        raise ConfigError(f"{path}: {exc.field}", exc.message) from None


def _load_config(path: Path):
    from .config import load

    return _read(load, path)
