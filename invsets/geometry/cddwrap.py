"""Thin, numpy-friendly wrappers around pycddlib's representation conversions.

Conventions: an H-representation is ``(A, b, Ae, be)`` meaning
``{x : A x <= b, Ae x = be}``; a V-representation is ``(V, R, L)`` meaning
``conv(V) + cone(R) + span(L)`` (rows are points / directions).  cddlib stores
``[b, -A]`` for inequalities and ``[1, v]`` / ``[0, r]`` for generators.

The ``exact_*`` variants run cddlib in GMP rational arithmetic
(``cdd.gmp``) on :class:`fractions.Fraction` input, for certification.
"""

from __future__ import annotations

from fractions import Fraction

import cdd
import cdd.gmp
import numpy as np

from ..errors import SolverError
from ..tolerance import (
    CDD_RAY_REL,
    FACET_FEAS_REL,
    HALFSPACE_INTERIOR_REL,
    POLISH_ACTIVE_REL,
    POLISH_TRIGGER_REL,
    RAY_VALID_TOL,
    SAME_POINTS_REL,
    VERTEX_FEAS_REL,
    ZERO_ROW_NORM,
)
from .chebyshev import chebyshev_ball
from .edgewalk import vertex_list_closed
from .qhull import (  # noqa: F401 - qhull_facets, QHULL_MAX_DIM: part of this module's interface
    QHULL_MAX_DIM,
    _affine_frame,
    _convex_hull,
    _on_vertices,
    _qhull_hrep,
    _qhull_vertices,
    _runs_for,
    qhull_facets,
)

__all__ = ["h_to_v", "v_to_h", "exact_h_to_v", "implicit_equalities", "vertices_complete"]

def _h_matrix(A, b, Ae, be, module=cdd):
    m = A.shape[0]
    rows = [np.hstack([b[:, None], -A])]
    if Ae.shape[0]:
        rows.append(np.hstack([be[:, None], -Ae]))
    arr = np.vstack(rows)
    return module.matrix_from_array(
        arr, rep_type=cdd.RepType.INEQUALITY, lin_set=range(m, m + Ae.shape[0])
    )


def _split_generators(gen, n):
    arr = np.asarray(gen.array, dtype=float).reshape(-1, n + 1)
    lin = sorted(gen.lin_set)
    is_line = np.zeros(arr.shape[0], dtype=bool)
    is_line[lin] = True
    # cddlib's float arithmetic can leave rounding noise (e.g. -3.9e-17) in the homogenising
    # coordinate of a ray; dividing by it would turn the ray into a "vertex" at 1e16
    norms = np.linalg.norm(arr, axis=1)
    is_ray = (np.abs(arr[:, 0]) <= CDD_RAY_REL * norms) & ~is_line
    is_vertex = ~is_ray & ~is_line
    V = arr[is_vertex, 1:] / arr[is_vertex, :1]
    R = arr[is_ray, 1:]
    L = arr[is_line, 1:]
    return V, R, L


