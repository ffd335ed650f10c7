"""The certified DAQP fast path of minimal(): :func:`invsets.geometry.minrep.certified_minrep`.

References: :func:`invsets.geometry.redundancy.naive_redundant_rows` (one HiGHS LP per row, no
DAQP, no ray shooting) on random systems, and hand-made wrong classifications fed in place of
``daqp.minrep``: the certificates must catch a removed facet and a kept redundant row.
"""

from __future__ import annotations

import numpy as np
import pytest
from geom_helpers import fake_minrep, random_offset_system, unit_rows

from invsets import DEFAULT_TOL
from invsets.geometry import minrep
from invsets.geometry.redundancy import _chebyshev, naive_redundant_rows


@pytest.mark.parametrize("d, m", [(2, 60), (3, 80), (4, 120), (5, 120), (6, 150)])
def test_same_rows_as_one_lp_per_row(d, m):
    A, b = random_offset_system(1400 + d, m, d)
    y0, _ = _chebyshev(A, b)
    keep = minrep.certified_minrep(A, b, y0, DEFAULT_TOL)
    assert keep is not None
    np.testing.assert_array_equal(keep, naive_redundant_rows(A, b, DEFAULT_TOL))


def test_a_removed_facet_is_caught_and_put_back(monkeypatch):
    # the cube [-1, 1]^4 with one redundant row x1 + x2 <= 3; a classification that drops the
    # facet x1 <= 1 must not be accepted (the removed row's LP over the rest is 2 > 1): the
    # repair round puts it back and certifies again, so the answer is the true facets
    d = 4
    A = np.vstack([np.eye(d), -np.eye(d), [[1, 1, 0, 0]]])
    b = np.r_[np.ones(2 * d), 3.0]
    A, b = unit_rows(A, b)
    mask = np.zeros(A.shape[0], dtype=int)
    mask[0] = 1  # "x1 <= 1 is redundant": wrong
    fake_minrep(monkeypatch, minrep, mask)
    y0, _ = _chebyshev(A, b)
    np.testing.assert_array_equal(minrep.certified_minrep(A, b, y0, DEFAULT_TOL), np.arange(2 * d))


def test_a_classification_wrong_both_ways_is_repaired(monkeypatch):
    # the facet x1 <= 1 removed, the redundant rows x1 + x2 <= 3 and x2 <= 5 kept: the first
    # round drops x2 <= 5, keeps x1 + x2 <= 3 (a facet of the wrong set) and finds the cutting
    # row; the repair round drops x1 + x2 <= 3 and certifies the eight facets (the same rows as
    # the naive one-LP-per-row route)
    d = 4
    A = np.vstack([np.eye(d), -np.eye(d), [[1, 1, 0, 0]], [[0, 1, 0, 0]]])
    b = np.r_[np.ones(2 * d), 3.0, 5.0]
    A, b = unit_rows(A, b)
    mask = np.zeros(A.shape[0], dtype=int)
    mask[0] = 1
    fake_minrep(monkeypatch, minrep, mask)
    y0, _ = _chebyshev(A, b)
    keep = minrep.certified_minrep(A, b, y0, DEFAULT_TOL)
    np.testing.assert_array_equal(keep, naive_redundant_rows(A, b, DEFAULT_TOL))
    np.testing.assert_array_equal(keep, np.arange(2 * d))


def test_a_kept_redundant_row_is_dropped(monkeypatch):
    # a classification that keeps everything: the redundant row (max of x1 + x2 on the cube is
    # 2 < 3) goes, the eight facets stay
    d = 4
    A = np.vstack([np.eye(d), -np.eye(d), [[1, 1, 0, 0]]])
    b = np.r_[np.ones(2 * d), 3.0]
    A, b = unit_rows(A, b)
    fake_minrep(monkeypatch, minrep, np.zeros(A.shape[0], dtype=int))
    y0, _ = _chebyshev(A, b)
    np.testing.assert_array_equal(minrep.certified_minrep(A, b, y0, DEFAULT_TOL), np.arange(2 * d))


def test_of_two_equal_rows_one_stays(monkeypatch):
    # a square with its right side given twice (1e-13 apart, below the duplicate merge): each copy
    # is implied by the other, and exactly one must stay (the set would lose that side otherwise)
    A = np.array([[1.0, 0], [1.0, 1e-13], [-1, 0], [0, 1], [0, -1]])
    b = np.ones(5)
    A, b = unit_rows(A, b)
    fake_minrep(monkeypatch, minrep, np.zeros(5, dtype=int))
    y0, _ = _chebyshev(A, b)
    keep = minrep.certified_minrep(A, b, y0, DEFAULT_TOL)
    assert keep is not None and keep.size == 4 and set(keep) >= {2, 3, 4}


def test_many_removed_rows_use_the_batched_certificates(monkeypatch):
    # 400 rows in R^4, most redundant: the batch proves them, the LPs left are few (the Chebyshev
    # centre is not counted here: it is computed before); the rows agree with the naive route
    from invsets.geometry.lp import count_lps

    A, b = random_offset_system(1499, 400, 4)
    y0, _ = _chebyshev(A, b)
    with count_lps() as c:
        keep = minrep.certified_minrep(A, b, y0, DEFAULT_TOL)
    np.testing.assert_array_equal(keep, naive_redundant_rows(A, b, DEFAULT_TOL))
    removed = A.shape[0] - keep.size
    assert removed > 200
    assert c.total < removed / 4
