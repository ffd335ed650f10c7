"""Every LP optimum the facade accepts is certified from both sides.

References: hand-solved LPs (optimum and multipliers by inspection) and scipy's
``linprog`` called directly on random LPs with equalities, beside the toolkit's
cddlib / highspy answers; and deliberately wrong answers that the certificate
must reject."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from geom_helpers import highs_max_tight
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import invsets.geometry.lp as lp
from invsets.geometry.lp import max_linear_dual, solve_lp

# min x1 + 2 x2  s.t.  x1 >= 1, x2 >= 0, x1 + x2 <= 5, x1 - x2 = 1/2:  x* = (1, 1/2), value 2,
# multipliers u = (3, 0, 0) on the inequalities and v = 2 on the equality (by hand)
A_UB = np.array([[-1.0, 0.0], [0.0, -1.0], [1.0, 1.0]])
B_UB = np.array([-1.0, 0.0, 5.0])
A_EQ = np.array([[1.0, -1.0]])
B_EQ = np.array([0.5])
C = np.array([1.0, 2.0])


def test_the_hand_solved_certificate_is_accepted_and_perturbed_ones_are_not():
    x, u, v = np.array([1.0, 0.5]), np.array([3.0, 0.0, 0.0]), np.array([2.0])
    assert lp._lp_certified(C, A_UB, B_UB, A_EQ, B_EQ, x, u, v, 2.0)
    # a feasible but non-optimal point (x1 = 2, x2 = 1.5, value 5) with the same multipliers
    assert not lp._lp_certified(C, A_UB, B_UB, A_EQ, B_EQ, np.array([2.0, 1.5]), u, v, 5.0)
    # the right point with multipliers that do not prove optimality
    assert not lp._lp_certified(C, A_UB, B_UB, A_EQ, B_EQ, x, np.array([1.0, 0.0, 0.0]), v, 2.0)
    assert not lp._lp_certified(C, A_UB, B_UB, A_EQ, B_EQ, x, np.array([3.0, -1e-6, 0.0]), v, 2.0)
    # an infeasible point cannot be certified whatever the value
    assert not lp._lp_certified(C, A_UB, B_UB, A_EQ, B_EQ, np.array([0.9, 0.4]), u, v, 1.7)


@pytest.mark.parametrize("eq", [False, True])
def test_cdd_and_highspy_answers_carry_the_hand_solved_optimum(eq):
    Ae, be = (A_EQ, B_EQ) if eq else (A_EQ[:0], B_EQ[:0])
    want_x, want = (np.array([1.0, 0.5]), 2.0) if eq else (np.array([1.0, 0.0]), 1.0)
    for res in (lp._solve_cdd(C, A_UB, B_UB, Ae, be), lp._solve_highspy(C, A_UB, B_UB, Ae, be)):
        assert res is not None and res.status == "optimal"
        assert res.fun == pytest.approx(want, abs=1e-12)
        assert np.allclose(res.x, want_x, atol=1e-12)


def test_an_unproved_cdd_optimum_is_not_taken(monkeypatch):
    # cddlib's dual solution replaced by one that proves nothing: the facade must not return
    # cddlib's answer, and the answer it does return is still the optimum
    monkeypatch.setattr(lp._cdd_backend, "_cdd_dual", lambda lp_, m: np.zeros(m))
    res = solve_lp(C, A_UB, B_UB, A_EQ, B_EQ)
    assert res.backend != "cdd"
    assert res.fun == pytest.approx(2.0, abs=1e-9)
    val, x, y = max_linear_dual(-C, A_UB, B_UB)
    assert val == pytest.approx(-1.0, abs=1e-9)  # max -(x1 + 2 x2) without the equality: x = (1, 0)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(d=st.integers(2, 8), m=st.integers(4, 60), k=st.integers(0, 2), seed=st.integers(0, 10**6))
def test_random_lps_agree_with_scipy(d, m, k, seed):
    rng = np.random.default_rng(seed)
    k = min(k, d - 1)
    A = rng.standard_normal((m, d))
    b = rng.uniform(0.2, 1.0, m) + A @ rng.uniform(-0.1, 0.1, d)  # a neighbourhood of a point is feasible
    Ae = rng.standard_normal((k, d))
    be = Ae @ rng.uniform(-0.05, 0.05, d)
    A = np.vstack([A, np.eye(d), -np.eye(d)])  # bounded
    b = np.concatenate([b, 3 * np.ones(2 * d)])
    c = rng.standard_normal(d)
    ref = linprog(c, A_ub=A, b_ub=b, A_eq=Ae if k else None, b_eq=be if k else None,
                  bounds=(None, None), method="highs")
    res = solve_lp(c, A, b, Ae, be)
    if ref.status == 2:
        assert res.status == "infeasible"
        return
    assert ref.status == 0 and res.status == "optimal"
    assert res.fun == pytest.approx(ref.fun, rel=1e-7, abs=1e-7)
    if not k:
        val, x, y = max_linear_dual(-c, A, b)
        assert val == pytest.approx(-ref.fun, rel=1e-7, abs=1e-7)
        if y is not None:  # the certificate itself, checked here independently
            assert y.min() >= -1e-9 and np.allclose(A.T @ y, -c, atol=1e-8)
            assert b @ y == pytest.approx(val, rel=1e-8, abs=1e-8)


def _stall_lp():
    d = np.load(Path(__file__).parent / "data" / "criss_cross_stall.npz")
    return d["a"], d["G"], d["g"]


def test_a_stalled_criss_cross_run_is_silent_and_re_solved(monkeypatch, capfd):
    """An 88 x 7 LP from a sliding domain of benchmarks/invsets.py (random MIMO, n = 7) on which
    cddlib's criss-cross method gives up after 8000 pivots.  Called raw, cddlib writes a line to
    the C stderr; through the facade that line is gone, file descriptor 2 works again afterwards,
    and the answer (from HiGHS) matches scipy's HiGHS at tight tolerances."""
    import cdd

    a, G, g = _stall_lp()
    rows = np.hstack([g[:, None], -G]).tolist() + [[0.0] + a.tolist()]
    raw = cdd.linprog_from_array(rows, obj_type=cdd.LPObjType.MAX)
    with pytest.raises(RuntimeError):
        cdd.linprog_solve(raw, solver=cdd.LPSolverType.CRISS_CROSS)
    assert "criss-cross" in capfd.readouterr().err  # the fixture still stalls cddlib

    monkeypatch.setattr(lp._choice, "_use_highspy", lambda n, m: False)  # force the cddlib path
    monkeypatch.setattr(lp._daqp_backend, "_daqp", None)
    with lp.count_lps() as c:
        val, x, y = max_linear_dual(a, G, g)
    os.write(2, b"fd 2 restored\n")
    err = capfd.readouterr().err
    assert err == "fd 2 restored\n"
    # (scipy's HiGHS at its default 1e-7 tolerances stops 1.5e-8 below this LP's optimum)
    ref = highs_max_tight(a, G, g)
    assert abs(val - ref) <= 1e-9 * (1 + abs(ref))
    assert np.all(G @ x <= g + 1e-9)
    assert c.by_backend["cdd"] == 1 and c.by_backend["cdd"] < c.total  # cddlib tried, HiGHS answered