def vertices_complete(
    V, A, b, Ae=None, be=None, max_dim: int = QHULL_MAX_DIM, feas: float = VERTEX_FEAS_REL
) -> bool:
    """Whether ``conv(V)`` is the polytope ``P = {x : A x <= b, Ae x = be}``.

    Checks first that ``V`` lies in ``P``, so ``conv(V) ⊆ P``.  When every facet of ``conv(V)``
    (computed by Qhull, an independent code, within the affine hull given by ``Ae x = be``) lies
    on the hyperplane
    of a row of ``A x <= b``, also ``P ⊆ conv(V)``: nothing is missing.  cddlib's floating-point
    double description can silently drop vertices between nearly parallel rows (e.g. many
    tangent lines of a circle), and its V-to-H conversion can drop facets; this detects both.
    Sets of dimension above ``max_dim`` are only checked for feasibility (Qhull's triangulation
    grows too fast).
    """
    n = V.shape[1]
    if V.shape[0] == 0:
        return False
    # every point must satisfy the rows within feas * (1 + |b|) (rows of unit norm).  For facets
    # computed from given points (V -> H) this is half the default tolerance, so that contains()
    # accepts every point: cddlib's own tolerance is coarser (~1e-7), and facets 7e-9 off a vertex
    # of near-duplicate points made P.issubset(P) False.  Computed vertices (H -> V) of
    # ill-conditioned vertices are only accurate to about 1e-8.
    if not _rows_hold(V, A, b, True, feas):
        return False
    if Ae is not None and not _rows_hold(V, Ae, be, False, feas):
        return False
    if Ae is not None and Ae.shape[0]:
        from scipy.linalg import null_space

        Z = null_space(Ae)
        x0 = np.linalg.lstsq(Ae, be, rcond=None)[0]
        V, A, b = (V - x0) @ Z, A @ Z, b - A @ x0
        n = Z.shape[1]
    if n == 0:
        return V.shape[0] >= 1
    if V.shape[0] < n + 1:
        # fewer than n + 1 points cannot span a full-dimensional set; for a set that really
        # is flat this only costs a recomputation in exact arithmetic
        return False
    if n > max_dim:
        return True
    norms = np.linalg.norm(A, axis=1)
    live = norms > ZERO_ROW_NORM
    A, b = A[live] / norms[live, None], b[live] / norms[live]
    eps = VERTEX_FEAS_REL * (1.0 + np.abs(V).max())
    onV = np.abs(V @ A.T - b) <= eps  # (nv, m): which rows pass through which points
    if n == 1:
        ends = [int(np.argmin(V[:, 0])), int(np.argmax(V[:, 0]))]
        return bool(np.all(np.any(onV[ends], axis=1)))
    from scipy.spatial import QhullError

    hull = None
    for run in _runs_for(n):  # clustered vertices stop Qhull's default merging; its joggle only
        try:                  # errs on the safe side here
            hull = _convex_hull(V, run)
            break
        except (QhullError, ValueError):
            continue
    if hull is None:
        return False
    simplices, normals = hull.simplices, hull.equations[:, :n]
    for k in range(0, simplices.shape[0], 256):  # chunks keep the (chunk, n, m) mask small
        on = np.all(onV[simplices[k:k + 256]], axis=1)  # rows through all points of a facet simplex
        # ... and parallel to it: points clustered within eps at a degenerate vertex lie "on" many
        # rows whatever the direction of the facet they span (8 points of a 425-vertex polytope
        # passed the point test alone)
        on &= normals[k:k + 256] @ A.T >= 1.0 - 1e-6
        if not np.all(np.any(on, axis=1)):
            return False
    return True


def _polish_vertices(V, A, b, Ae, be):
    """One least-squares refinement of cddlib's float vertices on their active rows.

    cddlib's vertices of ill-conditioned (nearly degenerate) vertices can violate their own
    rows by 1e-9 to 1e-8, more than the default tolerance, so that a computed vertex of
    ``P ∩ Q`` was "not in P".  Each vertex is moved to the least-squares solution of its
    active rows (those within 1e-7) and the equalities; the move is kept only when it reduces
    the largest violation of all rows and stays below 1e-6 (relative).
    """
    if V.shape[0] == 0 or A.shape[0] == 0:
        return V
    na = np.linalg.norm(A, axis=1)
    na = np.where(na > 0, na, 1.0)
    An, bn = A / na[:, None], b / na
    ne = np.linalg.norm(Ae, axis=1) if Ae.shape[0] else np.zeros(0)
    En, en = (Ae / ne[:, None], be / ne) if Ae.shape[0] else (Ae, be)
    R = V @ An.T - bn
    out = V.copy()
    for k in np.flatnonzero(np.max(R, axis=1) > POLISH_TRIGGER_REL * (1.0 + np.abs(bn).max())):
        v = V[k]
        act = np.abs(R[k]) <= POLISH_ACTIVE_REL * (1.0 + np.abs(v).max())
        M = np.vstack([An[act], En])
        rhs = np.concatenate([bn[act] - An[act] @ v, en - En @ v])
        if M.shape[0] < V.shape[1]:
            continue
        dv = np.linalg.lstsq(M, rhs, rcond=None)[0]
        w = v + dv
        small = np.linalg.norm(dv) <= 1e-6 * (1.0 + np.abs(v).max())
        if small and np.max(An @ w - bn) < np.max(R[k]):
            out[k] = w
    return out


def _rows_hold(V, A, b, inequality: bool, feas: float) -> bool:
    """``a_i v <= b_i`` (or ``= b_i``) for all points, within ``feas * (1 + |b_i|)`` (unit rows)."""
    if A.shape[0] == 0:
        return True
    na = np.linalg.norm(A, axis=1)
    live = na > 0
    r = (V @ A[live].T - b[live]) / na[live]
    bound = feas * (1.0 + np.abs(b[live]) / na[live])
    return bool(np.all((r if inequality else np.abs(r)) <= bound))


