"""Property-based tests (hypothesis) over the configuration schema and short ``simulate`` runs (issue 14).

Each example is the paper configuration with one to three fields mutated (scaled by a wild
factor, negated, zeroed, given as a string with a random unit, a unit alone, garbage, the
wrong type, deleted, or an unknown key added). The properties:

- reading: :func:`gearrotor.config.from_dict` returns a system or raises
  :class:`~gearrotor.errors.ConfigError` naming a field, nothing else; a valid system gets
  its plausibility findings without error;
- running (``gearrotor simulate``, 2 ms, in-process): exit code 0 with a result whose values
  are finite and whose mean speed held (else it carries the drift warning and the command
  failed), or exit code 1 or 2 with one ``error:`` line last on stderr and no traceback.

The budget is small in CI (``max_examples`` 40 and 12, ``deadline=None``). The long run of
docs/reliability.md sets ``GEARROTOR_FUZZ_EXAMPLES`` (e.g. 1000) for both properties::

    GEARROTOR_FUZZ_EXAMPLES=1000 PYTHONPATH=src python -m pytest tests/unit/test_fuzz_config.py -q -s
"""

from __future__ import annotations

import copy
import math
import os
import tomllib
from collections import Counter

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import gearrotor as gr  # noqa: E402
from gearrotor.config import dumps, from_dict  # noqa: E402
from gearrotor.errors import ConfigError  # noqa: E402

LONG = int(os.environ.get("GEARROTOR_FUZZ_EXAMPLES", "0"))
BASE = tomllib.loads(dumps(gr.presets.paper(bow={"pinion_shaft": 2e-5}),
                           gr.SimulationOptions(transient=0.0, duration=0.002)))  # fmt: skip
UNITS = ["mm", "um", "m", "rpm", "1/min", "Hz", "deg", "rad", "N/m", "N/mm", "kg", "g", "kg*mm**2", "N*m", "s", "ms",
         "GPa", "rad/s", "min^-1", "furlong", "%", ""]  # fmt: skip
#: Outcomes of the long run, printed at the end (docs/reliability.md).
TALLY: Counter = Counter()


