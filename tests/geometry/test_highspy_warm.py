"""The warm highspy model of the LP facade (``_highspy_solve``) and RowLPs' record of DAQP.

Three behaviours, each against scipy's HiGHS at tight tolerances on the same LP:

* a run that stops before its first iteration (model status ``kNotset``; HiGHS 1.16 does this
  now and then on a warm model whose columns were fixed at 0) is run once more;
* an answer whose maximiser misses the certificate while HiGHS' basis is right is finished
  from that basis by primal simplex pivots (and certified);
* a :class:`RowLPs` whose refused DAQP answers the face LP / crossover did not finish stops
  handing them on after a few tries, and its answers stay those of the LP.
"""

from __future__ import annotations

import numpy as np
import pytest
from geom_helpers import highs_max_tight, near_parallel_lp, unit_rows

import invsets.geometry.lp._choice as choice
import invsets.geometry.lp._daqp_backend as db
import invsets.geometry.lp._highs_backend as hb
from invsets.geometry.lp import RowLPs
from invsets.geometry.lp._certify import _CERT_TOL, _certified

pytestmark = pytest.mark.skipif(hb._hs is None, reason="highspy is a dependency")


class _Proxy:
    """A highspy model whose first ``run`` does nothing (the model stays ``kNotset``) and whose
    solutions may be spoilt: the two failure modes ``_highspy_solve`` must get past."""

    def __init__(self, h, skip_runs=0, shift=None):
        self._h, self.skip, self.shift, self.runs = h, skip_runs, shift, 0

    def run(self):
        self.runs += 1
        if self.skip:
            self.skip -= 1
            return hb._hs.HighsStatus.kError
        return self._h.run()

    def getSolution(self):
        sol = self._h.getSolution()
        if self.shift is not None:
            sol.row_dual = list(np.asarray(sol.row_dual) + self.shift)
        return sol

    def __getattr__(self, name):
        return getattr(self._h, name)


def _lp(seed, d=6, m=60):
    rng = np.random.default_rng(seed)
    G, g = unit_rows(rng.standard_normal((m, d)), rng.uniform(1.0, 2.0, m))
    return rng.standard_normal(d), G, g


@pytest.mark.parametrize("seed", range(5))
def test_a_run_that_never_started_is_run_again(seed):
    a, G, g = _lp(seed)
    h = _Proxy(hb._highspy_dual_model(G, g), skip_runs=1)
    out = hb._highspy_solve(h, a, G, g)
    assert h.runs == 2
    assert out is not None
    value, x, y = out
    assert _certified(a, G, g, x, y, value, _CERT_TOL)
    assert abs(value - highs_max_tight(a, G, g)) <= 1e-8 * (1 + abs(value))


def test_only_one_more_run():
    a, G, g = _lp(0)
    h = _Proxy(hb._highspy_dual_model(G, g), skip_runs=5)
    assert hb._highspy_solve(h, a, G, g) is None  # the caller's fallback decides
    assert h.runs == 2


@pytest.mark.parametrize("seed", range(8))
def test_a_spoilt_maximiser_is_finished_from_the_basis(seed):
    # HiGHS' row duals shifted by 1e-6 (a maximiser outside the set, as seen on near-parallel
    # rows of MPI sets): the certificate fails on them, the basis gives the vertex
    rng = np.random.default_rng(100 + seed)
    a, G, g = near_parallel_lp(rng, 6, 40) if seed % 2 else _lp(seed)
    h = _Proxy(hb._highspy_dual_model(G, g), shift=1e-6)
    out = hb._highspy_solve(h, a, G, g)
    assert out is not None
    value, x, y = out
    assert _certified(a, G, g, x, y, value, _CERT_TOL)
    assert abs(value - highs_max_tight(a, G, g)) <= 1e-8 * (1 + abs(value))