def h_to_v(A, b, Ae, be, verify: bool = True, interior=None):
    """Generators ``(V, R, L)`` of ``{x : A x <= b, Ae x = be}`` in float arithmetic.

    With ``verify`` (default), the vertex list of a bounded set is checked.  It is accepted when
    Qhull's halfspace intersection (up to :data:`QHULL_MAX_DIM` dimensions, full-dimensional sets)
    lists the same points, or else when :func:`vertices_complete` holds.  When cddlib's float run
    has lost vertices or failed, Qhull's list is taken if it passes :func:`vertices_complete`
    itself, and cddlib's exact rational run is the last resort.  Unbounded sets: the rays and
    lines are checked (:func:`_recession_directions_valid`), with the same exact fallback.
    ``interior``: the Chebyshev ball ``(centre, radius)`` of the rows when the caller has it (a
    canonical form carries one), so that the Qhull run needs no LP of its own.
    """
    n = A.shape[1]
    if A.shape[0] == 0 and Ae.shape[0] == 0:  # the whole space: cddlib returns no generator at all
        return np.zeros((1, n)), np.zeros((0, n)), np.eye(n)
    try:
        poly = cdd.polyhedron_from_matrix(_h_matrix(A, b, Ae, be))
        gen = cdd.copy_generators(poly)
    except RuntimeError as exc:  # cddlib's floating-point run failed: Qhull, else exact arithmetic
        # ("numerical inconsistency" on the degenerate lifted sets of pre_set: the exact run
        # took 0.7 s each, 3.6 of the 3.8 s of a 3-state maximal control invariant set)
        Vq = _qhull_h_to_v(A, b, Ae, be, interior)
        if Vq is not None:
            if vertices_complete(Vq, A, b, Ae, be):
                z = np.zeros((0, n))
                return Vq, z, z
        try:
            Vx, Rx, Lx = exact_h_to_v(A, b, Ae if Ae.shape[0] else None, be if Ae.shape[0] else None)
        except RuntimeError as exc2:
            raise SolverError(f"cddlib failed to enumerate vertices ({exc}; exact: {exc2})") from exc2
        z = np.zeros((0, n))
        return (np.array(Vx, dtype=float).reshape(-1, n), np.array(Rx, dtype=float).reshape(-1, n) if Rx else z,
                np.array(Lx, dtype=float).reshape(-1, n) if Lx else z)
    V, R, L = _split_generators(gen, n)
    if V.shape[0] == 0 and (R.shape[0] or L.shape[0]) and not np.any(b) and not np.any(be):
        # a homogeneous system is a cone: cddlib lists only its rays and lines and
        # leaves the apex (the origin) implicit; P = conv(V) + ... needs it explicitly
        V = np.zeros((1, n))
    V = _polish_vertices(V, A, b, Ae, be)
    bounded = not R.shape[0] and not L.shape[0]
    if verify and bounded and V.shape[0] and not Ae.shape[0] and vertex_list_closed(V, A, b):
        # a simple polytope whose edge graph closes on cddlib's list: proved complete
        # (edgewalk.py), no second enumeration needed
        return V, R, L
    if verify and bounded and V.shape[0]:
        # Is anything missing?  Qhull's halfspace intersection, an independent code, answers in
        # milliseconds; when it lists the same points, the two agree and that settles it.  The
        # full check (facets of conv(V) against the rows) triangulates conv(V), which takes
        # seconds in 6-D (3592 vertices: 356 000 simplices, 3.9 s).
        Vq = _qhull_h_to_v(A, b, Ae, be, interior)
        if Vq is not None:
            if _same_points(V, Vq) and _rows_hold(V, A, b, True, VERTEX_FEAS_REL):
                # the same points from two codes: the more accurate list (cddlib's float vertices
                # of nearly degenerate vertices can be 1e-9 off, Qhull's polished ones 1e-14)
                return (Vq if _vertex_residual(Vq, A, b) < _vertex_residual(V, A, b) else V), R, L
            # cddlib's float run lost vertices (it does between nearly parallel rows) or listed
            # spurious boundary points next to a nearly degenerate vertex (both pass a check that
            # conv(V) = P); Qhull's list is taken when it passes the full check itself:
            # milliseconds where the exact run takes seconds or minutes (a 4-D zonotope with 1120
            # facets: 0.09 s against >35 s)
            # The longer list is checked first: when Qhull's is longer, cddlib has usually lost
            # vertices (P ⊖ Q in 5-D: 527 against 597 points), and the check of its list would
            # only fail (0.7 s in that case)
            first_cdd = V.shape[0] >= Vq.shape[0]
            for W in ((V, Vq) if first_cdd else (Vq, V)):
                if vertices_complete(W, A, b, Ae, be):
                    # cddlib's (more accurate) points with spurious ones out, or Qhull's list
                    return (extreme_points(W) if W is V else W), R, L
        elif vertices_complete(V, A, b, Ae, be):
            return V, R, L
    if verify and (bounded and V.shape[0] or not bounded and not _recession_directions_valid(A, Ae, R, L)):
        if not bounded:
            # cddlib's float run can report spurious rays (and lose the vertices) on a bounded set
            # with highly degenerate vertices; Qhull's halfspace intersection exists only for a
            # bounded set, and passing the full check it settles the question
            Vq = _qhull_h_to_v(A, b, Ae, be, interior)
            if Vq is not None and vertices_complete(Vq, A, b, Ae, be):
                z = np.zeros((0, n))
                return Vq, z, z
        Vx, Rx, Lx = exact_h_to_v(A, b, Ae, be)
        z = np.zeros((0, n))
        V = np.array(Vx, dtype=float).reshape(-1, n)
        R = np.array(Rx, dtype=float).reshape(-1, n) if Rx else z
        L = np.array(Lx, dtype=float).reshape(-1, n) if Lx else z
        if V.shape[0] == 0 and (R.shape[0] or L.shape[0]) and not np.any(b) and not np.any(be):
            V = np.zeros((1, n))  # the apex of a cone, as above
    return V, R, L


