"""minimal(): irredundant H-representations.

References: hand-built systems whose irredundant rows are known by
construction (duplicates, scaled copies, zero rows, rows outside the set), and
two independent routes on random systems: cddlib's own redundancy removal
(``cdd.redundant_rows`` and ``cdd.matrix_canonicalize``, called directly on the
same matrix) and :func:`invsets.geometry.redundancy.naive_redundant_rows`
(one HiGHS LP per row, no ray shooting, no cddlib).
"""

from __future__ import annotations

import numpy as np
import pytest
from geom_helpers import assert_same_rows, cdd_canonical, cdd_irredundant_count, rng_for

from invsets import Polytope, Tolerance, assert_polytopes_equal
from invsets.geometry.redundancy import naive_redundant_rows

SQUARE = (np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]]), np.ones(4))  # [-1, 1]^2


def _unit_rows(P):
    M = P.minimal()
    return np.hstack([M.A, M.b[:, None]])


def _with_extras(A, b, extra_A, extra_b):
    return Polytope(np.vstack([A, extra_A]), np.concatenate([b, extra_b]))


@pytest.mark.parametrize(
    "extra_A, extra_b, why",
    [
        ([[1, 0], [1, 0], [0, -1]], [1, 1, 1], "exact duplicates"),
        ([[2, 0], [0, 3.5], [-1e-3, 0]], [2, 3.5, 1e-3], "positively scaled duplicates"),
        ([[0, 0], [0, 0]], [1, 0], "zero rows with b >= 0"),
        ([[1, 1], [1, -1], [1, 0]], [2, 2, 5], "rows touching a vertex or outside"),
        ([[1, 1]], [2 + 1e-12], "redundant within the tolerance"),
    ],
)
def test_redundant_rows_are_removed(extra_A, extra_b, why):
    A, b = SQUARE
    P = _with_extras(A, b, extra_A, extra_b)
    assert P.n_facets == 4, why
    assert P.n_equalities == 0
    assert_same_rows(_unit_rows(P), np.hstack([A, b[:, None]]), atol=1e-12)
    assert_polytopes_equal(P, Polytope(A, b))


def test_minimal_rows_are_unit_and_a_subset_of_the_input():
    A = np.array([[3.0, 4], [-1, 0], [0, -1], [6, 8], [1, 2]])
    b = np.array([5.0, 0, 0, 10, 100])
    P = Polytope(A, b)
    M = P.minimal()
    # rows: (3,4)/5 with b = 1, -e1, -e2; the scaled copy and the far row are gone
    assert M.A.shape == (3, 2)
    assert np.allclose(np.linalg.norm(M.A, axis=1), 1.0)
    assert_same_rows(_unit_rows(P), [[0.6, 0.8, 1.0], [-1, 0, 0], [0, -1, 0]], atol=1e-12)
    assert M.minimal() is M  # already minimal: returned as is


def test_a_row_that_is_nearly_redundant_but_not_within_tolerance_is_kept():
    # x + y <= 2 - 1e-6 clips the corner (1,1) of the square by about 7e-7: a (tiny) facet
    A, b = SQUARE
    P = _with_extras(A, b, [[1, 1]], [2 - 1e-6])
    assert P.n_facets == 5
    assert P.n_vertices == 5


def test_zero_row_with_negative_offset_is_empty():
    A, b = SQUARE
    assert _with_extras(A, b, [[0, 0]], [-1e-3]).is_empty


def test_counts_against_cddlib_on_a_hand_built_system():
    A, b = SQUARE
    A2 = np.vstack([A, [[1, 0], [2, 0], [0, 0], [1, 1]]])
    b2 = np.concatenate([b, [1, 2, 5, 10]])
    assert (
        Polytope(A2, b2).n_facets == cdd_irredundant_count(A2, b2) == cdd_canonical(A2, b2)[0] == 4
    )


@pytest.mark.parametrize("d", [2, 3, 4, 5, 6])
def test_random_polytopes_against_cddlib(d):
    rng = rng_for(31 + d)
    for trial in range(5):
        m = (6 + 3 * trial) * d
        A = rng.standard_normal((m, d))
        b = rng.uniform(0.5, 1.5, m)
        P = Polytope(A, b)
        ref = cdd_irredundant_count(A, b)
        assert P.n_facets == ref, f"trial {trial}"
        assert cdd_canonical(A, b) == (ref, 0)
        # duplicates, scaled copies and zero rows do not change the count
        k = rng.integers(0, m, size=5)
        A2 = np.vstack([A, A[k], 3.0 * A[k], np.zeros((2, d))])
        b2 = np.concatenate([b, b[k], 3.0 * b[k], [0.0, 1.0]])
        rng_perm = rng.permutation(A2.shape[0])
        P2 = Polytope(A2[rng_perm], b2[rng_perm])
        assert P2.n_facets == ref
        assert_same_rows(_unit_rows(P2), _unit_rows(P), atol=1e-9)


