"""What the CLI tests share: an in-process invocation and the one-line error check."""

from __future__ import annotations

from click.testing import CliRunner

from gearrotor.cli import main


def run(*args: str):
    """Invoke the CLI in-process; stdout and stderr separate."""
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


def assert_one_line_error(res, code: int | None = None):
    """The command failed with exactly one ``error:`` line on stderr and no traceback."""
    assert res.exit_code != 0
    if code is not None:
        assert res.exit_code == code, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    assert "Traceback" not in res.stderr + res.stdout
    return lines[0]
