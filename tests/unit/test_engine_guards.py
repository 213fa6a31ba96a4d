"""The engine's part of issue 14: unsupported structures named by field, no false divergence.

Each case must end, within seconds, in a result or a clear message naming the field.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
import pytest

import gearrotor as gr


def _paper_with(**shaft_changes):
    s = gr.presets.paper()
    return dc.replace(s, shafts=tuple(dc.replace(sh, **shaft_changes) for sh in s.shafts))


def test_no_lateral_support_names_the_shaft():
    s = gr.presets.paper()
    s = dc.replace(s, bearings=tuple(dc.replace(b, kx=0.0) for b in s.bearings))
    with pytest.raises(gr.ConfigError) as info:
        gr.simulate(s, transient=0.0, duration=0.001)
    assert info.value.field.startswith("shaft[") and "moves freely in x" in str(info.value)


@pytest.mark.parametrize("changes", [
    {"material": gr.Material(206.0, 7.92e10, 7850.0)},  # Pa for MPa
    {"segment_lengths": tuple(1000 * l for l in gr.presets.paper().shafts[0].segment_lengths)},  # mm for m
])  # fmt: skip
def test_absurdly_soft_structure_names_the_shaft_and_the_deflection(changes):
    with pytest.raises(gr.ConfigError) as info:
        gr.simulate(_paper_with(**changes), transient=0.0, duration=0.001)
    assert info.value.field == "shaft[0]" and "would deflect by" in str(info.value)


def test_unsupported_tilt_of_a_beam_shaft_on_one_bearing():
    s = gr.presets.preset("paper-fe")
    # the gear shaft keeps one bearing: it can tilt about it
    s = dc.replace(s, bearings=s.bearings[:3])
    with pytest.raises(gr.ConfigError) as info:
        gr.simulate(s, transient=0.0, duration=0.001)
    assert info.value.field == "shaft[1]"


def test_a_large_bounded_bow_is_not_reported_as_divergence():
    """A 1.5 mm bow (below the 2 mm validation limit) used to trip the guard at 0.1 d = 2 mm in the
    start-up: the guard now allows for the bow, eccentricity and static deflection."""
    s = gr.presets.paper(bow={"pinion_shaft": 1.5e-3})
    with pytest.warns(Warning):  # the drift check: such a runout stalls the train (a loud warning, not a NaN)
        r = gr.simulate(s, transient=0.01, duration=0.005)
    x = np.abs(r.ds["x"].values)
    assert np.all(np.isfinite(x)) and x.max() > 1.0e-3
