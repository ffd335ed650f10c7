"""The closed loop of section 7.5.2: short live runs (fast) and the whole course (slow)."""

import json
import math

import numpy as np
import pytest

from applications.lane_change import cli
from applications.lane_change import experiment as E
from applications.lane_change import track as T
from applications.lane_change.controller import SpeedLoop, build_controller


def _bounds(res, rate=0.0433):
    d = np.abs(np.diff(np.concatenate([[0.0], res.delta])))
    assert np.max(np.abs(res.delta)) <= 0.4333 + 1e-12
    assert d.max() <= rate + 1e-9


@pytest.fixture(scope="module")
def entry():
    """SLAM in the loop from X = -10 m to the first gate (about 11 samples)."""
    return E.run(X_end=0.5)


def test_first_scan_map(entry):
    assert (
        len(entry.landmarks[0]) == 30 and entry.n_gates[0] == 15 and len(entry.waypoints[0]) == 15
    )
    assert all(len(m) == 30 for m in entry.landmarks)  # seen again: no duplicates
    err = np.linalg.norm(entry.landmarks[-1] - T.iso3888_2().cones, axis=1)  # created in scan order
    assert err.max() < 0.05
    assert np.max(np.hypot(*(entry.x_hat[:, :2] - entry.x[:-1, :2]).T)) < 0.05
    assert np.allclose(entry.waypoints[0][:, 1], [0] * 5 + [3.57695] * 5 + [0.35255] * 5, atol=0.02)


def test_entry_controls(entry):
    _bounds(entry)
    assert entry.x[-1, 0] >= 0.5 and entry.steps == len(entry.accel) == len(entry.iterations)
    assert all(s == "optimal" for s in entry.statuses)
    # before the cones the car starts at ẋ^des: the PI output is the small drag compensation
    assert np.all(np.abs(entry.accel) < 0.2) and entry.accel[-1] > 0
    assert len(entry.trace) == 10 * entry.steps + 1
    d = json.loads(json.dumps(entry.to_json(), default=cli._plain))
    assert len(d["plant_trace"]) == len(entry.trace) and len(d["landmarks"]) == entry.steps


def test_speed_loop_law():
    s = SpeedLoop()
    x = np.array([0.0, 0, 0, 0, 9.0, 0])
    assert math.isclose(s.accel(x), 0.8 * 1.0)  # G7.2: k_p (ẋ^des - ẋ)
    s.advance(x)
    s.advance(x)
    assert math.isclose(s.accel(x), 0.8 + 0.02 * 2.0)
    x[0] = 2.01
    assert s.accel(x) == 0.0 and np.all(s.gradient(x) == 0)  # released after X = 2 m
    s.advance(x)
    assert math.isclose(s.integral, 2.0)


def test_controller_model_matches_plant_model():
    """The prediction model's f and Jacobians (with a = c(x)) agree with central differences
    (the toolkit also checks this when the controller is built)."""
    s = SpeedLoop(integral=0.5)
    c = build_controller(s)
    f = c.model.f if hasattr(c.model, "f") else None
    assert f is not None
    x, u = np.array([1.0, 0.2, 0.05, 0.1, 9.5, 0.1]), np.array([0.03])
    A, B = c.model.f_jac(x, u)
    h = 1e-6
    An = np.column_stack([(f(x + h * e, u) - f(x - h * e, u)) / (2 * h) for e in np.eye(6)])
    assert np.allclose(A, An, atol=1e-6) and A[4, 4] < 1 - 0.1 * 0.8 + 1e-3  # -k_p in the row of ẋ


def test_literal_rate_bound_fails_the_course():
    """G7.1: 0.00433 rad per sample (the printed '0.0433 rad/s' at Ts = 0.1 s) cannot steer
    through the first lane change: by X = 16 m the car has run over the last cone of the entry
    lane (X = 12 m); with 0.0433 rad/sample the whole course has no hit (the slow tests,
    results/iso3888_2.json)."""
    res = E.run(estimator="exact", rate=0.00433, X_end=16.0)
    _bounds(res, 0.00433)
    hits, _ = T.cone_hits(res.trace, res.track.cones)
    eY = res.trace[:, 1] - res.track.path().y(res.trace[:, 0])
    assert {j for _, j in hits} == {8} and eY.min() < -0.2  # lagging behind the lane change


