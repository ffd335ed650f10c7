"""Everything that calls Qhull (through ``scipy.spatial``): hulls of point sets, facets of a
hull with proofs, vertices of a bounded H-polytope by halfspace intersection.

The routes that choose between Qhull and cddlib (``h_to_v``, ``v_to_h``, ``extreme_points``)
live in :mod:`invsets.geometry.cddwrap`; this module holds the Qhull side only and imports no
other module of the kernel except the errors.
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError

__all__ = ["qhull_facets", "QHULL_MAX_DIM"]


QHULL_MAX_DIM = 6  # Qhull cross-checks and replaces cddlib's float results up to this dimension


def _affine_frame(V):
    """``(x0, Z, N)``: a point of the affine hull of the rows of ``V``, an orthonormal basis ``Z``
    (columns) of its directions and an orthonormal basis ``N`` (rows) of its normal space.

    The rank threshold is the one of :attr:`Polytope.dim` (``1e-9 * max(1, max|V|)``).
    """
    x0 = V.mean(axis=0)
    X = V - x0
    if X.shape[0] > X.shape[1]:
        # same singular values and right vectors as X, without the (points x points) left factor
        # that full_matrices=True builds (7000 points: 5 s instead of milliseconds)
        X = np.linalg.qr(X, mode="r")
    _, s, Vt = np.linalg.svd(X, full_matrices=True)
    k = int(np.sum(s > 1e-9 * max(1.0, float(np.abs(V).max()))))
    return x0, Vt[:k].T, Vt[k:]


def _convex_hull(Y, joggle: bool = False):
    """scipy's ``ConvexHull`` of the rows of ``Y`` (a copy), with Qhull's joggle (``QJ``) when asked.

    Qhull's default merging fails with a topology error ("wide merge ... due to dupridge") on
    point sets with many nearly coincident points, e.g. the pairwise vertex sums of a Minkowski
    sum with a small summand in 5-D; joggling the input by about 1e-11 (relative) makes every
    facet simplicial and the run succeeds.  The caller must then recompute each facet's
    hyperplane from the original points (:func:`qhull_facets` does).  The copy matters: with
    options given, scipy (1.17) lets Qhull rescale the last coordinate of the array it is handed
    in place ('Qbb') and returns equations of the rescaled points.
    """
    from scipy.spatial import ConvexHull

    Y = np.array(Y, dtype=float, copy=True)
    key = (Y.shape, Y.tobytes(), bool(joggle))
    hit = _HULL_MEMO.get(key)
    if hit is not None:
        return hit
    hull = ConvexHull(Y, qhull_options="QJ") if joggle else ConvexHull(Y)
    if len(_HULL_MEMO) >= _HULL_MEMO_SIZE:
        _HULL_MEMO.pop(next(iter(_HULL_MEMO)))
    _HULL_MEMO[key] = hull
    return hull


# The last few hulls, keyed by the points' bytes: a V-polytope asked for its vertices
# (extreme_points) and for its facets (qhull_facets) builds the same hull of the same points in
# its affine frame once, not twice.  Qhull failures are not remembered.
_HULL_MEMO: dict = {}


_HULL_MEMO_SIZE = 4

def qhull_facets(V, joggles=(False, True)):
    """Facets of the bounded ``conv(V)`` from Qhull's triangulated hull: complete, irredundant when proved.

    Returns ``(A, b, Ae, be, proved)`` (inequality rows within the affine hull, each scaled to a
    largest entry of 1; orthonormal equalities; ``proved``: every row shown to be a facet, see
    :func:`_refit_thin_facets`) or
    ``None`` when Qhull fails with and without joggle or the boundary is not closed.  ``joggles``
    lists the runs to try (a caller whose own default run failed asks for the joggled one only).
    Each facet's hyperplane is recomputed from the *original* points of one boundary simplex
    (not taken from Qhull's merged or joggled equations), and then checked against the points:
    every point satisfies every row (to 1e-9 relative), so ``conv(V) ⊆ P``; every row passes
    through the ``k`` points of a simplex of positive (k-1)-volume (``k`` = dimension of the
    hull), so it is a facet, not a redundant row (rows of thin simplices: see
    :func:`_refit_thin_facets`); and every simplex has a neighbour across each
    of its ridges, so the triangulated boundary is closed and the simplices of positive volume
    cover it: no facet is missing (``P ⊆ conv(V)``).  This avoids cddlib's double description
    for large point sets (1627 points in 5-D: 25 s, and its float run then lost facets).
    """
    from scipy.spatial import QhullError

    x0, Z, N = _affine_frame(V)
    k = Z.shape[1]
    if k < 2 or k > QHULL_MAX_DIM:
        return None
    if k == V.shape[1]:
        Z = np.eye(k)  # full-dimensional: no rotation, whose rounding would blur axis normals
    Y = (V - x0) @ Z
    scale = 1.0 + float(np.abs(Y).max())
    centre = Y.mean(axis=0)
    for joggle in joggles:
        try:
            hull = _convex_hull(Y, joggle)
        except (QhullError, ValueError):
            continue
        if np.any(hull.neighbors < 0):
            continue
        P = Y[hull.simplices]  # (simplices, k, k)
        # the hyperplane through a simplex: the right singular vector of its edge matrix that
        # belongs to the zero singular value; a simplex of (k-1)-volume ~0 proves nothing
        _, sv, Vt = np.linalg.svd(P[:, 1:, :] - P[:, :1, :], full_matrices=True)
        solid = sv[:, -1] > 1e-10 * scale
        if not np.any(solid):
            continue
        G = Vt[solid, -1, :]
        G[np.abs(G) <= 1e-14] = 0.0  # rounding noise of the SVD (e.g. -1e-16 for an axis normal)
        G /= np.linalg.norm(G, axis=1)[:, None]
        S, I = P[solid], hull.simplices[solid]
        g = np.einsum("fj,fj->f", G, S[:, 0, :])
        flip = G @ centre > g  # orient every normal away from the interior
        G[flip], g[flip] = -G[flip], -g[flip]
        _, first = np.unique(np.round(np.hstack([G, g[:, None]]), 10), axis=0, return_index=True)
        first = np.sort(first)
        G, g, S, I = G[first], g[first], S[first], I[first]
        G1, g1, proved = _refit_thin_facets(Y, G, g, S, k, scale)
        refit = np.any(G1 != G, axis=1) | (g1 != g)
        A = G1 @ Z.T
        # rows scaled to a largest entry of 1 (cddlib's habit): a facet x + y <= 2 is stored as
        # such, so that slices and preimages of simple sets come out exact
        sc = np.abs(A).max(axis=1)
        A = A / sc[:, None]
        # offsets from the row's own simplex in the original points (exact where the data allow;
        # not the farthest of all points, which would move nearly parallel facets apart and shift
        # their common vertices by far more); refitted rows keep their moved-out offset
        b = np.einsum("fkj,fj->fk", V[I], A).max(axis=1)
        b[refit] = (g1[refit] + (G1[refit] @ Z.T) @ x0) / sc[refit]
        return A, b, N, N @ x0, proved
    return None


def _refit_thin_facets(Y, G, g, S, k, scale):
    """Rows that some point violates by more than 1e-9 relative come from thin simplices (their
    points ``S[i]``), whose hyperplane is ill-determined by those ``k`` points alone (an error of
    about ``1e-16 / width``).  Each is refitted by least squares to the points within ``w`` of it,
    for ``w`` = 1e-6, 1e-7, 1e-8 (relative), and moved out to the farthest point; the refit is
    accepted when the plane still holds the simplex's own points and passes through ``k``
    affinely independent points (then it is that facet).  A row for which no ``w`` works (its
    simplex spans nearly coincident points, or bridges two nearly coplanar facets) is kept,
    moved out to the farthest point: a valid supporting hyperplane, within its violation of the
    facet, perhaps redundant.  Returns ``(G, g, proved)``: ``proved`` when every row is a facet
    (else the caller's redundancy removal decides); every point satisfies every row to 1e-9."""
    tol = 1e-9 * scale
    bad = np.flatnonzero((Y @ G.T - g).max(axis=0) > tol)
    G, g = G.copy(), g.copy()
    proved = True
    for i in bad:
        a0 = G[i].copy()
        for w in (1e-6, 1e-7, 1e-8):
            near = Y[np.abs(Y @ a0 - g[i]) <= w * scale]
            if near.shape[0] < k:
                continue
            _, _, Vt = np.linalg.svd(near - near.mean(axis=0), full_matrices=True)
            a = Vt[-1] if Vt[-1] @ a0 >= 0 else -Vt[-1]
            gi = float((Y @ a).max())
            if float(np.abs(S[i] @ a - gi).max()) > tol:
                continue  # landed on another facet
            on = Y[np.abs(Y @ a - gi) <= tol]
            if on.shape[0] >= k and np.linalg.svd(on[1:] - on[0], compute_uv=False)[k - 2] > 1e-10 * scale:
                G[i], g[i] = a, gi
                break
        else:
            g[i] = float((Y @ a0).max())
            proved = False
    return G, g, proved


def _qhull_hrep(V):
    """H-representation ``(A, b, Ae, be)`` of ``conv(V)`` from Qhull (within the affine hull)."""
    x0, Z, N = _affine_frame(V)
    k = Z.shape[1]
    Y = (V - x0) @ Z
    if k == 0:
        G, g = np.zeros((0, 0)), np.zeros(0)
    elif k == 1:
        G, g = np.array([[1.0], [-1.0]]), np.array([Y.max(), -Y.min()])
    else:
        try:
            eq = np.unique(_convex_hull(Y).equations, axis=0)  # rows n @ y + c <= 0, |n| = 1
        except Exception as exc:  # QhullError, ValueError
            raise SolverError(
                f"could not compute the facets of the convex hull of {V.shape[0]} points in "
                f"{V.shape[1]}-D: cddlib's floating-point double description lost facets and Qhull "
                "failed (also with wide merges allowed); the points are nearly degenerate at "
                "double precision.  Rescale the set, merge nearly coincident points, or give the "
                "set by inequalities") from exc
        # a non-simplicial facet comes as several simplices on one hyperplane (up to rounding)
        key = np.round(eq, 10)
        _, first = np.unique(key, axis=0, return_index=True)
        eq = eq[np.sort(first)]
        if eq.size and float((Y @ eq[:, :k].T + eq[:, k]).max()) > 1e-9 * (1.0 + float(np.abs(Y).max())):
            raise SolverError(
                f"Qhull's facets of the convex hull of {V.shape[0]} points in {V.shape[1]}-D leave "
                "points outside; the points are nearly degenerate at double precision")
        G, g = eq[:, :k], -eq[:, k]
    A = G @ Z.T
    return A, g + A @ x0, N, N @ x0


def _on_vertices(V, A, b, k):
    """Indices of the points of ``V`` (inside ``{A x <= b}``, spanning a ``k``-dimensional hull)
    that are vertices: the rows active at the point (to 1e-9 relative, rows scaled to unit norm)
    have rank ``k``.  Repeated points are kept once."""
    nr = np.linalg.norm(A, axis=1)
    A, b = A / nr[:, None], b / nr
    scale = 1.0 + float(np.abs(V).max())
    act = np.abs(V @ A.T - b) <= 1e-9 * scale
    keep = []
    for i in np.flatnonzero(act.sum(axis=1) >= k):
        s = np.linalg.svd(A[act[i]], compute_uv=False)
        if s.size >= k and s[k - 1] > 1e-6:
            keep.append(i)
    keep = np.array(keep, dtype=int)
    if keep.size > 1:
        _, first = np.unique(np.round(V[keep] / scale, 12), axis=0, return_index=True)
        keep = keep[np.sort(first)]
    return keep


def _qhull_vertices(Ar, br, y0):
    """Vertices of the bounded set ``{y : Ar y <= br}`` by Qhull's halfspace intersection from the
    interior point ``y0`` (much faster than cddlib's double description in 2-D and 3-D); ``None`` when
    Qhull fails or the set may be unbounded (then cddlib's route, which also finds rays, is used)."""
    from scipy.spatial import HalfspaceIntersection, QhullError

    try:
        # an unbounded set has dual points at infinity: scipy divides by zero offsets and warns;
        # the resulting infinite "vertices" are detected just below and sent to cddlib's route
        with np.errstate(divide="ignore", invalid="ignore"):
            hs = HalfspaceIntersection(np.hstack([Ar, -br[:, None]]), y0)
    except (QhullError, ValueError):
        return None
    P = hs.intersections
    if not np.all(np.isfinite(P)) or np.abs(P).max() > 1e8 * (1 + np.abs(y0).max()):
        return None  # a vertex "at infinity": the set is unbounded
    return _unique_points(P, 1e-10)


def _unique_points(P, rel):
    """The points of ``P`` (rows) with every cluster closer than ``rel`` merged into its first point.

    Distances are measured after scaling each coordinate by ``1 + max |P[:, k]|``, so that a set
    1e-3 wide and 1e6 long keeps its distinct vertices (a threshold on the largest coordinate
    merged them) while the repeated copies of one degenerate vertex, which differ by rounding
    only, are merged."""
    from scipy.spatial import cKDTree

    S = P / (1.0 + np.abs(P).max(axis=0))
    pairs = cKDTree(S).query_pairs(rel, output_type="ndarray")
    if pairs.size == 0:
        return P
    drop = np.zeros(P.shape[0], dtype=bool)
    for i, j in pairs:
        if not drop[i]:
            drop[j] = True
    return P[~drop]
