"""Plot functions return their artists (issue 16): ``Polytope.plot(return_artist=True)`` and
``rhsc_nonlinear.plot_tracking(return_artists=True)``.

References: the artists' data are compared with hand-derived geometry (the corners of a box,
the six faces of a cube, the end points of a segment) and with the simulation result the plot
was drawn from; the default return values (the axes) are those of the documented contract.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from invsets import Polytope  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _rows(a):
    return sorted(map(tuple, np.round(np.asarray(a, float), 9).tolist()))


def test_2d_set_returns_its_polygon_and_the_default_stays_the_axes():
    fig, ax = plt.subplots()
    assert Polytope.box([0, 0], [1, 1]).plot(ax) is ax
    h = Polytope.box([0, 0], [2, 1]).plot(ax, facecolor="tab:red", alpha=0.4, return_artist=True)
    assert isinstance(h, Polygon) and h.axes is ax and h is ax.patches[-1]
    xy = h.get_xy()
    xy = xy[:-1] if np.allclose(xy[0], xy[-1]) else xy
    assert _rows(xy) == [(0, 0), (0, 1), (2, 0), (2, 1)]
    assert h.get_alpha() == pytest.approx(0.4)
    # the returned patch is a legend handle with the drawn colour and alpha
    leg = ax.legend([h], ["box"])
    swatch = leg.legend_handles[0]
    assert np.allclose(swatch.get_facecolor(), h.get_facecolor())


def test_3d_set_returns_its_face_collection():
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    h = Polytope.box([0, 0, 0], [1, 2, 3]).plot(ax, alpha=0.3, return_artist=True)
    assert isinstance(h, Poly3DCollection) and h in ax.collections
    fig.canvas.draw()
    assert len(h.get_paths()) == 6  # a box has six faces


def test_lower_dimensional_and_empty_sets():
    fig, ax = plt.subplots()
    seg = Polytope.from_vertices([[0, 0], [1, 2]]).plot(ax, return_artist=True)
    assert isinstance(seg, Line2D)
    assert _rows(np.c_[seg.get_xdata(), seg.get_ydata()]) == [(0, 0), (1, 2)]
    pt = Polytope.from_vertices([[0.5, -1]]).plot(ax, return_artist=True)
    assert isinstance(pt, Line2D) and pt.get_marker() == "o"
    line1d = Polytope.box([-1], [3]).plot(return_artist=True)
    assert sorted(line1d.get_xdata()) == [-1, 3]
    assert Polytope.empty(2).plot(ax, return_artist=True) is None


def test_plot_tracking_returns_lines_and_labels_the_input_bounds():
    from invsets.examples import oscillator
    from rhsc_nonlinear import plot_tracking, simulate
    from rhsc_nonlinear.examples import oscillator_rhsc

    sim = simulate(oscillator_rhsc(), oscillator().f, [0.0, 0.0], steps=4)
    art = plot_tracking(sim, Ts=0.1, u_bounds=(0.0, 5.0), return_artists=True)
    assert set(art) == {"y", "r", "u", "u_bounds"}
    # the y line is the simulated output, followed by the final output, at t = k Ts
    assert np.allclose(art["y"].get_ydata(), np.append(sim.y[:, 0], sim.y_final[0]))
    assert np.allclose(art["y"].get_xdata(), 0.1 * np.arange(5))
    assert [b.get_ydata()[0] for b in art["u_bounds"]] == [0.0, 5.0]
    # one legend entry for both bounds (figure 3.6 had none)
    au = art["u"].axes
    labels = [t.get_text() for t in au.get_legend().get_texts()]
    assert labels == ["u(k)", "u bounds"]
    # the default is the pair of axes
    ay2, au2 = plot_tracking(sim, Ts=0.1)
    assert ay2.get_ylabel() == "y" and au2.get_ylabel() == "u"
    assert au2.get_legend() is not None
