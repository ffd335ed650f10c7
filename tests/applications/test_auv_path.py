"""The waypoint path (5.7)-(5.8) against hand-computed distances (table 5.1)."""

import math

import numpy as np
import pytest

from applications.auv.path import TABLE_5_1, WaypointPath
from invsets.errors import DimensionError, ParameterError


def test_segment_lengths_and_tangents_by_hand():
    path = WaypointPath()
    # |AB| = 8√2, |BC| = √18, |CD| = √50, |DE| = √11 (applications.md 1.3)
    np.testing.assert_allclose(path.lengths, [8 * math.sqrt(2), math.sqrt(18), math.sqrt(50), math.sqrt(11)])
    np.testing.assert_allclose(path.tangents[0], [1 / math.sqrt(2), 1 / math.sqrt(2), 0])  # 45° in the X-Y plane
    np.testing.assert_allclose(path.tangents[3], np.array([1, -1, 3]) / math.sqrt(11))


def test_cross_track_errors_by_hand():
    path = WaypointPath()
    # start [1 0 0] to the line AB through [1 1 0] along [1 1 0]/√2: 1/√2
    assert path.cross_track([1, 0, 0], 0) == pytest.approx(1 / math.sqrt(2), abs=1e-15)
    # the line, not the segment: a point far beyond B on AB's extension has e_0 = 0
    assert path.cross_track([20, 20, 0], 0) == pytest.approx(0.0, abs=1e-13)
    # [9 9 3] is 3 m above B (perpendicular to AB)
    assert path.cross_track([9, 9, 3], 0) == pytest.approx(3.0)
    # CD runs along [7 0 1]/√50; [10 12 4] is 2 m off C along Y, perpendicular to CD
    assert path.cross_track([10, 12, 4], 2) == pytest.approx(2.0)
    # the smoothed output of the NLP (G5.9)
    assert path.smooth_cross_track([9, 9, 0], 0) == pytest.approx(1e-4)


def test_closest_segment_and_segment_distance():
    path = WaypointPath()
    assert path.closest_segment([1, 0, 0]) == 0
    assert path.segment_distance([20, 20, 0], 0) == pytest.approx(math.dist([20, 20, 0], [9, 9, 0]))
    assert path.closest_segment([10, 10, 4]) == 1  # waypoint C: tie between BC and CD -> lower index
    assert path.closest_segment([17.5, 9.5, 6.5]) == 3  # the middle of DE
    assert path.closest_segment([13.5, 10, 4.5]) == 2  # the middle of CD


def test_smooth_gradient_against_central_differences():
    path = WaypointPath()
    rng = np.random.default_rng(7)
    for j in range(4):
        p = TABLE_5_1[j] + rng.standard_normal(3)
        h = 1e-6
        g = [(path.smooth_cross_track(p + h * e, j) - path.smooth_cross_track(p - h * e, j)) / (2 * h)
             for e in np.eye(3)]
        np.testing.assert_allclose(path.smooth_cross_track_gradient(p, j), g, atol=1e-8)


def test_bad_waypoints():
    with pytest.raises(DimensionError):
        WaypointPath([[0, 0, 0]])
    with pytest.raises(ParameterError):
        WaypointPath([[0, 0, 0], [0, 0, 0]])