def test_cli_bad_track(tmp_path, capsys):
    import argparse

    p = argparse.ArgumentParser()
    cli.add_arguments(p)
    f = tmp_path / "bad.txt"
    f.write_text("0 1\nzero 2\n")
    assert cli.run(p.parse_args(["--track", str(f), "--no-progress"])) == 2
    assert "bad.txt:2: not a number" in capsys.readouterr().err
    assert cli.run(p.parse_args(["--lidar-range", "-1", "--no-progress"])) == 2
    assert (
        cli.run(p.parse_args(["--estimator", "exact", "--noise-seed", "1", "--no-progress"])) == 2
    )


# -- the whole course (about 30 s each on a loaded 2-core machine) ---------------------------


def _course_checks(res):
    c = res.checks()
    _bounds(res, res.rate)
    assert c["reached_end"] and c["cone_hits"] == 0 and c["accel_zero_after_release"]
    return c


@pytest.mark.slow
def test_course_with_slam():
    res = E.run()
    c = _course_checks(res)
    assert c["rms_eY"] <= 0.15 and c["median_iterations"] < 10 and c["rate_active_fraction"] >= 0.10
    assert (
        c["landmarks_first_scan"] == 30
        and c["gates_first_scan"] == 15
        and c["waypoints_first_scan"] == 15
    )
    assert (
        c["landmarks_final"] == 30
        and c["landmark_error_max"] <= 0.05
        and c["vehicle_error_max"] <= 0.05
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    "kw", [dict(track=T.iso3888_2(mirrored=True)), dict(lidar_range=30.0), dict(noise_seed=0)]
)
def test_course_variants(kw):
    res = E.run(**kw)
    _course_checks(res)
    assert res.checks()["landmarks_final"] == 30


@pytest.mark.slow
def test_literal_rate_bound_whole_course():
    res = E.run(estimator="exact", rate=0.00433)
    assert res.checks()["cone_hits"] > 0


def test_cli_json_fields(tmp_path, capsys):
    import argparse

    p = argparse.ArgumentParser()
    cli.add_arguments(p)
    out = tmp_path / "run.json"
    code = cli.run(p.parse_args(["--json", str(out), "--x-end", "-8", "--no-progress"]))
    assert code == 0 and "wrote" in capsys.readouterr().out
    d = json.loads(out.read_text())
    k = len(d["delta"])
    assert k == 3 and len(d["cones"]) == 30
    assert len(d["landmarks"]) == k and len(d["landmarks"][0]) == 30
    assert len(d["x_true"]) == k + 1 and len(d["x_hat"]) == k
    assert len(d["plant_trace"]) == 10 * k + 1
    for key in ("reference", "iterations", "solve_times", "statuses", "accel", "cost"):
        assert len(d[key]) == k, key
    assert d["checks"]["landmarks_first_scan"] == 30


def test_user_cone_file(tmp_path):
    """A two-gate course from a file, away from the origin: start 10 m before the first cone on
    its waypoint, throttle release 2 m after it, stop 4 m after the last cone."""
    f = tmp_path / "two_gates.txt"
    f.write_text("# X Y\n50 -1.5\n50 1.5\n62 -0.5\n62 2.5\n")
    res = E.run(T.load_cones(f), estimator="exact", solver="sqp")  # the faster solver
    c = res.checks()
    assert res.x[0, 0] == 40.0 and res.x[0, 1] == 0.0
    assert c["reached_end"] and res.x[-1, 0] >= 66.0 and c["cone_hits"] == 0
    before = res.x[:-1, 0] <= 52.0
    assert np.all(res.accel[~before] == 0.0) and np.any(res.accel[before] != 0.0)
    assert abs(res.x[-1, 1] - 1.0) < 0.3  # on the second gate's centre line
    _bounds(res)