@pytest.mark.parametrize("d", [2, 3, 4, 5, 6])
def test_random_polytopes_against_the_naive_lp_baseline(d):
    rng = rng_for(4242 + d)
    for trial in range(3):
        m = (6 + 2 * trial) * d
        A = rng.standard_normal((m, d))
        b = rng.uniform(0.5, 1.5, m)
        P = Polytope(A, b)
        keep = naive_redundant_rows(A, b, Tolerance(), backend="highs")
        assert P.n_facets == len(keep), f"trial {trial}"
        norms = np.linalg.norm(A[keep], axis=1)
        ref = np.hstack([A[keep] / norms[:, None], (b[keep] / norms)[:, None]])
        assert_same_rows(_unit_rows(P), ref, atol=1e-9)


@pytest.mark.parametrize("d", [2, 3, 4, 5])
def test_random_vertex_clouds_minimal_equals_qhull_facets(d):
    # facets of conv(points): Qhull's facet count for points in general position
    from scipy.spatial import ConvexHull

    rng = rng_for(909 + d)
    X = rng.standard_normal((3 * d + 3, d))
    hull = ConvexHull(X)
    P = Polytope.from_vertices(X)
    assert P.n_facets == hull.simplices.shape[0]  # simplicial in general position
    assert P.n_vertices == hull.vertices.size
    # an H-copy with every row repeated twice, once scaled by 7
    H = Polytope(np.vstack([P.A, 7 * P.A]), np.concatenate([P.b, 7 * P.b]))
    assert H.n_facets == hull.simplices.shape[0]


def test_minimal_with_explicit_tolerance():
    # at tol 1e-3 the clipped corner (depth ~7e-7) is redundant, at the default it is a facet
    A, b = SQUARE
    P = _with_extras(A, b, [[1, 1]], [2 - 1e-6])
    assert P.minimal().A.shape[0] == 5
    assert P.minimal(tol=1e-3).A.shape[0] == 4
    assert P.minimal(tol=Tolerance(atol=1e-12, rtol=0.0)).A.shape[0] == 5


def test_minimal_keeps_equalities_orthonormal():
    # three copies of one equality (scaled), plus inequalities
    P = Polytope(
        [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]],
        [1, 1, 1, 1],
        [[0, 0, 1], [0, 0, 2], [0, 0, -0.5]],
        [1, 2, -0.5],
    )
    M = P.minimal()
    assert M.Ae.shape == (1, 3)
    assert np.allclose(M.Ae @ M.Ae.T, np.eye(1))
    assert np.allclose(np.abs(M.Ae), [[0, 0, 1]])
    assert np.allclose(M.A @ M.Ae.T, 0)  # inequalities orthogonal to the equality
    assert (P.dim, P.n_facets) == (2, 4)


def test_inconsistent_copies_of_an_equality_are_empty():
    P = Polytope([[1, 0]], [1], [[0, 1], [0, 2]], [1, 2.5])  # y = 1 and y = 1.25
    assert P.is_empty


def _symmetric_system(rng, d, half, centre):
    """Rows ``(a, b)`` and their mirrors ``(-a, b - 2 a . centre)`` about ``centre``, shuffled."""
    A = rng.standard_normal((half, d))
    A /= np.linalg.norm(A, axis=1)[:, None]
    b = rng.uniform(0.5, 1.5, half) + A @ centre
    A2 = np.vstack([A, -A])
    b2 = np.concatenate([b, b - 2 * A @ centre])
    perm = rng.permutation(2 * half)
    return A2[perm], b2[perm]


@pytest.mark.parametrize("d", [4, 5, 6, 7])
def test_centrally_symmetric_polytopes_against_the_naive_lp_baseline(d):
    # the symmetric route decides one row of each mirror pair and copies the verdict: the
    # result must equal one HiGHS LP per row (which knows nothing of the symmetry)
    from invsets.geometry.redundancy import central_partners

    rng = rng_for(777 + d)
    for trial in range(3):
        centre = rng.uniform(-2.0, 2.0, d)
        A, b = _symmetric_system(rng, d, (5 + 2 * trial) * d, centre)
        pairs = central_partners(A, b)
        assert pairs is not None, "a system built symmetric was not recognised"
        partner, s = pairs
        assert np.allclose(s, centre, atol=1e-9)
        assert np.allclose(A[partner], -A, atol=0)
        P = Polytope(A, b)
        keep = naive_redundant_rows(A, b, Tolerance(), backend="highs")
        assert P.n_facets == len(keep), f"trial {trial}"
        assert_same_rows(_unit_rows(P), np.hstack([A[keep], b[keep, None]]), atol=1e-9)


