"""Figures as a reader sees them (issue 25, item 8): no clipped subplot title, no empty half
beside a sketch, one precision per number kind. Measured on the drawn figure (text extents
after a draw), not on the PNG's pixels."""

import re

import numpy as np
import pytest

import skidsteer as ss


@pytest.fixture
def captured(monkeypatch):
    """Layouts of the figures that save_figure is handed, measured after a draw: the
    figure's width, and per axes its box and its title's box (display units)."""
    from skidsteer.report import figures, plots

    layouts = []
    real = plots.save_figure

    def keep(fig, path):
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        r = canvas.get_renderer()
        layouts.append({
            "width": fig.bbox.width,
            "axes": [(ax.get_window_extent(r), ax.title.get_text(),
                      ax.title.get_window_extent(r)) for ax in fig.axes],
            "legends": [leg.get_window_extent(r) for leg in fig.legends]})
        return real(fig, path)

    monkeypatch.setattr(plots, "save_figure", keep)
    monkeypatch.setattr(figures, "save_figure", keep)
    return layouts


def _titles_inside(lay):
    boxes = [(tb, t) for _, t, tb in lay["axes"] if t]
    for bb, t in boxes:
        assert bb.x0 >= -1 and bb.x1 <= lay["width"] + 1, t
    for i, (a, ta) in enumerate(boxes):            # no two titles overlap
        for b, tb in boxes[i + 1:]:
            assert not a.overlaps(b), (ta, tb)


def test_dead_reckoning_titles_not_clipped(captured, tmp_path):
    from types import SimpleNamespace

    from skidsteer.report.plots import plot_dead_reckoning

    # the layout, not the physics: a DeadReckoningResult's fields, from a seeded walk
    rng = np.random.default_rng(4)
    t = np.linspace(0.0, 60.0, 301)
    path = SimpleNamespace(t=t, x=np.cumsum(rng.normal(0, 0.01, t.size)),
                           y=np.cumsum(rng.normal(0, 0.01, t.size)))
    names = ("diff", "multiplier", "quasi")
    dr = SimpleNamespace(t=t, truth=path, estimates={n: path for n in names}, seed=0,
                         position_error={n: np.abs(rng.normal(0, 1, t.size)) for n in names},
                         heading_error={n: rng.normal(0, 0.1, t.size) for n in names},
                         distance=np.linspace(0.0, 6.0, t.size))
    plot_dead_reckoning(dr, tmp_path / "dr.png", robot_name="U.T.A.R.")
    lay = captured[-1]
    _titles_inside(lay)
    texts = [t for _, t, _ in lay["axes"]]
    assert "multiplier, quasi" in texts and "diff" in texts


@pytest.mark.parametrize("preset", ["utar", "osr", "bunker"])
def test_sketch_fills_its_figure(captured, tmp_path, preset):
    """The top view's axes span at least half the figure's width, centred (the legend sits
    below, not in an empty right half)."""
    from skidsteer.report.figures import plot_chassis

    plot_chassis(ss.Robot.preset(preset), tmp_path / "s.png")
    lay = captured[-1]
    ax = lay["axes"][0][0]
    assert ax.width >= 0.5 * lay["width"]                       # no empty half beside it
    assert abs((ax.x0 + ax.x1) / 2 - lay["width"] / 2) <= 0.1 * lay["width"]
    assert lay["legends"][0].y1 <= ax.y0 + 1                  # below the axes


def test_calibration_figure_one_precision(monkeypatch, tmp_path):
    """Every RMSE in the calibration figure's titles has the 4 decimals of calibrate's
    table (0.3300, not 0.33 beside 0.336)."""
    import matplotlib.figure

    from skidsteer.calibration.calibrate import calibrate
    from skidsteer.calibration.figure import plot_calibration
    from skidsteer.calibration.windows import SteadyWindows

    rng = np.random.default_rng(2)
    vl, vr = rng.uniform(-0.5, 0.5, 30), rng.uniform(-0.5, 0.5, 30)
    w = SteadyWindows(vl, vr, (vl + vr) / 2 + rng.normal(0, 0.01, 30), np.zeros(30),
                      (vr - vl) / 0.8, source="")
    rep = calibrate(w, None, models=("equivalent",), track=0.5)
    titles = []
    real = matplotlib.figure.Figure.savefig

    def grab(self, *a, **k):
        titles.extend(ax.get_title() for ax in self.axes)
        return real(self, *a, **k)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", grab)
    plot_calibration(rep, tmp_path / "c.png")
    nums = [m for t in titles for m in re.findall(r"RMSE (\S+) ", t)]
    assert nums and all(re.fullmatch(r"\d+\.\d{4}", n) for n in nums), nums