def _vertex_residual(V, A, b) -> float:
    """How far the points ``V`` are from being vertices of ``{A x <= b}`` (``d`` columns): the
    largest, over the points, ``d``-th smallest distance to a row's hyperplane."""
    d = V.shape[1]
    na = np.linalg.norm(A, axis=1)
    live = na > 0
    if V.shape[0] == 0 or np.count_nonzero(live) < d:
        return np.inf
    R = np.abs(V @ A[live].T - b[live]) / na[live]
    return float(np.partition(R, d - 1, axis=1)[:, d - 1].max())


def _same_points(V, W, rel: float = SAME_POINTS_REL) -> bool:
    """Whether the point sets ``V`` and ``W`` (rows) agree: every point of each within
    ``rel * (1 + max|V|)`` of a point of the other."""
    from scipy.spatial import cKDTree

    if V.shape[0] == 0 or W.shape[0] == 0:
        return V.shape[0] == W.shape[0]
    r = rel * (1.0 + float(np.abs(V).max(initial=0.0)))
    d1, _ = cKDTree(W).query(V, distance_upper_bound=2 * r)
    d2, _ = cKDTree(V).query(W, distance_upper_bound=2 * r)
    return bool(np.all(d1 <= r) and np.all(d2 <= r))


def _qhull_h_to_v(A, b, Ae, be, interior=None):
    """Polished vertices of the bounded, full-dimensional ``{x : A x <= b}`` (``Ae`` empty, 2 to
    :data:`QHULL_MAX_DIM` dimensions) by Qhull's halfspace intersection from the Chebyshev
    centre, with repeated copies merged; ``None`` outside that scope, when the set is not
    full-dimensional, or when Qhull fails."""
    n = A.shape[1]
    if Ae.shape[0] or not 2 <= n <= QHULL_MAX_DIM:
        return None
    nm = np.linalg.norm(A, axis=1)
    ok = nm > 0
    if np.any(b[~ok] < 0):
        return None
    An, bn = A[ok] / nm[ok, None], b[ok] / nm[ok]
    if interior is not None and ok.all() and np.abs(nm - 1.0).max() <= 1e-12:
        y0, r = interior  # the caller's ball of these (unit) rows
    else:
        y0, r = chebyshev_ball(An, bn)
    if y0 is None or not r > HALFSPACE_INTERIOR_REL * (1.0 + float(np.abs(bn).max(initial=0.0))):
        return None
    V = _qhull_vertices(An, bn, y0)
    if V is None or V.shape[0] == 0:
        return None
    # a vertex lies on at least d rows; Qhull "vertices" on fewer are rounding artefacts
    on = np.abs(V @ An.T - bn) <= HALFSPACE_INTERIOR_REL * (1.0 + np.abs(bn))
    if on.sum(axis=1).min() < n:
        return None
    return _polish_vertices(V, A, b, Ae, be)


