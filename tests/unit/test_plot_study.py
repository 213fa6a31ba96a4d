"""The paper-study figures: the per-column envelope of long lines, and a layout without overlaps."""

from __future__ import annotations

import numpy as np
import pytest

import gearrotor as gr
from gearrotor.plot.figures import envelope

matplotlib = pytest.importorskip("matplotlib")


def _brute_force_columns(t, columns, span):
    t0, t1 = span
    col = np.floor((t - t0) / ((t1 - t0) / columns))
    return np.clip(col, 0, columns - 1).astype(int)


@pytest.mark.parametrize("n, columns, span", [(72000, 1110, None), (36001, 2220, None), (5000, 100, (-0.1, 1.3)),
                                              (1000, 250, None), (999, 1, None)])  # fmt: skip
def test_envelope_keeps_every_columns_first_last_min_and_max(n, columns, span):
    rng = np.random.default_rng(n)
    t = np.sort(rng.uniform(0.0, 1.2, n))
    y = np.sin(40 * t) + rng.normal(0, 0.3, n)
    y[rng.integers(0, n, 5)] += 10.0  # isolated peaks
    keep = envelope(t, y, columns, span)
    assert np.all(np.diff(keep) > 0) and keep[0] == 0 and keep[-1] == n - 1
    if n <= 4 * columns:
        np.testing.assert_array_equal(keep, np.arange(n))
        return
    col = _brute_force_columns(t, columns, span or (t[0], t[-1]))
    kept = np.zeros(n, bool)
    kept[keep] = True
    for c in np.unique(col):
        idx = np.flatnonzero(col == c)
        mine = idx[kept[idx]]
        assert y[mine].min() == y[idx].min() and y[mine].max() == y[idx].max()
        assert mine[0] == idx[0] and mine[-1] == idx[-1]
        assert len(mine) <= 4
    assert y[keep].max() == y.max() and y[keep].min() == y.min()


def test_envelope_refuses_no_columns():
    with pytest.raises(ValueError):
        envelope(np.arange(10.0), np.arange(10.0), 0)


@pytest.fixture(scope="module")
def results():
    opts = gr.SimulationOptions(transient=0.0, duration=0.04, sample_dt=5e-6)  # 8000 samples, one revolution
    return {"healthy": gr.simulate(gr.presets.paper(), opts),
            "pinion shaft bow 0.05 mm": gr.simulate(gr.presets.paper(bow={"pinion_shaft": 0.05e-3}), opts)}  # fmt: skip


def test_dte_with_columns_draws_the_envelope(results):
    from matplotlib.figure import Figure

    res = results["healthy"]
    ax = Figure().subplots()
    full = gr.plot.dte(res, ax=ax).lines[0].get_ydata()
    line = gr.plot.dte(res, ax=ax, columns=500).lines[1]
    assert len(line.get_ydata()) <= 2000 < len(full)
    assert line.get_ydata().max() == full.max() and line.get_ydata().min() == full.min()


@pytest.mark.parametrize("builder", ["healthy_vs_bent", "double_bending", "spectra"])
def test_study_figures_have_no_overlapping_decorations(results, builder, tmp_path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    from gearrotor.plot import study

    fig = getattr(study, builder)(results)
    assert fig.get_layout_engine() is None
    path = study.save_png(fig, tmp_path / "f.png")
    w, h = fig.get_size_inches() * study.DPI
    assert Image.open(path).size == (round(w), round(h))
    fig.set_dpi(study.DPI)
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    page = fig.bbox
    boxes = [ax.get_tightbbox(renderer) for ax in fig.axes]
    for i, box in enumerate(boxes):
        assert page.x0 - 0.5 <= box.x0 and box.x1 <= page.x1 + 0.5 and page.y0 - 0.5 <= box.y0 and box.y1 <= page.y1 + 0.5
        for other in boxes[i + 1:]:
            assert not box.overlaps(other), (builder, box, other)
    title = fig.get_suptitle()
    if title:
        tb = fig._suptitle.get_window_extent(renderer)
        assert tb.y1 <= page.y1 + 0.5 and all(not tb.overlaps(b) for b in boxes)
