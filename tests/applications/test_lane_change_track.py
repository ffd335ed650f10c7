"""ISO 3888-2 geometry, cone files, LIDAR, gates, path and reference window, cone hits (by hand)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from applications.lane_change import track as T
from invsets.errors import FormatError, ParameterError

W = 1.859


def test_iso_cones_by_hand():
    t = T.iso3888_2()
    c = t.cones
    assert c.shape == (30, 2) and t.length == 61.0
    w1, w3 = 1.1 * W + 0.25, W + 1  # 2.2949, 2.859
    y3 = w1 / 2 + 1 + w3 / 2  # 3.57695
    assert math.isclose(w1, 2.2949) and math.isclose(y3, 3.57695)
    xs = sorted(set(c[:, 0].tolist()))
    assert xs == [0, 3, 6, 9, 12, 25.5, 28.25, 31, 33.75, 36.5, 49, 52, 55, 58, 61]
    sec1 = c[c[:, 0] <= 12]
    assert np.allclose(sorted(set(sec1[:, 1])), [-1.14745, 1.14745])
    sec3 = c[(c[:, 0] > 20) & (c[:, 0] < 40)]
    assert np.allclose(
        sorted(set(sec3[:, 1])), [2.14745, 5.00645]
    )  # right limit 1 m left of cone row 1
    sec5 = c[c[:, 0] >= 49]
    assert np.allclose(sorted(set(sec5[:, 1])), [-1.14745, 1.85255])  # right limit = section 1's
    pairs, wp = t.gates()
    assert len(pairs) == 15 and np.allclose(wp[:, 0], xs)
    assert np.allclose(wp[:, 1], [0] * 5 + [3.57695] * 5 + [0.35255] * 5)


def test_mirrored_and_path_headings():
    t, m = T.iso3888_2(), T.iso3888_2(mirrored=True)
    assert np.allclose(m.cones[:, 1], -t.cones[:, 1]) and np.allclose(m.cones[:, 0], t.cones[:, 0])
    p = t.path()
    # lane-change slopes (3.57695 / 13.5, -3.2244 / 12.5)
    assert math.isclose(p.psi(20.0), math.atan(3.57695 / 13.5), rel_tol=1e-12)
    assert math.isclose(p.psi(20.0), 0.259, abs_tol=1e-3) and math.isclose(
        p.psi(40.0), -0.2527, abs_tol=1e-3
    )
    assert p.psi(12.0) == p.psi(20.0) and p.psi(11.999) == 0.0  # right-continuous at a waypoint
    assert (
        math.isclose(p.y(18.75), 3.57695 / 2)
        and p.y(-20) == 0.0
        and math.isclose(p.y(100), 0.35255)
    )
    assert p.psi(-20) == 0.0 and p.psi(100) == 0.0
    assert math.isclose(p.reference(18.75, 2.0), 3.57695 / 2 + 2 * math.atan(3.57695 / 13.5))
    assert math.isclose(m.path().psi(20.0), -p.psi(20.0))


def test_cone_file_roundtrip_and_errors(tmp_path):
    t = T.iso3888_2()
    f = T.save_cones(t, tmp_path / "iso.txt")
    back = T.load_cones(f)
    assert np.allclose(back.cones, t.cones) and back.length == 61.0
    ok = tmp_path / "ok.csv"
    ok.write_text("# a gate\n0, -1.5\n\n0 1.5   # left\n")
    assert T.load_cones(ok).cones.tolist() == [[0.0, -1.5], [0.0, 1.5]]
    cases = {
        "three.txt": ("0 1 2\n1 1\n", "three.txt:1: expected two numbers"),
        "word.txt": ("0 1\nx 2\n", "word.txt:2: not a number"),
        "nan.txt": ("0 1\nnan 2\n", "nan.txt:2: NaN"),
        "one.txt": ("0 1\n", "1 cone"),
        "dup.txt": ("0 1\n0 1\n", "same place"),
    }
    for name, (text, msg) in cases.items():
        (tmp_path / name).write_text(text)
        with pytest.raises(FormatError, match=msg):
            T.load_cones(tmp_path / name)
    with pytest.raises(FormatError, match="cannot read"):
        T.load_cones(tmp_path / "missing.txt")


def test_lidar_by_hand():
    cones = [[10.0, 0.0], [0.0, 10.0], [40.0, 0.0]]
    x = [0.0, 0.0, math.pi / 6, 0, 10, 0]
    z, idx = T.lidar_scan(x, cones, 30.0)
    assert idx.tolist() == [0, 1]
    # a cone 10 m ahead in X seen from a heading of 30°: (10 cos 30°, -10 sin 30°)
    assert np.allclose(z[0], [10 * math.cos(math.pi / 6), -5.0])
    assert np.allclose(z[1], [5.0, 10 * math.cos(math.pi / 6)])
    for zi, i in zip(z, idx, strict=True):
        assert np.allclose(T.landmark_from_measurement(x, zi), cones[i])
    assert len(T.lidar_scan(x, cones)[1]) == 3
    with pytest.raises(ParameterError):
        T.lidar_scan(x, cones, 0.0)


def test_gate_detection_rules():
    # a gate, a too-narrow pair, a too-wide pair, a skewed pair
    L = [[0, 0], [0.1, 3.0], [10, 0], [10, 1.5], [20, 0], [20, 4.5], [30, 0], [30.6, 3.0]]
    pairs, wp = T.detect_gates(L)
    assert pairs == [(0, 1)] and np.allclose(wp, [[0.05, 1.5]])
    # each landmark in at most one gate: a third cone between two does not make two gates
    pairs, _ = T.detect_gates([[0, -1.5], [0, 1.5], [0.2, 4.2]])
    assert pairs == [(0, 1)]
    assert T.detect_gates([])[1].shape == (0, 2)


def test_reference_window_alignment():
    p = T.PiecewiseAffinePath([[0, 0], [10, 1.0]])
    xh = np.array([2.0, 0, 0, 0, 10.0, 0])
    # first step: X_k + i ẋ Ts
    R = T.reference_window(p, xh, None, 4, 0.1, 1.0)
    assert np.allclose(
        R[:, 0],
        [0.2 + math.atan(0.1), 0.3 + math.atan(0.1), 0.4 + math.atan(0.1), 0.5 + math.atan(0.1)],
    )
    prev = SimpleNamespace(
        x_pred=np.array([[1.0, 0, 0, 0, 10, 0], [2.0, 0, 0, 0, 10, 0], [3.5, 0, 0, 0, 9, 0]])
    )
    Xp = [2.0, 2.0, 3.5, 3.5 + 0.9]  # "previous": rows of the plan as listed, then + ẋ Ts
    Xs = [2.0, 3.5, 3.5 + 0.9, 3.5 + 1.8]  # "shifted"
    for al, X in (("previous", Xp), ("shifted", Xs)):
        R = T.reference_window(p, xh, prev, 4, 0.1, 1.0, al)
        assert np.allclose(R[:, 0], [x / 10 + math.atan(0.1) for x in X]), al
    with pytest.raises(ParameterError):
        T.reference_window(p, xh, prev, 4, 0.1, 1.0, "ahead")


def test_cone_hits_by_hand():
    cones = [[0.0, 0.0], [2.1, 0.9], [2.2, 0.0], [0.0, 1.0]]
    hits, clear = T.cone_hits([[0.0, 0.0, 0.0, 0, 10, 0]], cones)
    assert sorted(j for _, j in hits) == [0, 1]  # centre; just inside the front-left corner
    # the closest outside cone: (0, 1.0) is 1.0 - 0.9295 from the side, (2.2, 0) 0.0104 ahead
    assert math.isclose(clear, -0.9295)  # the cone at the centre
    hits, clear = T.cone_hits([[0.0, 0.0, 0.0, 0, 10, 0]], cones[2:])
    assert hits == [] and math.isclose(clear, 2.2 - 2.1896)
    # rotated by 90°: the cone (0, 1.0) is now ahead, inside
    hits, _ = T.cone_hits([[0.0, 0.0, math.pi / 2, 0, 10, 0]], [[0.0, 1.0]])
    assert hits == [(0, 0)]