def test_the_polish_refuses_a_wrong_basis(monkeypatch):
    # a basis that is not optimal and cannot be finished in the pivots allowed: no answer, not a
    # wrong one
    a, G, g = _lp(3)
    monkeypatch.setattr(hb, "_POLISH_PIVOTS", 0)
    h = _Proxy(hb._highspy_dual_model(G, g), shift=1e-6)
    real = h._h.getBasis

    def bad_basis():
        basis = real()
        status = list(basis.col_status)
        basic = [i for i, s in enumerate(status) if s == hb._hs.HighsBasisStatus.kBasic]
        other = next(i for i, s in enumerate(status) if s != hb._hs.HighsBasisStatus.kBasic)
        status[basic[0]], status[other] = status[other], status[basic[0]]
        basis.col_status = status
        return basis

    h.getBasis = bad_basis
    out = hb._highspy_solve(h, a, G, g)
    assert out is None  # a swapped, non-optimal basis and no pivots: no answer


def test_row_lps_stops_finishing_refused_answers(monkeypatch):
    rng = np.random.default_rng(7)
    d, m = 8, 300  # the highspy route of RowLPs (_use_highspy)
    G, g = unit_rows(rng.standard_normal((m, d)), rng.uniform(1.0, 2.0, m))
    finished = []

    def refused(a, G_, g_):  # every DAQP answer refused: (x, y) of a feasible point, no certificate
        return np.zeros(d), np.zeros(G_.shape[0])

    def finish(*args):
        finished.append(1)
        return None

    monkeypatch.setattr(db, "_daqp_answer", refused)
    monkeypatch.setattr(db, "_daqp_refused", finish)
    rows = RowLPs(G, g)
    for i in range(12):
        value, x, y = rows.max(G[i], raise_row=i)
        raised = g.copy()
        raised[i] += 1.0
        assert abs(value - highs_max_tight(G[i], G, raised)) <= 1e-8 * (1 + abs(value))
    assert len(finished) == choice._ROWLPS_TRIAL


def test_row_lps_keeps_finishing_when_it_pays(monkeypatch):
    rng = np.random.default_rng(8)
    d, m = 8, 300
    G, g = unit_rows(rng.standard_normal((m, d)), rng.uniform(1.0, 2.0, m))
    calls = []
    real_answer = db._daqp_answer

    def refused(a, G_, g_):
        out = real_answer(a, G_, g_)
        return out if out is None or len(out) == 2 else out[1:]  # the answer, its certificate not checked

    def finish(a, G_, g_, x, y):  # finished every time (by the facade's chain after DAQP)
        calls.append(1)
        return choice._max_linear_dual_after_daqp(a, G_, g_)

    monkeypatch.setattr(db, "_daqp_answer", refused)
    monkeypatch.setattr(db, "_daqp_refused", finish)
    rows = RowLPs(G, g)
    for i in range(10):
        rows.max(G[i], raise_row=i)
    assert len(calls) == 10  # every refused answer finished: the record says it works


@pytest.mark.parametrize("seed", range(4))
def test_row_lps_takes_the_callers_daqp_answer(monkeypatch, seed):
    # minrep's kept rows: DAQP answered the LP before (its multipliers missed the witness check);
    # RowLPs uses that answer -- certified as it is, or finished -- and does not ask DAQP again
    rng = np.random.default_rng(200 + seed)
    a, G, g = near_parallel_lp(rng, 5, 40) if seed % 2 else _lp(seed, d=5, m=40)
    lower, sense = db._one_sided(G.shape[0])
    x, y = db._daqp_lp(-a, G, g, lower, sense)

    def no_daqp(*args):
        raise AssertionError("DAQP asked again")

    monkeypatch.setattr(db, "_daqp_answer", no_daqp)
    value, xo, yo = RowLPs(G, g).max(a, answer=(x, y))
    assert _certified(a, G, g, xo, yo, value, _CERT_TOL)
    assert abs(value - highs_max_tight(a, G, g)) <= 1e-8 * (1 + abs(value))
