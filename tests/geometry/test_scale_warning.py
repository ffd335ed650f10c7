"""A set that collapses because of the tolerance, not because of rounding, warns (issue 14).

The verdicts themselves follow the documented policy (docs/guide.md, section 7; the flatness
threshold is relative to the rows' offsets, see test_hard_cases.py): a box of half-width 1e-9 at
the origin and a unit square centred at (1e8, 1e8) are points.  Their widths (2e-9 and 1) are far
above the rounding of their data (1e-12 relative), so a ScaleWarning must say so; sets that are
flat by construction (a segment written as two opposite rows) or wide enough must not warn.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from invsets import Polytope
from invsets.tolerance import ScaleWarning


def _dim_and_warnings(P):
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        dim = P.dim
    return dim, [w for w in rec if issubclass(w.category, ScaleWarning)]


@pytest.mark.parametrize("lo, hi, width", [
    ([-1e-9, -1e-9], [1e-9, 1e-9], 2e-9),                    # below atol
    ([1e8 - 0.5, 1e8 - 0.5], [1e8 + 0.5, 1e8 + 0.5], 1.0),   # rtol * 1e8 = 0.1 per row
    ([1e6, 1e6], [1e6 + 1e-3, 1e6 + 1e-3], 1e-3),            # rtol * 1e6 = 1e-3 per row
])
def test_collapse_by_tolerance_warns(lo, hi, width):
    dim, rec = _dim_and_warnings(Polytope.box(lo, hi))
    assert dim == 0  # the documented verdict
    assert len(rec) >= 1
    msg = str(rec[0].message)
    assert "treated as flat" in msg and "tol=" in msg
    assert f"{width:.3g} wide" in msg
    assert rec[0].filename == __file__  # points at the caller, not at invsets


def test_smaller_tolerance_keeps_the_square_and_does_not_warn():
    P = Polytope.box([1e8 - 0.5, 1e8 - 0.5], [1e8 + 0.5, 1e8 + 0.5])
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        M = P.minimal(tol=1e-14)
    assert not [w for w in rec if issubclass(w.category, ScaleWarning)]
    assert M.Ae.shape[0] == 0 and M.A.shape[0] == 4


@pytest.mark.parametrize("P, dim", [
    (Polytope([[1, 0], [-1, 0], [0, 1], [0, -1]], [1, -1, 1, 1]), 1),  # the segment x = 1
    (Polytope.box([0, 0], [1, 1]), 2),
    (Polytope.box([1e8 - 10, 1e8 - 10], [1e8 + 10, 1e8 + 10]), 2),    # wide enough at 1e8
    (Polytope.from_vertices(np.array([[0.0, 0.0], [1.0, 1.0]])), 1),
])
def test_no_warning_when_the_verdict_is_not_the_tolerances(P, dim):
    got, rec = _dim_and_warnings(P)
    assert got == dim
    assert rec == []
