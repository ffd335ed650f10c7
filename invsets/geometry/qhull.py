"""Everything that calls Qhull (through ``scipy.spatial``): hulls of point sets, facets of a
hull with proofs, vertices of a bounded H-polytope by halfspace intersection.

The routes that choose between Qhull and cddlib (``h_to_v``, ``v_to_h``, ``extreme_points``)
live in :mod:`invsets.geometry.cddwrap`; this module holds the Qhull side only and imports no
other module of the kernel except the errors (and the named thresholds of invsets.tolerance).
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError
from ..tolerance import (
    ACTIVE_RANK_EIG,
    AFFINE_RANK_REL,
    FACET_PLANE_REL,
    HALFSPACE_MERGE_REL,
    HULL_FEAS_REL,
    NORMAL_NOISE,
    QHULL_PREMERGE_REL,
    REFIT_WIDTHS,
)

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
    k = int(np.sum(s > AFFINE_RANK_REL * max(1.0, float(np.abs(V).max()))))
    return x0, Vt[:k].T, Vt[k:]


# Qhull's runs, tried in this order on a point set until one succeeds.  Qhull's default merging
# (5-D and up: exact pre-merges 'Qx') stops with a topology error ("wide merge ... due to
# dupridge") on point sets with many nearly coincident or coplanar points, e.g. the pairwise
# vertex sums of a Minkowski sum with a small summand (seeds 0-19 of the 5-D case of
# tests/geometry/test_highdim_robust.py: 4 failures, seeds 5, 9, 15, 17); pre-merging facets whose centrums lie within 1e-13
# (relative) of each other instead of the exact pre-merges succeeded on all 20, at the same
# cost (~1 s for 3500 points); joggling the input by about 1e-11 (relative, 'QJ') always
# succeeds but makes every facet simplicial (60 000 facets instead of 1500) and is the last
# resort.  Every run's hyperplanes are recomputed from the original points and checked
# against all of them (qhull_facets), so no run's merging can pass a wrong facet.
QHULL_RUNS = ("default", "premerge", "joggle")


def _runs_for(k):
    """The order of the runs for a hull of dimension ``k``: from 5-D on the pre-merging run first
    (the default one failed on 4 of 20 seeded 5-D sums, after 0.2-0.7 s each; the pre-merging
    one on none; in 4-D neither failed on 20 seeds, and the default run is kept first)."""
    return ("premerge", "default", "joggle") if k >= 5 else QHULL_RUNS


def _qhull_options(run, scale):
    if run == "default":
        return None
    if run == "premerge":
        return f"C-{QHULL_PREMERGE_REL * scale:.3g}"
    if run == "joggle":
        return "QJ"
    raise ValueError(f"unknown Qhull run {run!r}")


def _convex_hull(Y, run="default"):
    """scipy's ``ConvexHull`` of the rows of ``Y`` (a copy) with the options of ``run`` (one of
    :data:`QHULL_RUNS`; ``True`` / ``False`` mean ``"joggle"`` / ``"default"``).

    After a merged or joggled run the caller must recompute each facet's hyperplane from the
    original points (:func:`qhull_facets` does).  The copy matters: with options given, scipy
    (1.17) lets Qhull rescale the last coordinate of the array it is handed in place ('Qbb')
    and returns equations of the rescaled points.  A run that failed on the same points is
    remembered too and fails again at once (a failing 5-D run costs up to 0.7 s).
    """
    from scipy.spatial import ConvexHull, QhullError

    run = {True: "joggle", False: "default"}.get(run, run)
    Y = np.array(Y, dtype=float, copy=True)
    key = (Y.shape, Y.tobytes(), run)
    hit = _HULL_MEMO.get(key)
    if isinstance(hit, str):
        raise QhullError(hit)
    if hit is not None:
        return hit
    opts = _qhull_options(run, 1.0 + float(np.abs(Y).max(initial=0.0)))
    try:
        hull = ConvexHull(Y, qhull_options=opts) if opts else ConvexHull(Y)
    except QhullError as exc:
        _remember(key, str(exc))
        raise
    _remember(key, hull)
    return hull


def _remember(key, value):
    if len(_HULL_MEMO) >= _HULL_MEMO_SIZE:
        _HULL_MEMO.pop(next(iter(_HULL_MEMO)))
    _HULL_MEMO[key] = value


# The last few hulls (or Qhull's message when the run failed), keyed by the points' bytes and
# the run: a V-polytope asked for its vertices (extreme_points) and for its facets
# (qhull_facets) builds the same hull of the same points in its affine frame once, not twice.
_HULL_MEMO: dict = {}
_HULL_MEMO_SIZE = 8

# The last few results of qhull_facets, keyed by the points' bytes (the facets of a sum's
# points serve both its H-representation and, after a failed default run, its vertices).
_FACETS_MEMO: dict = {}
_FACETS_MEMO_SIZE = 4


def qhull_facets(V, runs=None):
    """Facets of the bounded ``conv(V)`` from Qhull's triangulated hull: complete, irredundant when proved.

    Returns ``(A, b, Ae, be, proved)`` (inequality rows within the affine hull, each scaled to a
    largest entry of 1; orthonormal equalities; ``proved``: every row shown to be a facet, see
    :func:`_refit_thin_facets`) or
    ``None`` when every Qhull run (:data:`QHULL_RUNS`, in the order of :func:`_runs_for`, or those
    in ``runs``) fails or leaves the boundary open.  The last few results are remembered (keyed by the points).
    Each facet's hyperplane is recomputed from the *original* points (not taken from Qhull's
    merged or joggled equations, see :func:`_facet_planes`), and then checked against the points:
    every point satisfies every row (to 1e-9 relative), so ``conv(V) ⊆ P``; every row passes
    through ``k`` affinely independent points (``k`` = dimension of the hull; a spread of
    positive (k-1)-volume), so it is a facet, not a redundant row (rows of thin simplices: see
    :func:`_refit_thin_facets`); and every simplex has a neighbour across each
    of its ridges, so the triangulated boundary is closed, and each of its simplices of positive
    volume lies on a row: no
    facet is missing (``P ⊆ conv(V)``).  This avoids cddlib's double description
    for large point sets (1627 points in 5-D: 25 s, and its float run then lost facets).
    """
    V = np.asarray(V, dtype=float)
    key = (V.shape, V.tobytes(), None if runs is None else tuple(runs))
    if key in _FACETS_MEMO:
        hit = _FACETS_MEMO[key]
        return None if hit is None else tuple(x.copy() if isinstance(x, np.ndarray) else x for x in hit)
    out = _qhull_facets(V, runs)
    if len(_FACETS_MEMO) >= _FACETS_MEMO_SIZE:
        _FACETS_MEMO.pop(next(iter(_FACETS_MEMO)))
    _FACETS_MEMO[key] = out
    return None if out is None else tuple(x.copy() if isinstance(x, np.ndarray) else x for x in out)


def _qhull_facets(V, runs):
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
    for run in _runs_for(k) if runs is None else runs:
        try:
            hull = _convex_hull(Y, run)
        except (QhullError, ValueError):
            continue
        if np.any(hull.neighbors < 0):
            continue
        planes = _facet_planes(Y, hull.simplices, hull.equations, k, scale)
        if planes is None:
            continue
        G, members = planes
        G[np.abs(G) <= NORMAL_NOISE] = 0.0  # rounding noise of the SVD (e.g. -1e-16 for an axis normal)
        G /= np.linalg.norm(G, axis=1)[:, None]
        g = _members_max(Y, G, members)
        flip = G @ centre > g  # orient every normal away from the interior
        G[flip] = -G[flip]
        g[flip] = _members_max(Y, G[flip], [members[i] for i in np.flatnonzero(flip)])
        _, first = np.unique(np.round(np.hstack([G, g[:, None]]), 10), axis=0, return_index=True)
        first = np.sort(first)
        G, g, members = G[first], g[first], [members[i] for i in first]
        G1, g1, proved = _refit_thin_facets(Y, G, g, members, k, scale)
        refit = np.any(G1 != G, axis=1) | (g1 != g)
        A = G1 @ Z.T
        # rows scaled to a largest entry of 1 (cddlib's habit): a facet x + y <= 2 is stored as
        # such, so that slices and preimages of simple sets come out exact
        sc = np.abs(A).max(axis=1)
        A = A / sc[:, None]
        # offsets from the row's own points in the original coordinates (exact where the data
        # allow; not the farthest of all points, which would move nearly parallel facets apart
        # and shift their common vertices by far more); refitted rows keep their moved-out offset
        b = _members_max(V, A, members)
        b[refit] = (g1[refit] + (G1[refit] @ Z.T) @ x0) / sc[refit]
        return A, b, N, N @ x0, proved
    return None


def _members_max(X, G, members):
    """``max over j in members[i] of G[i] @ X[j]``, for every row ``i``."""
    if G.shape[0] == 0:
        return np.zeros(0)
    lens = np.array([m.size for m in members])
    vals = np.einsum("fj,fj->f", X[np.concatenate(members)], np.repeat(G, lens, axis=0))
    return np.maximum.reduceat(vals, np.r_[0, np.cumsum(lens)[:-1]])


def _facet_planes(Y, simplices, equations, k, scale):
    """Hyperplanes of the boundary simplices of a hull of the points ``Y`` (rows, ``k`` columns),
    recomputed from the points: ``(G, members)``, unit normals ``G`` (not yet oriented) and for
    each row the indices of the points it was fitted to; ``None`` when no simplex spans a
    hyperplane.

    A facet of a degenerate hull comes triangulated into many simplices (a 5-D Minkowski sum of
    1460 facets: 60 000 simplices), most of them thin.  The simplices are grouped by Qhull's own
    hyperplane (the pieces of a merged facet share one; a joggled run gives each piece its own,
    equal to 8 decimals), and each group's plane is the least-squares fit of all its points,
    accepted when they lie within 1e-10 (relative) of it and span ``k - 1`` dimensions: one small
    SVD per facet instead of one per simplex (60 000: about 1 s), and a plane determined by the
    whole facet rather than by a thin simplex.  The simplices of a group that fails this (Qhull
    merged nearly coplanar facets, or a joggled sliver bridges two) each give their own plane,
    the one through their ``k`` points, when they are not thin (a (k-1)-volume ~0 proves
    nothing)."""
    key = np.round(np.hstack([equations[:, :k], equations[:, k:] / scale]), 8) + 0.0  # -0.0 as 0.0
    # one 64-bit hash per rounded row (sorting the rows themselves, np.unique(axis=0), took 0.3 s
    # for 65 000); a collision would only put two planes in one group, which then fails the fit
    h = np.zeros(key.shape[0], dtype=np.int64)
    for col in np.ascontiguousarray(key).view(np.int64).T:
        h = h * np.int64(1000003) + col  # wraps around: a hash
    _, lab = np.unique(h, return_inverse=True)
    lab = lab.ravel()
    npt = Y.shape[0]
    code = np.unique(np.repeat(lab, k).astype(np.int64) * npt + simplices.ravel())
    glab, gpt = code // npt, code % npt
    starts = np.flatnonzero(np.r_[True, glab[1:] != glab[:-1]])
    sizes = np.diff(np.r_[starts, glab.size])
    ngroups = starts.size
    G = np.zeros((ngroups, k))
    fitted = np.zeros(ngroups, dtype=bool)
    # the least-squares planes, batched over the groups of equal size
    for m in np.unique(sizes[sizes > k]):
        sel = np.flatnonzero(sizes == m)
        Yc = Y[gpt[starts[sel][:, None] + np.arange(m)]]  # (groups, m, k)
        Yc = Yc - Yc.mean(axis=1, keepdims=True)
        _, sv, Vt = np.linalg.svd(Yc, full_matrices=False)
        a = Vt[:, k - 1, :]
        dev = np.abs(np.einsum("gmj,gj->gm", Yc, a)).max(axis=1)
        good = (sv[:, k - 2] > FACET_PLANE_REL * scale) & (dev <= FACET_PLANE_REL * scale)
        G[sel[good]] = a[good]
        fitted[sel[good]] = True
    members = [gpt[starts[i]:starts[i] + sizes[i]] for i in np.flatnonzero(fitted)]
    G = list(G[fitted])
    loose = glab[starts[~fitted]]
    if loose.size:
        which = np.flatnonzero(np.isin(lab, loose))
        P = Y[simplices[which]]  # (simplices, k, k)
        # the hyperplane through a simplex: the right singular vector of its edge matrix that
        # belongs to the zero singular value
        _, sv, Vt = np.linalg.svd(P[:, 1:, :] - P[:, :1, :], full_matrices=True)
        solid = sv[:, -1] > FACET_PLANE_REL * scale
        G.extend(Vt[solid, -1, :])
        members.extend(simplices[which[solid]])
    if not G:
        return None
    return np.array(G), members


def _refit_thin_facets(Y, G, g, members, k, scale):
    """Rows that some point violates by more than 1e-9 relative come from thin simplices (the
    points ``Y[members[i]]`` the row was fitted to), whose hyperplane is ill-determined by those
    ``k`` points alone (an error of
    about ``1e-16 / width``).  Each is refitted by least squares to the points within ``w`` of it,
    for ``w`` = 1e-6, 1e-7, 1e-8 (relative), and moved out to the farthest point; the refit is
    accepted when the plane still holds the simplex's own points and passes through ``k``
    affinely independent points (then it is that facet).  A row for which no ``w`` works (its
    simplex spans nearly coincident points, or bridges two nearly coplanar facets) is kept,
    moved out to the farthest point: a valid supporting hyperplane, within its violation of the
    facet, perhaps redundant.  Returns ``(G, g, proved)``: ``proved`` when every row is a facet
    (else the caller's redundancy removal decides); every point satisfies every row to 1e-9."""
    tol = HULL_FEAS_REL * scale
    top = np.empty(G.shape[0])
    for s in range(0, G.shape[0], 128):  # in blocks that stay in cache: 5x faster than at once
        top[s:s + 128] = (Y @ G[s:s + 128].T).max(axis=0)
    bad = np.flatnonzero(top - g > tol)
    G, g = G.copy(), g.copy()
    proved = True
    for i in bad:
        a0 = G[i].copy()
        for w in REFIT_WIDTHS:
            near = Y[np.abs(Y @ a0 - g[i]) <= w * scale]
            if near.shape[0] < k:
                continue
            _, _, Vt = np.linalg.svd(near - near.mean(axis=0), full_matrices=True)
            a = Vt[-1] if Vt[-1] @ a0 >= 0 else -Vt[-1]
            gi = float((Y @ a).max())
            if float(np.abs(Y[members[i]] @ a - gi).max()) > tol:
                continue  # landed on another facet
            on = Y[np.abs(Y @ a - gi) <= tol]
            spread = np.linalg.svd(on[1:] - on[0], compute_uv=False)[k - 2] if on.shape[0] >= k else 0.0
            if spread > FACET_PLANE_REL * scale:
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
        worst = float((Y @ eq[:, :k].T + eq[:, k]).max()) if eq.size else 0.0
        if worst > HULL_FEAS_REL * (1.0 + float(np.abs(Y).max())):
            raise SolverError(
                f"Qhull's facets of the convex hull of {V.shape[0]} points in {V.shape[1]}-D leave "
                "points outside; the points are nearly degenerate at double precision")
        G, g = eq[:, :k], -eq[:, k]
    A = G @ Z.T
    return A, g + A @ x0, N, N @ x0


def _on_vertices(V, A, b, k):
    """Indices of the points of ``V`` (inside ``{A x <= b}``, spanning a ``k``-dimensional hull)
    that are vertices: the rows active at the point (to 1e-9 relative, rows scaled to unit norm)
    have rank ``k`` (their Gram matrix's ``k``-th eigenvalue above 1e-12, i.e. a ``k``-th
    singular value above 1e-6).  Repeated points are kept once."""
    nr = np.linalg.norm(A, axis=1)
    A, b = A / nr[:, None], b / nr
    scale = 1.0 + float(np.abs(V).max())
    act = np.abs(V @ A.T - b) <= HULL_FEAS_REL * scale
    cand = np.flatnonzero(act.sum(axis=1) >= k)
    keep = np.zeros(0, dtype=int)
    if cand.size:
        n = A.shape[1]
        # sum of a_i a_i^T over the active rows of each candidate, as one matrix product
        gram = (act[cand].astype(float) @ (A[:, :, None] * A[:, None, :]).reshape(-1, n * n))
        ev = np.linalg.eigvalsh(gram.reshape(-1, n, n))  # ascending
        keep = cand[ev[:, n - k] > ACTIVE_RANK_EIG]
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
    return _unique_points(P, HALFSPACE_MERGE_REL)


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