def _leaves(node, path=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(node, list) and node and isinstance(node[0], dict):
        for i, v in enumerate(node):
            yield from _leaves(v, path + (i,))
    else:
        yield path


PATHS = [p for p in _leaves(BASE) if p[0] != "simulation"]


def _number(value) -> float | None:
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None


@st.composite
def mutation(draw):
    path = draw(st.sampled_from(PATHS))
    kind = draw(st.sampled_from(["scale", "scale", "scale", "negate", "zero", "unit", "unit-only", "garbage", "type",
                                 "delete", "unknown", "bare-string"]))  # fmt: skip
    factor = draw(st.sampled_from([1e-12, 1e-6, 1e-3, 0.1, 0.5, 2.0, 10.0, 1e3, 1e6, 1e12, 1e300]))
    unit = draw(st.sampled_from(UNITS))
    junk = draw(st.one_of(st.text(max_size=12), st.sampled_from(["nan", "inf", "-inf", "1e400 mm", "((", "auto"])))
    other = draw(st.sampled_from([None, True, [1, 2], {"a": 1}, 3, -7, 1e-320]))
    return path, kind, factor, unit, junk, other


def _apply(data: dict, m) -> dict:
    path, kind, factor, unit, junk, other = m
    parent = data
    for key in path[:-1]:
        parent = parent[key]
    key = path[-1]
    value = parent[key]
    x = _number(value)
    if kind == "scale" and x is not None:
        parent[key] = x * factor if not isinstance(value, int) else int(min(x * factor, 60))  # no 10^6-node shafts
    elif kind == "negate" and x is not None:
        parent[key] = -x
    elif kind == "zero":
        parent[key] = 0
    elif kind == "unit":
        parent[key] = f"{x if x is not None else 1} {unit}".strip()
    elif kind == "unit-only":
        parent[key] = unit or "mm"
    elif kind == "garbage":
        parent[key] = junk
    elif kind == "type":
        parent[key] = other
    elif kind == "delete":
        del parent[key]
    elif kind == "unknown":
        parent[f"{key}_typo"] = value
    elif kind == "bare-string" and x is not None:
        parent[key] = repr(x)
    return data


configs = st.lists(mutation(), min_size=1, max_size=3).map(lambda ms: _mutated(ms))


def _mutated(ms) -> dict:
    data = copy.deepcopy(BASE)
    for m in ms:
        try:
            _apply(data, m)
        except (KeyError, IndexError, TypeError):  # the path went away with an earlier mutation
            pass
    return data


@settings(max_examples=LONG or 40, deadline=None, suppress_health_check=list(HealthCheck), derandomize=not LONG)
@given(data=configs)
def test_reading_a_mutated_config_gives_a_system_or_a_named_field(data):
    from gearrotor.model.plausibility import plausibility_warnings

    try:
        system, options = from_dict(copy.deepcopy(data))
    except ConfigError as exc:
        assert exc.field and exc.message, exc
        TALLY["read: refused"] += 1
        return
    plausibility_warnings(system)
    TALLY["read: accepted"] += 1


@settings(max_examples=LONG or 12, deadline=None, suppress_health_check=list(HealthCheck), derandomize=not LONG)
@given(data=configs)
def test_a_short_simulate_ends_in_a_result_or_one_error_line(data, tmp_path_factory):
    from tests.cli.helpers import run

    folder = tmp_path_factory.mktemp("fuzz")
    (folder / "c.toml").write_text(_toml(data))
    res = run("simulate", str(folder / "c.toml"), "-o", str(folder / "out"), "--no-progress", "--max-time", "60",
              "--duration", "0.002", "--transient", "0")  # fmt: skip
    out = res.stdout + res.stderr
    assert "Traceback" not in out, out
    if res.exit_code == 0:
        ds = gr.Result.load(folder / "out" / "result.nc").ds
        for name in ("dte", "x", "y", "theta", "mesh_force"):
            assert np.all(np.isfinite(ds[name].values)), name
        assert ds.attrs["speed_drift"] <= 0.01 and not ds.attrs["speed_drift_warning"]  # no silent runaway
        TALLY["run: result"] += 1
        return
    last = res.stderr.strip().splitlines()[-1]
    assert res.exit_code in (1, 2) and last.startswith("error: "), out
    TALLY[f"run: exit {res.exit_code}"] += 1
    if res.exit_code == 1:
        kind = ("drift caught" if "mean speed" in last else "diverged" if "diverged" in last else
                "computation failed" if "computation failed" in last else "internal error" if "internal error" in last
                else "other")  # fmt: skip
        TALLY[f"run: exit 1, {kind}"] += 1


def _toml(data: dict) -> str:
    """``data`` as TOML (the values the schema must judge, whatever their type)."""
    lines: list[str] = []

    def value(v) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
        if isinstance(v, float):
            return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
        if isinstance(v, int):
            return str(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f'"{k}" = {value(x)}' for k, x in v.items()) + "}"
        return '"None"'  # TOML has no null: the closest wrong value

    def table(prefix: str, d: dict, array: bool) -> None:
        lines.append(f"[[{prefix}]]" if array else f"[{prefix}]")
        for k, v in d.items():
            if isinstance(v, dict) and not array:
                continue
            lines.append(f'"{k}" = {value(v)}')
        for k, v in d.items():
            if isinstance(v, dict) and not array:
                table(f"{prefix}.{k}", v, False)

    for k, v in data.items():
        if not isinstance(v, (dict, list)) or (isinstance(v, list) and not (v and isinstance(v[0], dict))):
            lines.append(f'"{k}" = {value(v)}')
    for k, v in data.items():
        if isinstance(v, dict):
            table(k, v, False)
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for item in v:
                table(k, item, True)
    return "\n".join(lines) + "\n"


def test_zz_print_the_tally():
    """The outcomes of the run (shown with ``-s``; the long run's figures in docs/reliability.md)."""
    print("\nfuzz outcomes:", dict(sorted(TALLY.items())))