def _recession_directions_valid(A, Ae, R, L, eps: float = RAY_VALID_TOL) -> bool:
    """Whether cddlib's rays ``R`` and lines ``L`` are recession directions (up to rounding) of
    ``{A x <= b, Ae x = be}``.

    A genuine ray satisfies ``a_i r <= 0`` for every (unit) row up to rounding; cddlib's
    floating-point tolerance (about 1e-7) also reports "rays" along thin slivers of a bounded
    set (a triangle 2 long and 2e-7 wide became unbounded), which violate some rows by more.
    """
    def unit(M):
        nm = np.linalg.norm(M, axis=1)
        return M[nm > 0] / nm[nm > 0, None]

    An, En, Ru, Lu = unit(A), unit(Ae), unit(R), unit(L)
    if Ru.shape[0]:
        if An.shape[0] and np.max(Ru @ An.T) > eps:
            return False
        if En.shape[0] and np.max(np.abs(Ru @ En.T)) > eps:
            return False
    if Lu.shape[0]:
        M = np.vstack([An, En])
        if M.shape[0] and np.max(np.abs(Lu @ M.T)) > eps:
            return False
    return True


def v_to_h(V, R=None, L=None):
    """Irredundant H-representation ``(A, b, Ae, be)`` of ``conv(V) + cone(R) + span(L)``."""
    return v_to_h_proved(V, R, L)[0]


def v_to_h_proved(V, R=None, L=None):
    """:func:`v_to_h` and whether its rows are proved to be exactly the facets (:func:`qhull_facets`):
    ``((A, b, Ae, be), proved)``.  Rows from cddlib are not proved irredundant (its float run
    can keep or lose rows); the caller's redundancy removal settles them."""
    n = V.shape[1]
    R = np.zeros((0, n)) if R is None else R
    L = np.zeros((0, n)) if L is None else L
    V_all = V
    if R.shape[0] == 0 and L.shape[0] == 0 and V.shape[0] > n and 2 <= n <= QHULL_MAX_DIM:
        # hyperplanes through the given points, checked against all of them (qhull_facets): more
        # accurate than cddlib's float double description, which can return near-copies of a
        # facet that cut the hull by 1e-10 and leave clusters of spurious vertices behind
        H = qhull_facets(V)  # complete (irredundant when proved), or None
        if H is not None:
            return H[:4], H[4]
    if R.shape[0] == 0 and L.shape[0] == 0 and V.shape[0] > 4 * (n + 1) and n <= QHULL_MAX_DIM:
        # cddlib's double description slows down quickly with the number of points (a Minkowski
        # sum lists every pairwise vertex sum: 7000 points in 4-D, 1.5 s); Qhull drops the
        # interior ones in milliseconds.  The facets are still checked against every point below.
        V = extreme_points(V)
    arr = np.vstack(
        [
            np.hstack([np.ones((V.shape[0], 1)), V]),
            np.hstack([np.zeros((R.shape[0], 1)), R]),
            np.hstack([np.zeros((L.shape[0], 1)), L]),
        ]
    )
    nvr = V.shape[0] + R.shape[0]
    mat = cdd.matrix_from_array(
        arr, rep_type=cdd.RepType.GENERATOR, lin_set=range(nvr, nvr + L.shape[0])
    )
    try:
        poly = cdd.polyhedron_from_matrix(mat)
        ineq = cdd.copy_inequalities(poly)
    except RuntimeError as exc:
        if R.shape[0] == 0 and L.shape[0] == 0:
            # "numerical inconsistency" in cddlib's float run (seen on 4 points of a thin
            # quadrilateral): Qhull computes the facets of a bounded point set just as well
            return _qhull_hrep(V), False
        raise SolverError(f"cddlib failed to compute facets ({exc})") from exc
    H = np.asarray(ineq.array, dtype=float).reshape(-1, n + 1)
    lin = np.zeros(H.shape[0], dtype=bool)
    lin[sorted(ineq.lin_set)] = True
    # drop the trivial row 0 <= 1 that cddlib emits for some degenerate inputs
    keep = np.any(H[:, 1:] != 0, axis=1) | (H[:, 0] < 0)
    H, lin = H[keep], lin[keep]
    A, b = -H[~lin, 1:], H[~lin, 0]
    Ae, be = -H[lin, 1:], H[lin, 0]
    if R.shape[0] == 0 and L.shape[0] == 0 and not (
            vertices_complete(V, A, b, Ae, be, feas=FACET_FEAS_REL)
            and (V_all is V or (_rows_hold(V_all, A, b, True, FACET_FEAS_REL)
                                and _rows_hold(V_all, Ae, be, False, FACET_FEAS_REL)))):
        # cddlib's floating-point conversion lost facets (or misplaced some), or a point that
        # Qhull dropped lies outside them: use Qhull on all the points
        return _qhull_hrep(V_all), False
    return (A, b, Ae, be), False


