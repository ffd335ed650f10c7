"""RowLPs (invsets.geometry.lp): the one-at-a-time LPs of redundancy removal on one warm model,
against scipy's HiGHS (``linprog``) solving each LP from scratch on the same rows."""

from __future__ import annotations

import numpy as np
import pytest
from geom_helpers import unit_rows
from scipy.optimize import linprog

from invsets.geometry import lp
from invsets.geometry.lp import RowLPs


def _scipy_max(a, G, g):
    res = linprog(-a, A_ub=G, b_ub=g, bounds=[(None, None)] * a.size, method="highs")
    assert res.status == 0
    return -res.fun


@pytest.mark.parametrize("daqp_on", [True, False])
def test_drops_and_raises_match_fresh_lps(monkeypatch, daqp_on):
    if not daqp_on:  # every query on the warm HiGHS model (or the facade's chain)
        monkeypatch.setattr(lp._daqp_backend, "_daqp", None)
    rng = np.random.default_rng(4)
    d, m = 6, 300  # large enough for the highspy route (_use_highspy)
    G, g = unit_rows(rng.standard_normal((m, d)), rng.uniform(1.0, 2.0, m))
    rows = RowLPs(G, g)
    live = np.ones(m, dtype=bool)
    for step in range(40):
        i = int(rng.integers(m))
        if not live[i]:
            continue
        if step % 3 == 0:
            rows.drop(i)
            live[i] = False
            continue
        raised = g.copy()
        raised[i] += 1.0
        value, x, y = rows.max(G[i], raise_row=i)
        ref = _scipy_max(G[i], G[live], raised[live])
        assert abs(value - ref) <= 1e-8 * (1 + abs(ref))
        # the certificate: y >= 0 on the live rows, G_live^T y = a, value = (raised offsets) . y
        assert y.shape == (live.sum(),) and y.min() >= -1e-9
        np.testing.assert_allclose(y @ G[live], G[i], atol=1e-8)
        assert abs(y @ raised[live] - value) <= 1e-8 * (1 + abs(value))
        # and a query without a raise on the same model
        a = rng.standard_normal(d)
        v2, _, _ = rows.max(a)
        assert abs(v2 - _scipy_max(a, G[live], g[live])) <= 1e-8 * (1 + abs(v2))


def test_read_only_arrays_reach_daqp():
    # a Polytope's arrays are read-only, and DAQP's interface refuses read-only buffers: the LP
    # facade must hand it writable copies, or every such LP silently takes the slow back ends
    from invsets import Polytope
    from invsets.geometry.lp import count_lps, max_linear_dual

    P = Polytope.box([-1, -2, -3], [1, 2, 3]).minimal()
    assert not P.A.flags.writeable
    with count_lps() as c:
        value, x, y = max_linear_dual(np.array([1.0, 1.0, 1.0]), P.A, P.b)
    assert abs(value - 6.0) <= 1e-9
    assert c.by_backend["daqp"] == 1 and c.total == 1
