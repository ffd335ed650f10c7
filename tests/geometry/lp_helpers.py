"""Helpers for the tests of the LP back ends: unlike ``geom_helpers`` (independent routes only),
these call :mod:`invsets.geometry.lp` itself, to produce the inputs the routines under test get."""

from __future__ import annotations

import numpy as np
from geom_helpers import near_parallel_lp

import invsets.geometry.lp._daqp_backend as db
from invsets.geometry.lp._certify import _CERT_TOL, _certified


def daqp_answer(a, G, g):
    """DAQP's raw answer to ``max a . x  s.t.  G x <= g``: ``(x, y, refused)`` with ``refused``
    when its multipliers miss the certificate (the answers the face LP and the crossover
    finish), or None when DAQP reports no optimum."""
    lower, sense = db._one_sided(G.shape[0])
    out = db._daqp_lp(-a, G, g, lower, sense)
    if out is None:
        return None
    x, y = out
    return x, y, not _certified(a, G, g, x, y, float(a @ x), _CERT_TOL)


def near_parallel_answers(seed: int, d: int, count: int = 40, rows: int = 40):
    """``count`` LPs of :func:`geom_helpers.near_parallel_lp` (``rows`` rows in ``d`` variables,
    drawn from ``seed``) with DAQP's raw answers: ``(a, G, g, answer)`` with ``answer`` as
    :func:`daqp_answer` gives it."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        a, G, g = near_parallel_lp(rng, d, rows)
        yield a, G, g, daqp_answer(a, G, g)