def extreme_points(V):
    """Rows of ``V`` that are extreme points of ``conv(V)`` (duplicates removed).

    Qhull (in the affine hull of ``V``) decides up to dimension :data:`QHULL_MAX_DIM`: cddlib's
    floating-point redundancy removal works with its own, coarser tolerance (about 1e-7) and
    drops genuine extreme points, e.g. of points on a circle.  cddlib is used above that
    dimension and when Qhull fails.
    """
    if V.shape[0] <= 1:
        return V.copy()
    x0, Z, _ = _affine_frame(V)
    k = Z.shape[1]
    if k == V.shape[1]:
        Z = np.eye(k)  # as in qhull_facets, so that both read one hull (see _HULL_MEMO)
    Y = (V - x0) @ Z
    if k == 0:
        return V[:1].copy()
    if k == 1:
        return V[[int(np.argmin(Y[:, 0])), int(np.argmax(Y[:, 0]))]]
    if k <= QHULL_MAX_DIM:
        try:
            return V[np.sort(_convex_hull(Y, _runs_for(k)[0]).vertices)]
        except Exception:  # noqa: BLE001 - QhullError, ValueError: the facets decide, else cddlib
            pass
        H = qhull_facets(V)  # the other runs (the failure of the first is remembered)
        if H is not None:
            return V[_on_vertices(V, H[0], H[1], k)]
    arr = np.hstack([np.ones((V.shape[0], 1)), V])
    mat = cdd.matrix_from_array(arr, rep_type=cdd.RepType.GENERATOR)
    try:
        cdd.matrix_redundancy_remove(mat)
    except RuntimeError as exc:
        raise SolverError(f"cddlib failed to remove redundant points ({exc})") from exc
    out = np.asarray(mat.array, dtype=float).reshape(-1, V.shape[1] + 1)
    return out[:, 1:] / out[:, :1]


def implicit_equalities(A, b):
    """Indices of rows of ``A x <= b`` that hold with equality on the whole set (cddlib LPs)."""
    mat = cdd.matrix_from_array(np.hstack([b[:, None], -A]), rep_type=cdd.RepType.INEQUALITY)
    return sorted(cdd.implicit_linearity_rows(mat))


def _to_fraction_rows(arr):
    return [[Fraction(float(v)) if not isinstance(v, Fraction) else v for v in row] for row in arr]


def exact_h_to_v(A, b, Ae=None, be=None):
    """Exact generators of ``{x : A x <= b, Ae x = be}``.

    Entries may be floats (converted exactly with ``Fraction(float)``) or
    ``Fraction``s.  Returns lists of tuples of ``Fraction``: ``(V, R, L)``.
    """
    n = len(A[0]) if len(A) else len(Ae[0])
    rows = [[bi] + [-aij for aij in ai] for ai, bi in zip(A, b)]
    m = len(rows)
    if Ae is not None:
        rows += [[bi] + [-aij for aij in ai] for ai, bi in zip(Ae, be)]
    nlin = len(rows) - m
    mat = cdd.gmp.matrix_from_array(
        _to_fraction_rows(rows), rep_type=cdd.RepType.INEQUALITY, lin_set=range(m, m + nlin)
    )
    poly = cdd.gmp.polyhedron_from_matrix(mat)
    gen = cdd.gmp.copy_generators(poly)
    V, R, L = [], [], []
    for i, row in enumerate(gen.array):
        if i in gen.lin_set:
            L.append(tuple(row[1:]))
        elif row[0] == 0:
            R.append(tuple(row[1:]))
        else:
            V.append(tuple(x / row[0] for x in row[1:]))
    del n
    return V, R, L
