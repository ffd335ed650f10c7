"""The face LP that finishes DAQP's uncertified LP answers (``lp._daqp_backend._face_lp``, the
first step of ``_daqp_refused``), checked against scipy's HiGHS called directly and against
hand-solved LPs: whatever it returns must be the optimum, proved by its own certificate."""

from __future__ import annotations

import numpy as np
import pytest
from geom_helpers import highs_max_tight, near_parallel_lp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lp_helpers import near_parallel_answers

import invsets.geometry.lp._daqp_backend as db
from invsets.geometry.lp._certify import _CERT_TOL, _certified

pytestmark = pytest.mark.skipif(not db.available(), reason="DAQP not installed")


def test_face_lp_on_a_facet_of_the_cube_by_hand():
    # max x1 + 1e-8 x2 over the cube [-1, 1]^3, from a point inside the facet x1 = 1 (row 0
    # active): on that face the objective left is 1e-8 x2, so the face LP maximises x2 there;
    # optimum 1 + 1e-8 at x1 = x2 = 1 with multipliers 1 (row 0) and 1e-8 (row 1)
    G = np.ascontiguousarray(np.vstack([np.eye(3), -np.eye(3)]))
    g = np.ones(6)
    a = np.array([1.0, 1e-8, 0.0])
    y = np.zeros(6)
    y[0] = 1.0
    out = db._face_lp(a, G, g, y)
    assert out is not None
    val, x, yo = out
    assert val == pytest.approx(1.0 + 1e-8, abs=1e-15)
    assert x[0] == pytest.approx(1.0) and x[1] == pytest.approx(1.0) and abs(x[2]) <= 1.0 + 1e-12
    np.testing.assert_allclose(yo[:2], [1.0, 1e-8], rtol=1e-9, atol=1e-18)
    assert np.all(yo[2:] <= 1e-15)
    assert _certified(a, G, g, x, yo, val, _CERT_TOL)


def test_face_lp_refuses_when_there_is_no_face():
    G = np.ascontiguousarray(np.vstack([np.eye(2), -np.eye(2)]))
    g = np.ones(4)
    a = np.array([1.0, 0.5])
    assert db._face_lp(a, G, g, np.zeros(4)) is None  # no active row
    assert db._face_lp(a, G, g, np.array([1.0, 1.0, 0.0, 0.0])) is None  # d rows: a vertex already
    # the objective in the span of the active row: nothing left to optimise on the face
    assert db._face_lp(np.array([1.0, 0.0]), G, g, np.array([1.0, 0.0, 0.0, 0.0])) is None


@pytest.mark.parametrize("d", [2, 3, 4, 5, 6, 8, 10])
def test_refused_daqp_answers_finished_by_the_face_lp_agree_with_highs(d):
    finished = 0
    for a, G, g, out in near_parallel_answers(2000 + d, d):
        if out is None or not out[2]:
            continue  # no answer, or DAQP's own answer holds: no face LP
        y = out[1]
        res = db._face_lp(a, G, g, y)
        if res is None:
            continue  # left to the crossover or the next back end
        val, xo, yo = res
        assert _certified(a, G, g, xo, yo, val, _CERT_TOL)
        assert val == pytest.approx(highs_max_tight(a, G, g), abs=1e-8)
        finished += 1
    assert finished >= 3, finished  # the face LP did run and certify (not a vacuous check)


def test_the_face_lp_goes_before_the_crossover(monkeypatch):
    """In the crossover's dimensions the face LP is tried first; the crossover only sees the
    answers the face LP does not certify."""
    calls = {"face": 0, "face_ok": 0, "crossover": 0}
    face, cross = db._face_lp, db._crossover

    def counted_face(*args):
        calls["face"] += 1
        out = face(*args)
        calls["face_ok"] += out is not None
        return out

    def counted_cross(*args):
        calls["crossover"] += 1
        return cross(*args)

    monkeypatch.setattr(db, "_face_lp", counted_face)
    monkeypatch.setattr(db, "_crossover", counted_cross)
    rng = np.random.default_rng(11)
    for _ in range(40):
        a, G, g = near_parallel_lp(rng, 5, 40)
        res = db._daqp_max(a, G, g)
        if res is not None:
            assert res[0] == pytest.approx(highs_max_tight(a, G, g), abs=1e-8)
    assert calls["face_ok"] >= 3
    assert calls["crossover"] == calls["face"] - calls["face_ok"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1), d=st.integers(2, 7), k=st.integers(1, 3))
def test_face_lp_from_any_face_reaches_the_optimum_or_refuses(seed, d, k):
    """From ``k`` random rows taken as the face (usually not an optimal face at all), the face
    LP either refuses or returns the LP's optimum, proved: a face off the optimum gives negative
    multipliers, which the certificate must not let through."""
    rng = np.random.default_rng(seed)
    G = rng.standard_normal((4 * d, d))
    G = np.ascontiguousarray(np.vstack([G, np.eye(d), -np.eye(d)]))
    G /= np.linalg.norm(G, axis=1)[:, None]
    g = 1.0 + rng.random(G.shape[0])
    a = rng.standard_normal(d)
    y = np.zeros(G.shape[0])
    y[rng.choice(G.shape[0], size=min(k, d - 1), replace=False)] = 1.0
    out = db._face_lp(a, G, g, y)
    if out is not None:
        val, x, yo = out
        assert _certified(a, G, g, x, yo, val, _CERT_TOL)
        assert val == pytest.approx(highs_max_tight(a, G, g), abs=1e-8)