def test_central_partners_rejects_nearly_symmetric_systems():
    from invsets.geometry.redundancy import central_partners

    rng = rng_for(9090)
    A, b = _symmetric_system(rng, 5, 20, np.zeros(5))
    assert central_partners(A, b) is not None
    b_off = b.copy()
    b_off[3] += 1e-6  # one offset moved: no common centre any more
    assert central_partners(A, b_off) is None
    A_off = A.copy()
    A_off[0] = A_off[0] + 1e-6
    A_off[0] /= np.linalg.norm(A_off[0])  # one normal turned: no exact mirror
    assert central_partners(A_off, b) is None
    assert central_partners(A[:-1], b[:-1]) is None  # odd number of rows


@pytest.mark.parametrize("d", [4, 6])
def test_families_of_nearly_parallel_redundant_rows(d):
    # the rows an invariant-set iteration leaves behind: next to each facet, a family of copies
    # turned further and further in one direction, each just missing the set.  Redundancy proofs reuse cached optimal bases, so far
    # fewer LPs than redundant rows are solved; the result must still equal one HiGHS LP per row.
    from scipy.optimize import linprog

    from invsets.geometry.lp import count_lps

    rng = rng_for(5150 + d)
    A = rng.standard_normal((4 * d, d))
    A /= np.linalg.norm(A, axis=1)[:, None]
    b = rng.uniform(0.5, 1.5, A.shape[0])
    rows, offs = [A], [b]
    for i in range(A.shape[0]):
        u = rng.standard_normal(d)
        for k in range(1, 4):
            a = A[i] + 1e-3 * k * u
            a /= np.linalg.norm(a)
            res = linprog(-a, A_ub=A, b_ub=b, bounds=(None, None), method="highs")
            rows.append(a[None, :])
            offs.append(np.array([-res.fun + 1e-6 * k]))  # misses the set by 1e-6 k
    A2, b2 = np.vstack(rows), np.concatenate(offs)
    perm = rng.permutation(A2.shape[0])
    A2, b2 = A2[perm], b2[perm]
    keep = naive_redundant_rows(A2, b2, Tolerance(), backend="highs")
    with count_lps() as c:
        P = Polytope(A2, b2)
        got = _unit_rows(P)
    n_red = A2.shape[0] - len(keep)
    assert P.n_facets == len(keep)
    assert_same_rows(got, np.hstack([A2[keep], b2[keep, None]]), atol=1e-9)
    assert c.total < 0.8 * n_red, f"{c.total} LPs for {n_red} redundant rows: the basis cache did not help"


def test_minimal_form_writes_no_negative_zero_offsets():
    # a box from 0 (its row -x <= -0) and a set given with a -0.0 offset: the rows written by
    # minimal() (and exported by to_dict) carry +0.0, not -0.0
    for P in (Polytope.box([0.0, -1.0], [2.0, 0.0]),
              Polytope(np.array([[1.0], [-1.0]]), np.array([2.0, -0.0]))):
        b = P.minimal().b
        assert not np.any(np.signbit(b) & (b == 0)), b


@pytest.mark.parametrize("lo, hi", [([-1, -1], [1, 1]), ([0, 0], [2, 4]), ([-0.6] * 4, [1] * 4),
                                    ([-1, -2, -3], [3, 2, 1]), ([5.0], [5.5]), ([-1e-3] * 3, [2e-3] * 3)])
def test_a_box_knows_its_canonical_form_without_an_lp(lo, hi):
    # Polytope.box writes its canonical form itself (its 2 n rows are its facets); it must be
    # what minimal() computes from the same rows by LPs: the same rows in the same order, a
    # Chebyshev ball of the same radius, and the centre inside with that clearance
    from invsets.geometry.lp import count_lps

    with count_lps() as c:
        P = Polytope.box(lo, hi)
        can = P._canon()
    assert c.total == 0
    Q = Polytope(P.A, P.b)  # the same rows, no canonical form attached
    ref = Q._canon()
    np.testing.assert_array_equal(can.A, ref.A)
    np.testing.assert_array_equal(can.b, ref.b)
    assert can.radius == pytest.approx(ref.radius, rel=1e-12)
    assert np.all(can.b - can.A @ can.center >= can.radius - 1e-12)
    assert P.minimal() is P or np.array_equal(P.minimal().A, ref.A)


@pytest.mark.parametrize("lo, hi", [([-1e-9, -1e-9], [1e-9, 1e-9]), ([1e8, 1e8], [1e8 + 1, 1e8 + 1]),
                                    ([0.0, 1.0], [0.0, 2.0])])
def test_thin_or_flat_boxes_still_go_through_the_flat_set_rule(lo, hi):
    # a box the tolerance makes flat keeps minimal_hrep's handling (implicit equalities, and the
    # ScaleWarning where the collapse comes from the tolerance, not from the data)
    import warnings

    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        P = Polytope.box(lo, hi)
        assert P.n_equalities >= 1
    ref = Polytope(P.A, P.b)
    with warnings.catch_warnings(record=True) as w2:
        warnings.simplefilter("always")
        assert ref.n_equalities == P.n_equalities
    assert [type(x.message) for x in w] == [type(x.message) for x in w2]
