"""The one tolerance policy of the toolkit.

All geometric decisions (is a point inside, is a row redundant, is a set
empty, are two sets equal) compare a *normalised* residual with a threshold.
Inequality rows are scaled to unit Euclidean norm before any comparison, so
the residual ``a_i x - b_i`` is a signed distance to the hyperplane.  The
threshold is ``atol + rtol * scale`` where ``scale`` is the magnitude of the
quantity being compared (``|b_i|`` for a row), see :meth:`Tolerance.bound`.

Every public function that makes such a decision takes ``tol=`` (a
:class:`Tolerance`, a float that sets both ``atol`` and ``rtol``, or ``None``
for :data:`DEFAULT_TOL`).

>>> from invsets import Tolerance, DEFAULT_TOL
>>> DEFAULT_TOL
Tolerance(atol=1e-09, rtol=1e-09)
>>> Tolerance(atol=1e-6, rtol=1e-3).bound(10.0)
0.010001
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ArgumentTypeError, NonFiniteError

__all__ = ["Tolerance", "DEFAULT_TOL", "as_tolerance", "ScaleWarning", "ROUNDING_REL", "LP_CERT_REL",
           "PIVOT_TOL", "SINGULAR_DET", "HIGHS_FEAS_TOL", "DAQP_PRIMAL_TOL", "FLAT_FACTOR", "RAY_TIE_REL"]


@dataclass(frozen=True)
class Tolerance:
    """Absolute and relative tolerance for geometric decisions.

    Parameters
    ----------
    atol : float
        Absolute part of the threshold, in the units of normalised rows
        (a distance).  Default ``1e-9``.
    rtol : float
        Relative part, multiplied by the magnitude of the compared quantity.
        Default ``1e-9``.
    """

    atol: float = 1e-9
    rtol: float = 1e-9

    def __post_init__(self) -> None:
        for name in ("atol", "rtol"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise NonFiniteError(
                    f"Tolerance.{name} must be a finite number >= 0, got {value!r}"
                )

    def bound(self, scale=0.0):
        """Threshold ``atol + rtol * |scale|`` (works elementwise on numpy arrays)."""
        return self.atol + self.rtol * abs(scale)


DEFAULT_TOL = Tolerance()


class ScaleWarning(UserWarning):
    """A set was treated as flat (lower-dimensional) because of the tolerance, not because of
    rounding.

    The flatness test compares a set's Chebyshev radius with ``10 * tol.bound(b)`` of the rows
    that confine it, so it scales with the rows' offsets: a unit square centred at (1e8, 1e8),
    whose rows ``x <= 1e8 + 0.5`` are known only to ``rtol * 1e8 = 0.1``, is a point, and so is a
    box of half-width 1e-9 at the origin (below ``atol``).  That is the documented policy, but
    the set is full-dimensional in floating point (its width is far above the rounding of its
    data, ``ROUNDING_REL * (1 + |centre|)``), so this warning says so.  To keep such a set, move it
    near the origin, rescale it, or pass a smaller ``tol=`` (``minimal(tol=...)``).
    """


# -- named thresholds of the geometry kernel ------------------------------------------------
# Numbers that are not the user's tolerance but the kernel's own judgement of rounding and of
# solver accuracy.  One line each says what the number means; the modules import them from here.

#: Relative rounding level of a set's data (about 1e4 machine epsilons): a width below
#: ``ROUNDING_REL * (1 + |centre|)`` is rounding; collapsing it raises no ScaleWarning, and a kept
#: row implied by the others to this level is dropped as weakly redundant.
ROUNDING_REL = 1e-12

#: Relative accuracy to which every accepted LP optimum is certified from both sides (primal
#: feasibility, dual feasibility, equal objective values), and every Farkas certificate.
LP_CERT_REL = 1e-9

#: A direction component below this counts as parallel in ratio tests (rays hitting rows, the
#: simplex method's entering and leaving rows).
PIVOT_TOL = 1e-12

#: A basis of unit rows whose determinant is below this is treated as singular.
SINGULAR_DET = 1e-12

#: A rank-one (Sherman-Morrison) update of a basis inverse whose denominator is below this is
#: refused as nearly singular (the primal simplex pivots of lp._certify._polish / _crossover).
BASIS_UPDATE_MIN = 1e-10

#: Exact invariance of an MPI iterate (invariance._mpi_float, the check at a stop without a clear
#: margin): every successor row may exceed its offset by at most this (rows of the iterate, in
#: their own scale), on the vertices or by an LP's dual bound.
EXACT_INVARIANCE_SLACK = 1e-12
#: A row an MPI iteration drops as redundant is dropped "with a clear margin" when it misses the
#: iterate by more than ``max(tol, CLEAR_MARGIN_MIN)``: such margins carry over to the later steps,
#: so a stop with them is exact whatever the eigenvalues (invariance.mpi, invariance._exactness).
CLEAR_MARGIN_MIN = 1e-9
#: The dual bound of that check counts only when ``y >= 0`` solves ``y^T G = r`` to this
#: (relative to ``|r|``): tight enough that the rounding of the bound stays below the slack.
TIGHT_DUAL_REL = 1e-14

#: Feasibility tolerance asked of HiGHS (two orders below its default, so that its answers pass
#: the LP_CERT_REL certificate).
HIGHS_FEAS_TOL = 1e-10

#: DAQP's primal tolerance for LPs: a row violated by less counts as satisfied; below LP_CERT_REL.
DAQP_PRIMAL_TOL = 1e-11

#: A set is flat when its Chebyshev radius is below FLAT_FACTOR * tol.bound(b) of the rows that
#: confine the ball (redundancy.minimal_hrep).
FLAT_FACTOR = 10.0

#: Ray shooting: two rows hit within this relative distance along a ray are a tie (the ray passes
#: through a lower-dimensional face and proves nothing).
RAY_TIE_REL = 1e-7


def as_tolerance(tol: Tolerance | float | None) -> Tolerance:
    """Normalise the ``tol=`` argument of public functions.

    ``None`` gives :data:`DEFAULT_TOL`; a number ``t`` gives
    ``Tolerance(atol=t, rtol=t)``; a :class:`Tolerance` is returned unchanged.
    """
    if tol is None:
        return DEFAULT_TOL
    if isinstance(tol, Tolerance):
        return tol
    if isinstance(tol, (int, float)) and not isinstance(tol, bool):
        return Tolerance(atol=float(tol), rtol=float(tol))
    raise ArgumentTypeError(f"tol must be a Tolerance, a float or None, got {type(tol).__name__}")


# -- named thresholds of the mpQP solver (invsets.parametric.mpqp) --------------------------
# Relative ones multiply max(1, the size of the compared data) or Θ's smallest extent (``scale``).

#: H is symmetric / positive semi-definite to this relative level (input checks of MPQP).
MPQP_MATRIX_REL = 1e-9
#: H's smallest eigenvalue below this fraction of its largest: H is singular and DAQP gets a
#: proximal term.
MPQP_SINGULAR_REL = 1e-10
#: DAQP's primal tolerance for the mpQP's QPs and LPs, and its proximal stopping tolerance.
MPQP_DAQP_PRIMAL_TOL = 1e-10
MPQP_DAQP_ETA_PROX = 1e-12
#: KKT certificate of a DAQP LP optimum: primal rows to this relative level, multipliers'
#: signs and complementarity to MPQP_KKT_DUAL_TOL, stationarity to MPQP_KKT_STATIONARITY_REL
#: (loose: DAQP's LP mode perturbs the problem proximally by about 1e-6).
MPQP_KKT_PRIMAL_REL = 1e-8
MPQP_KKT_DUAL_TOL = 1e-7
MPQP_KKT_STATIONARITY_REL = 1e-5
#: A multiplier above this (relative to the largest) makes a row strongly active; a slack below
#: MPQP_ACTIVE_SLACK_REL makes it weakly active; a KKT law of a candidate basis must give
#: multipliers >= -MPQP_ACTIVE_LAM_REL and reproduce the QP solution to MPQP_LAW_MATCH_REL.
MPQP_ACTIVE_LAM_REL = 1e-9
MPQP_ACTIVE_SLACK_REL = 1e-8
MPQP_LAW_MATCH_REL = 1e-7
#: Pivoted QR: a diagonal entry below this fraction of the largest ends the rank (LICQ test).
MPQP_RANK_REL = 1e-9
#: A region row of norm below MPQP_ZERO_ROW is a constant: infeasible when its offset is below
#: -MPQP_ZERO_ROW_SLACK; two unit rows with cosine above 1 - MPQP_PARALLEL_COS are duplicates.
MPQP_ZERO_ROW = 1e-12
MPQP_ZERO_ROW_SLACK = 1e-10
MPQP_PARALLEL_COS = 1e-12
#: A row that the bounding box of a region keeps below its offset by this (relative to Θ's
#: extent) cannot be a facet.
MPQP_REACH_REL = 1e-9
#: A region found from a point must contain it to this (relative to Θ's extent); a point is
#: covered by a known region when it lies inside it by MPQP_COVER_MARGIN (a margin, so ≤ 0).
MPQP_CONTAINS_REL = 1e-7
MPQP_COVER_MARGIN = -1e-12
#: Proximal weight DAQP adds when H is singular; Θ's smallest extent is floored at
#: MPQP_MIN_EXTENT (a flat Θ is refused earlier; the floor only avoids a division by zero).
MPQP_PROX = 1e-6
MPQP_MIN_EXTENT = 1e-12


# -- named thresholds of the Qhull and cddlib wrappers (invsets.geometry.qhull, cddwrap) ------
# "Relative" ones multiply 1 + the largest coordinate (or offset) of the data they compare.

#: Affine rank of a point set: singular values of the centred points above this (times
#: max(1, max|V|)) count; the same test as Polytope.dim.
AFFINE_RANK_REL = 1e-9
#: Qhull's pre-merging run ('C-n'): facets whose centrums lie within this (relative) of each
#: other are merged; about 20 times Qhull's own roundoff, far below the checks that follow.
QHULL_PREMERGE_REL = 1e-13
#: Entries of a unit facet normal below this are the SVD's rounding noise and are set to 0 (an
#: axis normal then stays exact).
NORMAL_NOISE = 1e-14
#: A group of hull points lies on one facet when all are within this (relative) of their
#: least-squares plane; a point set or simplex whose (k-1)-dimensional spread (its (k-1)-th
#: singular value) is below it is too thin to determine a facet.
FACET_PLANE_REL = 1e-10
#: Every given point satisfies every facet row computed from Qhull's hull to this (relative),
#: and a point lies on a row within it (vertices of conv(V) from the facets).
HULL_FEAS_REL = 1e-9
#: Distances within which a row is refitted to the points near it (relative), widest first.
REFIT_WIDTHS = (1e-6, 1e-7, 1e-8)
#: The rows active at a point have rank k when the k-th eigenvalue of their Gram matrix exceeds
#: this (a k-th singular value above 1e-6): below, the point is on a lower-dimensional face.
ACTIVE_RANK_EIG = 1e-12
#: Copies of one vertex from Qhull's halfspace intersection closer than this (per-coordinate
#: relative distance) are merged.
HALFSPACE_MERGE_REL = 1e-10
#: Qhull's halfspace intersection needs an interior point: a Chebyshev radius above this
#: (relative to the offsets); and each of its vertices must lie on n rows within it.
HALFSPACE_INTERIOR_REL = 1e-9
#: A generator whose homogenising coordinate is below this times its norm is a ray (cddlib's
#: float arithmetic leaves about 1e-17 there).
CDD_RAY_REL = 1e-12
#: Rows of norm below this are ignored as zero rows.
ZERO_ROW_NORM = 1e-12
#: Computed vertices satisfy their rows to this (relative to 1 + |b|): looser than the facets'
#: HULL_FEAS_REL because cddlib's float vertices of ill-conditioned vertices are only that
#: accurate; also how far a point may be from a row and count as on it (vertices_complete).
VERTEX_FEAS_REL = 1e-8
#: Polygon vertices by angular order (geometry/planar.py): consecutive normals closer than this
#: angle (radians) are left to the general route, since their intersection carries a rounding
#: error of about eps / angle (2e-9 at this value, relative to the offsets).
PLANAR_MIN_GAP = 1e-7
#: Vertices by the edge walk (geometry/edgewalk.py): a row whose slack at a vertex, or two rows
#: whose blocking points on an edge, are within this (relative to 1 + |b|) count as degenerate,
#: and the walk leaves the set to the general route.
EDGEWALK_SEPARATION_REL = 1e-9
#: Facets computed from given points (cddlib's V -> H) must hold every point to this (half the
#: default tolerance, so that contains() accepts each point).
FACET_FEAS_REL = 0.5e-9
#: Vertex polish: a vertex violating a row by more than POLISH_TRIGGER_REL is moved to the
#: least-squares solution of its rows active within POLISH_ACTIVE_REL (both relative).
POLISH_TRIGGER_REL = 1e-13
POLISH_ACTIVE_REL = 1e-7
#: Two vertex lists agree when each point is within this (relative) of a point of the other.
SAME_POINTS_REL = 1e-7
#: A ray or line of cddlib's output is a recession direction when no unit row exceeds this on it
#: (a "ray" along a thin sliver of a bounded set violates some rows by much more).
RAY_VALID_TOL = 1e-10

# -- named thresholds of the set operations (invsets.geometry.operations, projection, predicates,
# volume) ------------------------------------------------------------------------------------

#: A row of A M (a mapped or sliced row) whose norm is below this times the norm of the row it
#: came from (and of M) is rounding residue and becomes the constant row 0 <= b.
MAP_RESIDUE_REL = 1e-12
#: P ⊖ Q keeps an equality a x = b of P only when Q's extent along a, max - min of a q, is below
#: this (relative to 1 + |max a q|); otherwise the difference is empty.
EQUALITY_FLAT_REL = 1e-9
#: Fourier-Motzkin elimination: a coefficient of magnitude at most this counts as zero (no pivot,
#: neither in the positive nor in the negative rows).
FM_ZERO_COEF = 1e-12
#: support(): a known ray r (or line) with d . r above this makes the support in d infinite.
SUPPORT_RAY_TOL = 1e-12
#: volume(): a vertex lies on a facet when within VOLUME_ON_FACET_REL * (1 + |b|) of its offset,
#: never less than VOLUME_ON_FACET_FLOOR times the vertices' scale (their rounding).
VOLUME_ON_FACET_REL = 1e-9
VOLUME_ON_FACET_FLOOR = 1e-12
