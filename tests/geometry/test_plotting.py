"""plot(): artists added to matplotlib axes (Agg backend), and the errors of the contract.

References: the drawn geometry is compared with hand-derived vertex lists
(the polygon patch of the unit box has the four corners; a 3-D cube gives
six square faces).
"""

from __future__ import annotations

import warnings

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from geom_helpers import assert_same_rows  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from invsets import DimensionError, Polytope, UnboundedSetError  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _patch_xy(patch):
    xy = patch.get_xy()
    return xy[:-1] if np.allclose(xy[0], xy[-1]) else xy  # drop the closing point


def test_plot_2d_adds_one_polygon_with_the_corners(unit_box):
    fig, ax = plt.subplots()
    out = unit_box.plot(ax=ax, facecolor="tab:red", alpha=0.4, label="box")
    assert out is ax
    assert len(ax.patches) == 1
    assert_same_rows(_patch_xy(ax.patches[0]), [[0, 0], [1, 0], [1, 1], [0, 1]], atol=1e-12)
    assert ax.patches[0].get_label() == "box"
    assert ax.patches[0].get_alpha() == pytest.approx(0.4)
    # a second set on the same axes adds a second patch
    Polytope.from_vertices([[2, 2], [3, 2], [2, 3]]).plot(ax=ax)
    assert len(ax.patches) == 2
    # the data limits include both sets
    x0, x1 = ax.get_xlim()
    assert x0 <= 0 and x1 >= 3


def test_plot_2d_creates_axes_and_accepts_color():
    ax = Polytope.box([-1, -1], [1, 1]).plot(color="green")
    assert len(ax.patches) == 1
    assert matplotlib.colors.same_color(ax.patches[0].get_facecolor()[:3], "green")


def test_plot_2d_polygon_vertices_are_ordered_around_the_boundary():
    # a hexagon given with its vertices shuffled must still be drawn as a convex polygon
    t = np.array([0, 3, 1, 5, 2, 4]) * np.pi / 3
    H = Polytope.from_vertices(np.c_[np.cos(t), np.sin(t)])
    ax = H.plot()
    xy = _patch_xy(ax.patches[0])
    # shoelace area of the drawn polygon = the hexagon's area 3 sqrt(3) / 2
    area = 0.5 * abs(
        np.dot(xy[:, 0], np.roll(xy[:, 1], -1)) - np.dot(xy[:, 1], np.roll(xy[:, 0], -1))
    )
    assert area == pytest.approx(3 * np.sqrt(3) / 2)


def test_plot_3d_cube_has_six_square_faces():
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    Polytope.box([0, 0, 0], [1, 2, 3]).plot(ax=ax)
    colls = [c for c in ax.collections if isinstance(c, Poly3DCollection)]
    assert len(colls) == 1
    fig.canvas.draw()  # projects the faces to 2-D paths
    paths = colls[0].get_paths()
    assert len(paths) == 6  # six faces
    assert all(len(p.vertices) == 4 + 1 for p in paths)  # quadrilaterals (closed paths)
    assert ax.get_zlim()[0] <= 0 and ax.get_zlim()[1] >= 3


def test_plot_3d_without_axes_and_flat_sets():
    ax = Polytope.from_vertices([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]).plot()
    assert hasattr(ax, "zaxis") and len(ax.collections) == 1
    # a triangle in the plane z = 0: one flat polygon, and no singular-limits warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ax2 = Polytope.from_vertices([[0, 0, 0], [1, 0, 0], [0, 1, 0]]).plot()
    assert len(ax2.collections) == 1
    lo, hi = ax2.get_zlim()
    assert lo < 0 < hi


def test_plot_lower_dimensional_2d_sets_as_lines_and_markers():
    fig, ax = plt.subplots()
    Polytope.from_vertices([[0, 0], [1, 1]]).plot(ax=ax)
    assert len(ax.lines) == 1 and len(ax.patches) == 0
    assert_same_rows(
        np.c_[ax.lines[0].get_xdata(), ax.lines[0].get_ydata()], [[0, 0], [1, 1]], atol=1e-12
    )
    Polytope.from_vertices([[0.5, -1]]).plot(ax=ax)
    assert len(ax.lines) == 2 and ax.lines[1].get_marker() == "o"
    # a set in R^1 is a thick segment
    ax1 = Polytope.box([-1], [2]).plot()
    assert len(ax1.lines) == 1 and sorted(ax1.lines[0].get_xdata()) == [-1, 2]


def test_plot_empty_set_draws_nothing():
    fig, ax = plt.subplots()
    Polytope.empty(2).plot(ax=ax)
    assert len(ax.patches) == 0 and len(ax.lines) == 0


def test_plot_four_dimensional_set_raises():
    with pytest.raises(DimensionError):
        Polytope.box(np.zeros(4), np.ones(4)).plot()


def test_plot_3d_set_on_2d_axes_raises():
    fig, ax = plt.subplots()
    with pytest.raises(DimensionError):
        Polytope.box([0, 0, 0], [1, 1, 1]).plot(ax=ax)


def test_plot_unbounded_needs_clip(half_plane):
    with pytest.raises(UnboundedSetError):
        half_plane.plot()
    fig, ax = plt.subplots()
    half_plane.plot(ax=ax, clip=Polytope.box([-2, -2], [2, 2]))
    assert len(ax.patches) == 1
    # x1 + x2 <= 1 inside [-2,2]^2: the pentagon (-2,-2), (2,-2), (2,-1), (-1,2), (-2,2)
    assert_same_rows(
        _patch_xy(ax.patches[0]), [[-2, -2], [2, -2], [2, -1], [-1, 2], [-2, 2]], atol=1e-9
    )
    # 3-D, clipped
    ax3 = Polytope([[1, 0, 0]], [0]).plot(clip=Polytope.box([-1, -1, -1], [1, 1, 1]))
    assert len(ax3.collections) == 1
