"""Minimal (irredundant) H-representations.

:func:`minimal_hrep` turns ``{x : A x <= b, Ae x = be}`` into its canonical
form: equalities as an orthonormal basis of the affine hull's normal space
(implicit equalities among the inequalities are detected), inequalities
restricted to the affine hull, scaled to unit norm and irredundant.

Algorithm (for the inequalities, after the affine hull is factored out):

0. *Fast path* (:func:`invsets.geometry.minrep.certified_minrep`): DAQP's
   ``minrep`` classifies all rows in one C call and the classification is
   certified in batch (witness rays for the kept rows, Farkas certificates from
   a vectorised dual simplex method for the removed ones); only when a
   certificate contradicts DAQP do the steps below (or, in dimension <= 3, the
   vertex route) decide.
1. *Pre-filter*: duplicate rows are merged and rows that are constant on the
   affine hull are dropped (or prove the set empty).
2. *Ray shooting* from the Chebyshev centre (one LP): for each of many
   directions, the row hit first by the ray is a facet -- certified without
   an LP.  All rays are evaluated in one vectorised numpy expression.
3. *Clarkson's method* for the remaining candidates, on a small local subset
   ``S`` of the known facets (those whose normals are closest to the
   candidate's): an LP maximising the candidate row over ``S`` either bounds it
   (the row is redundant) or returns a point beyond it; the ray from the centre
   to that point leaves the set through a facet, which joins ``S`` (and, if it
   is the candidate itself, proves it irredundant).  LPs stay small; a candidate
   whose first LP does not decide it gets a wider subset at once.
4. *Savings*: a centrally symmetric set (rows pairing as ``(a, b)``,
   ``(-a, b - 2 a . s)``, :func:`central_partners`) decides one row of each
   mirror pair; and before an LP, the optimal bases of earlier redundancy proofs
   for rows with nearby normals are tried as Farkas certificates (a ``d x d``
   product each), which settles most of the nearly parallel rows an
   invariant-set iteration leaves behind.

Each LP goes through :mod:`invsets.geometry.lp` (cddlib's simplex with a
HiGHS fallback).  References: K. L. Clarkson, "More output-sensitive geometric
algorithms", FOCS 1994; K. Fukuda, "Frequently asked questions in polyhedral
computation", 2004, sec. 2.21.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import SolverError
from ..tolerance import FLAT_FACTOR, PIVOT_TOL, RAY_TIE_REL, ROUNDING_REL, ScaleWarning, Tolerance
from .cddwrap import implicit_equalities
from .lp import max_linear, max_linear_dual, solve_lp
from .chebyshev import chebyshev_ball as _chebyshev
from .minrep import certified_minrep
from .qhull import _qhull_vertices, _unique_points  # noqa: F401 - _unique_points: polytope.py

__all__ = ["minimal_hrep", "MinimalHRep", "naive_redundant_rows", "affine_hull", "central_partners"]


@dataclass(frozen=True)
class MinimalHRep:
    """Canonical H-representation; ``empty`` is True when the set is empty."""

    A: np.ndarray
    b: np.ndarray
    Ae: np.ndarray
    be: np.ndarray
    empty: bool
    center: np.ndarray | None  # a relative-interior point (Chebyshev centre in the affine hull)
    radius: float  # Chebyshev radius in the affine hull (inf for sets with unbounded inradius)


def affine_hull(Ae, be, n, tol: Tolerance):
    """Orthonormal form of ``Ae x = be``.

    Returns ``(E, e, x0, Z, consistent)``: rows of ``E`` are an orthonormal basis
    of the row space of ``Ae``, ``e = E x0``, ``x0`` is the least-norm solution,
    ``Z`` an orthonormal basis of the null space, and ``consistent`` whether
    the system has a solution.
    """
    if Ae.shape[0] == 0:
        return np.zeros((0, n)), np.zeros(0), np.zeros(n), np.eye(n), True
    U, s, Vt = np.linalg.svd(Ae, full_matrices=True)
    smax = s.max(initial=0.0)
    r = int(np.sum(s > max(tol.atol, 1e-12) * max(1.0, smax)))
    E = Vt[:r]
    Z = Vt[r:].T
    x0 = Vt[:r].T @ ((U[:, :r].T @ be) / s[:r]) if r else np.zeros(n)
    resid = np.abs(Ae @ x0 - be)
    norms = np.linalg.norm(Ae, axis=1)
    consistent = bool(np.all(resid <= tol.bound(np.abs(be)) * np.maximum(norms, 1.0) * 10))
    return E, E @ x0, x0, Z, consistent


def _empty(n):
    # canonical empty set: the single infeasible row 0 x <= -1
    return MinimalHRep(np.zeros((1, n)), -np.ones(1), np.zeros((0, n)), np.zeros(0),
                       True, None, -np.inf)


def _first_hits(Ar, slack, D):
    """Index of the row hit first by each ray ``y0 + t d`` (-1 where undecided).

    A ray that leaves the set through the relative interior of a facet proves
    that facet's row irredundant.  Rays whose first hit is shared by several
    rows (through a lower-dimensional face, or nearly so) are discarded.
    Directions are processed in chunks so that the (rows x directions) work
    array stays below about 2**22 entries, whatever the number of rows.
    """
    out = np.empty(D.shape[1], dtype=int)
    step = max(1, (1 << 22) // max(1, Ar.shape[0]))
    for k in range(0, D.shape[1], step):
        AD = Ar @ D[:, k:k + step]
        with np.errstate(divide="ignore", invalid="ignore"):
            T = np.where(AD > PIVOT_TOL, slack[:, None] / AD, np.inf)
        idx = np.argmin(T, axis=0)
        t1 = T[idx, np.arange(T.shape[1])]
        ties = np.count_nonzero(T <= t1 * (1 + RAY_TIE_REL) + PIVOT_TOL, axis=0)
        ok = np.isfinite(t1) & (ties == 1)
        out[k:k + step] = np.where(ok, idx, -1)
    return out


def central_partners(Ar, br, atol: float = 1e-10):
    """Mirror rows of a centrally symmetric ``{y : Ar y <= br}`` (unit rows, no duplicates).

    The set is symmetric about ``s`` (``y`` in it iff ``2 s - y`` is) when its rows pair up as
    ``(a, b)`` and ``(-a, b - 2 a . s)``.  Returns ``(partner, s)`` with ``partner[i]`` the index of
    row ``i``'s mirror, or None when the rows do not pair up that way (to ``atol``, relative).
    Linear dynamics with symmetric constraints (boxes, norms) give such sets, and then a row is
    a facet exactly when its mirror is: redundancy removal decides one row of each pair.
    """
    m, d = Ar.shape
    if m < 2 or m % 2:
        return None
    p = np.argmin(Ar @ Ar.T, axis=1)  # unit rows: the most opposite normal
    idx = np.arange(m)
    if np.any(p == idx) or np.any(p[p] != idx) or np.abs(Ar + Ar[p]).max() > atol:
        return None
    # the centre: a_i . s = (b_i - b_p(i)) / 2 for every pair
    rhs = 0.5 * (br - br[p])
    if not rhs.any():  # symmetric about the origin (boxes, norms): s = 0, no solve
        return p, np.zeros(d)
    sol, *_ = np.linalg.lstsq(Ar, rhs, rcond=None)
    if np.abs(Ar @ sol - rhs).max() > atol * (1.0 + float(np.abs(br).max())):
        return None
    return p, sol


def _irredundant(Ar, br, y0, tol: Tolerance, rng, partner=None):
    """Indices of the irredundant rows of a full-dimensional ``{y : Ar y <= br}``.

    ``partner`` (from :func:`central_partners`) pairs the rows of a centrally symmetric set:
    each decision is then made for one row and copied to its mirror."""
    m, d = Ar.shape
    slack = br - Ar @ y0
    known = np.zeros(m, dtype=bool)
    alive = np.ones(m, dtype=bool)
    # ray shooting along each normal and along random directions
    D = np.hstack([Ar.T, rng.standard_normal((d, max(2 * m, 64)))])
    hits = _first_hits(Ar, slack, D)
    known[hits[hits >= 0]] = True
    if partner is not None:
        known[partner[known]] = True
    # Clarkson's local subsets: the first LP uses the k_local known facets whose normals are
    # closest to the candidate's; when that does not decide it, the subset grows at once to
    # k_wide of them (plus the facet the failed LP found).  When the first LP fails for most
    # candidates (sets with many facets in 8-9 dimensions), later candidates start from k_wide:
    # a larger LP is cheaper than several rounds (measured: benchmarks/results/invsets.md).
    k_local = min(4 * d + 2, m)
    k_wide = min(max(k_local, m // 2), m)
    first_tries = first_wins = 0
    # the optimal bases of earlier redundancy proofs: rows with nearby normals (successive rows of
    # one family in an invariant-set iteration) are often proved redundant by the same d facets,
    # and trying a cached basis is a d x d product instead of an LP.  The bases of the _CACHE rows
    # whose normals are closest to the candidate's are tried.
    cache: list = []
    anchors = np.zeros((0, d))
    for j in np.flatnonzero(~known):
        if known[j] or not alive[j]:  # decided with an earlier candidate (or its mirror)
            continue
        aj, bj = Ar[j], br[j]
        thr = tol.bound(bj)
        K = np.flatnonzero(known)
        # Clarkson's method on a growing *local* subset S of the known facets:
        # start from those whose normals are closest to a_j.
        k0 = k_wide if first_tries >= 8 and 2 * first_wins < first_tries else k_local
        S = list(K[np.argsort(-(Ar[K] @ aj))[:k0]])
        decided = False
        if cache and _cached_redundancy(Ar, br, j, bj + thr, cache, anchors):
            alive[j] = False
            if partner is not None:
                alive[partner[j]] = False
            continue
        for rnd in range(m + 1):
            Sj = S + [j]
            b_ub = br[Sj]
            b_ub[-1] += 1.0
            value, x, y = max_linear_dual(aj, Ar[Sj], b_ub)
            if x is None:
                break
            if rnd == 0 and k0 == k_local:
                first_tries += 1
            if value <= bj + thr:  # redundant already for S, hence for the set
                alive[j] = False
                if partner is not None:
                    alive[partner[j]] = False
                decided = True
                if y is not None and y[-1] == 0.0:
                    T = [Sj[i] for i in np.flatnonzero(y[:-1] > 0.0)]
                    if len(T) < d:  # degenerate vertex: complete the basis with other active rows
                        act = np.flatnonzero(np.abs(Ar[S] @ x - br[S]) <= 1e-9)
                        T += [S[i] for i in act if S[i] not in T][:d - len(T)]
                    if len(T) == d:
                        try:
                            cache.append((np.array(T), np.linalg.inv(Ar[T].T)))
                            anchors = np.vstack([anchors, aj])
                        except np.linalg.LinAlgError:
                            pass
                break
            # the optimum violates row j: the ray y0 -> x* leaves the set through a facet
            dirn = x - y0
            ad = Ar @ dirn
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(alive & (ad > 1e-12), slack / ad, np.inf)
            h = int(np.argmin(t))
            if not np.isfinite(t[h]) or np.count_nonzero(t <= t[h] * (1 + 1e-7) + 1e-12) > 1:
                break
            if h == j:
                known[j] = True
                if partner is not None:
                    known[partner[j]] = True
                decided = True
                break
            if h in S:
                break  # rounding: the LP point is not inside S
            known[h] = True
            if partner is not None:
                known[partner[h]] = True
            S.append(h)
            if len(S) < k_wide:
                K = np.flatnonzero(known)
                wide = K[np.argsort(-(Ar[K] @ aj))[:k_wide]]
                inS = set(S)
                S = S + [int(i) for i in wide if int(i) not in inS]
        if decided and rnd == 0 and k0 == k_local:
            first_wins += 1
        if not decided:
            # decide j with one LP on all live rows (robust fallback)
            bb = br.copy()
            bb[j] += 1.0
            res = solve_lp(-aj, Ar[alive], bb[alive])
            alive[j] = not (res.optimal and -res.fun <= bj + thr)
            known[j] = alive[j]
            if partner is not None:
                alive[partner[j]] = known[partner[j]] = alive[j]
    return np.flatnonzero(alive & known)


_CACHE = 3  # cached bases tried per candidate (more cost more checks than they save LPs; measured)


def _cached_redundancy(Ar, br, j, bound, cache, anchors) -> bool:
    """Row ``j`` is implied by the facets ``T`` of a cached basis: ``y = G_T^-T a_j >= 0`` and
    ``g_T . y <= bound`` (Farkas: then ``a_j . x = y . G_T x <= y . g_T`` on the set).  The bases
    tried are those proved for the rows whose normals (``anchors``) are closest to ``a_j``.  The
    rows of ``T`` are known facets, never ``j`` itself; the residual of ``G_T^T y = a_j`` is checked."""
    aj = Ar[j]
    sim = anchors @ aj
    order = np.argsort(-sim)[:_CACHE] if sim.size > _CACHE else np.argsort(-sim)
    for k in order:
        T, inv = cache[k]
        y = inv @ aj
        if y.min() < -1e-12 or j in T:
            continue
        y = np.maximum(y, 0.0)
        if br[T] @ y <= bound and np.abs(y @ Ar[T] - aj).max() <= 1e-12:
            return True
    return False


def _irredundant_by_vertices(Ar, br, tol: Tolerance, y0=None, return_vertices=False):
    """Facets of a full-dimensional set in dimension <= 3 from its generators (one cddlib call).

    A row is a facet when the generators on its hyperplane span a face of
    dimension ``d - 1``.  Returns ``None`` when cddlib fails (the LP route is
    used then).
    """
    from ..errors import SolverError
    from .cddwrap import h_to_v, vertices_complete

    d = Ar.shape[1]
    V = _qhull_vertices(Ar, br, y0) if d >= 2 else None
    from_qhull = V is not None
    if from_qhull:
        R = L = np.zeros((0, d))
    else:
        try:
            V, R, L = h_to_v(Ar, br, np.zeros((0, d)), np.zeros(0), verify=False)
        except SolverError:
            return (None, None) if return_vertices else None
    if V.shape[0] == 0:
        return (None, None) if return_vertices else None
    if not from_qhull and R.shape[0] == 0 and L.shape[0] == 0 and not vertices_complete(V, Ar, br):
        return (None, None) if return_vertices else None  # cddlib lost vertices (nearly parallel rows): conv(V) is too small
    scale = 1.0 + np.abs(V).max()
    # a generator is on row j within the LP route's threshold for that row, tol.bound(b_j), and
    # never closer than the rounding of the generators (1e-12 of their size); a threshold on the
    # scale of the whole set merged the two sides of a slab 1e-6 wide and 1e3 long
    eps = np.maximum(tol.bound(br), 1e-12 * scale)  # (m,)
    clear = 1e3 * eps  # a face narrower than this is decided by an LP
    onV = np.abs(V @ Ar.T - br) <= eps  # (nv, m)
    onR = np.abs(R @ Ar.T) <= eps if R.shape[0] else np.zeros((0, Ar.shape[0]), dtype=bool)
    m = Ar.shape[0]
    facet = np.zeros(m, dtype=bool)
    ambiguous = np.zeros(m, dtype=bool)
    cnt = onV.sum(axis=0)
    if R.shape[0] == 0 and L.shape[0] == 0:
        # bounded: the width of the face on row j is the (d-1)-th singular value of its centred
        # vertices, from the scatter matrix of the vertices on the row (all rows at once)
        W = onV.astype(float)
        safe = np.maximum(cnt, 1)
        mean = (W.T @ V) / safe[:, None]  # (m, d)
        VV = (V[:, :, None] * V[:, None, :]).reshape(V.shape[0], d * d)
        M2 = (W.T @ VV).reshape(m, d, d)
        scatter = M2 - safe[:, None, None] * (mean[:, :, None] * mean[:, None, :])
        ev = np.sort(np.clip(np.linalg.eigvalsh(scatter), 0.0, None), axis=1)[:, ::-1]
        width = np.sqrt(ev[:, d - 2]) if d >= 2 else np.where(cnt > 0, np.inf, 0.0)
        facet = (cnt > 0) & (width > clear)
        ambiguous = (cnt > 0) & ~facet & ((width > eps) | (cnt >= d))
    else:
        for j in range(m):
            Vj = V[onV[:, j]]
            if Vj.shape[0] == 0:
                continue
            M = np.vstack([Vj - Vj.mean(axis=0), R[onR[:, j]], L])
            sv = np.linalg.svd(M, compute_uv=False) if M.shape[0] else np.zeros(0)
            sv = np.concatenate([sv, np.zeros(max(0, d - sv.size))])
            if sv[d - 2] > clear[j] if d >= 2 else True:
                facet[j] = True  # generators on the row span a wide (d-1)-face: a facet
            elif sv[d - 2] > eps[j] or Vj.shape[0] >= d:
                ambiguous[j] = True  # a narrow face: tiny facet or weakly redundant row
    # cddlib's floating-point enumeration can lose vertices next to nearly parallel rows;
    # a row that looks redundant but passes within 1e-6 of a vertex is decided by an LP too
    ambiguous |= ~facet & (np.min(br - V @ Ar.T, axis=0) <= 1e-6 * scale)
    if from_qhull and np.any(cnt_v := onV.sum(axis=1)) and cnt_v.min() < d:
        return (None, None) if return_vertices else None  # a Qhull "vertex" on fewer than d rows is not a vertex: use cddlib instead
    # rows that support the same wide face are one facet: keep the first.  Such rows have (nearly)
    # the same normal; two rows with different normals on the same generators mean that the
    # thresholds cannot tell the faces apart, and the LP route decides instead
    idx = np.flatnonzero(facet)
    if idx.size:
        sig = np.packbits(np.vstack([onV, onR])[:, idx], axis=0).T
        _, first, inv = np.unique(sig, axis=0, return_index=True, return_inverse=True)
        inv = inv.ravel()
        if np.any(np.einsum("ij,ij->i", Ar[idx], Ar[idx[first[inv]]]) < 1.0 - 1e-6):
            return (None, None) if return_vertices else None
        facet[:] = False
        facet[idx[np.sort(first)]] = True
    # ambiguous rows: one LP each against all rows not yet found redundant
    alive = facet | ambiguous
    for j in np.flatnonzero(ambiguous):
        bb = br.copy()
        bb[j] += 1.0
        value, _ = max_linear(Ar[j], Ar[alive], bb[alive])
        if value <= br[j] + tol.bound(br[j]):
            alive[j] = False
    keep = np.flatnonzero(alive)
    return (keep, V) if return_vertices else keep


def _thin_directions(Ar, br, imp, flat_tol):
    """Directions along which the set ``{y : Ar y <= br}`` is flat, from candidate rows ``imp``.

    The candidate rows (implicit equalities, or rows through the Chebyshev centre) may be
    nearly parallel -- the two long sides of a thin sliver -- and taking them all as
    equalities would shrink the sliver to a point (or to nothing).  Instead the row space of
    the candidates is spanned by its singular vectors, in order of decreasing singular value,
    and a direction is kept only while the set's width along it (two LPs) is within the flatness
    tolerance.  Returns rows ``[v, c, w]``: unit directions ``v``, the mid-values ``c`` of ``v @ y``
    and the widths ``w`` of the set along ``v``.
    """
    if not len(imp):
        return np.zeros((0, Ar.shape[1] + 2))
    d = Ar.shape[1]
    _, s, Vt = np.linalg.svd(Ar[imp], full_matrices=False)
    thr = 2 * (d + 1) * flat_tol
    out = []
    for v in Vt[s > 1e-12 * max(1.0, s.max(initial=0.0))]:
        hi, _ = max_linear(v, Ar, br)
        lo, _ = max_linear(-v, Ar, br)
        if not (np.isfinite(hi) and np.isfinite(lo)) or hi + lo > thr:
            break
        out.append(np.r_[v, 0.5 * (hi - lo), max(hi + lo, 0.0)])
    return np.array(out).reshape(-1, d + 2)


def _project_thin(Ar, br, thin, d):
    """Inequalities ``(Ay, by)`` of the projection of the bounded set ``{y : Ar y <= br}`` onto the
    mid-planes ``v @ y = c`` of its thin directions (rows ``[v, c, w]`` of ``thin``), computed from
    its vertices; ``None`` for unbounded sets or when the conversion fails."""
    from ..errors import SolverError
    from .cddwrap import h_to_v, v_to_h

    try:
        V, R, L = h_to_v(Ar, br, np.zeros((0, d)), np.zeros(0))
        if R.shape[0] or L.shape[0] or V.shape[0] == 0:
            return None
        for row in thin:
            v, c = row[:d], row[d]
            V = V - np.outer(V @ v - c, v)
        Ay, by, _, _ = v_to_h(V)
    except SolverError:
        return None
    # v_to_h also returns the equalities of the projected (flat) point set; the caller adds the
    # mid-planes V y = c as equalities itself, so only the inequalities are kept, made
    # orthogonal to the thin directions (on the planes, a y = a' y + (a V^T) c)
    Vt, c = thin[:, :d], thin[:, d]
    AV = Ay @ Vt.T
    return Ay - AV @ Vt, by - AV @ c


def _rounding_floor(y0) -> float:
    """The rounding of a point ``y0`` (a Chebyshev centre): a ball no wider is flat whatever the
    tolerance."""
    return ROUNDING_REL * (1.0 + float(np.abs(y0).max(initial=0.0)))


def _flat_bound(br, floor: float, tol: Tolerance) -> float:
    """The largest Chebyshev radius that :func:`minimal_hrep` may take as flat for unit rows with
    offsets ``br`` (the touching rows decide within it): a wider set is full-dimensional."""
    return max(FLAT_FACTOR * tol.bound(float(np.abs(br).max())), floor)


def _warn_collapse(width, flat_tol, y0, d, k):
    """:class:`~invsets.tolerance.ScaleWarning` when ``k`` thin directions of width up to ``width``
    are taken as flat although the width is above the rounding of the data."""
    floor = _rounding_floor(y0)
    if width > floor:
        warnings.warn(
            f"a {d}-dimensional set {width:.3g} wide (centre at distance "
            f"{float(np.abs(y0).max(initial=0.0)):.3g} from the origin) is treated as flat in {k} "
            f"direction(s): the flatness threshold {flat_tol:.3g} comes from the tolerance "
            "(atol + rtol * |offset| of its rows), not from rounding; move the set near the origin, "
            "rescale it, or pass a smaller tol= to keep it full-dimensional",
            ScaleWarning, stacklevel=_caller_level())


def _caller_level() -> int:
    """``stacklevel`` of the first frame outside invsets (and functools' cached_property), so that
    a warning points at the user's line."""
    import os
    import sys

    pkg = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    f, level = sys._getframe(1), 1
    while f is not None and (f.f_code.co_filename.startswith(pkg) or f.f_code.co_filename.endswith("functools.py")):
        f, level = f.f_back, level + 1
    return level


def minimal_hrep(A, b, Ae, be, tol: Tolerance, _depth: int = 0) -> MinimalHRep:
    """Canonical irredundant H-representation of ``{x : A x <= b, Ae x = be}``.

    See the module docstring for the algorithm.  The returned inequalities have
    unit-norm normals orthogonal to the equality rows; the equalities are
    orthonormal.  Emptiness is reported in ``.empty`` (not raised).
    """
    n = A.shape[1]
    if Ae.shape[0] == 0 and A.shape[0]:
        # no equalities: the affine hull is R^n (Z = I, x0 = 0), so the rows need no projection;
        # a row is constant exactly when it is zero (the same verdict as the test below)
        E, e, x0, Z = np.zeros((0, n)), np.zeros(0), np.zeros(n), None
        d = n
        norms = np.sqrt((A * A).sum(axis=1))
        if norms.min() > 0.0:
            Ar, br = A / norms[:, None], b / norms
        else:
            const = norms == 0.0
            if np.any(b[const] < -tol.bound(b[const])):
                return _empty(n)
            Ar, br = A[~const] / norms[~const, None], b[~const] / norms[~const]
    else:
        E, e, x0, Z, consistent = affine_hull(Ae, be, n, tol)
        if not consistent:
            return _empty(n)
        d = Z.shape[1]
        Ar = A @ Z
        br = b - A @ x0
        norms = np.linalg.norm(Ar, axis=1)
        # a row is constant on the affine hull when its part along the hull is negligible
        # *relative to the row itself*; comparing with the largest entry of A dropped genuine
        # rows such as 1e-6 x <= 1e-6 next to a row scaled by 1e6
        const = norms <= 1e-12 * np.linalg.norm(A, axis=1)
        if np.any(br[const] < -tol.bound(br[const]) * np.maximum(np.linalg.norm(A[const], axis=1), 1)):
            return _empty(n)
        Ar, br = Ar[~const] / norms[~const, None], br[~const] / norms[~const]
    # merge duplicate rows (same normal up to rounding): keep the tightest offset
    if Ar.shape[0] > 1:
        Ar, br = _merged_rows(Ar, br)
    if d == 0:
        center = x0
        if np.any(br < -tol.bound(br)):
            return _empty(n)
        return MinimalHRep(np.zeros((0, n)), np.zeros(0), E, e, False, center, 0.0)
    if Ar.shape[0] == 0:
        return MinimalHRep(np.zeros((0, n)), np.zeros(0), E, e, False, x0, np.inf)
    y0, radius = _chebyshev(Ar, br)
    if y0 is None:
        return _empty(n)
    if radius < 0:
        # every point violates some row by at least -radius: the set is empty unless that is
        # within the tolerance of the rows that meet there (the active rows of the Chebyshev LP)
        act = br - Ar @ y0 <= radius + 1e-12 * (1.0 + np.abs(br))
        if not np.any(act) or -radius > float(np.max(tol.bound(br[act]))):
            return _empty(n)
        # empty by less than the tolerance: move every row out by -radius (within tolerance),
        # which gives a set of radius ~0 that the flat-set logic below handles
        br = br - radius
        radius = 0.0
    # flatness is judged by the tolerance of the rows that confine the Chebyshev ball (those it
    # touches), as every other decision on a row: not by far-away rows, whose offsets can be huge
    # after normalising nearly-zero rows, nor by the distance of the centre from the origin (a
    # needle 1e-5 wide and 1e3 long is not flat).  The floor is the rounding of the centre.
    # The centre is not unique (in a needle it can sit next to the far end), so the smallest
    # tolerance among the touching rows is used.
    slack = br - Ar @ y0
    floor = _rounding_floor(y0)
    # the threshold below is at most this (|b_touch| <= max |br|): a wider ball is not flat
    flat = radius <= _flat_bound(br, floor, tol)
    if flat:
        touch = slack <= radius + 1e-9 * (1.0 + abs(radius))
        b_touch = float(np.abs(br[touch]).min()) if np.any(touch) else 0.0
        flat_tol = max(FLAT_FACTOR * tol.bound(b_touch), floor)
        flat = radius <= flat_tol
    if flat:
        # flat set: find the implicit equalities and start again in a smaller space
        if Z is None:
            Z = np.eye(n)
        if _depth > n:
            raise SolverError("minimal_hrep: could not isolate the affine hull of a flat set "
                              f"(Chebyshev radius {radius:.3g}); the data may be badly scaled")
        imp = implicit_equalities(Ar, br)
        thin = _thin_directions(Ar, br, imp, flat_tol) if imp else np.zeros((0, d + 2))
        if thin.shape[0] == 0:
            thin = _thin_directions(Ar, br, list(np.flatnonzero(slack <= flat_tol)), flat_tol)
        if thin.shape[0]:
            _warn_collapse(thin[:, d + 1].max(), flat_tol, y0, d, thin.shape[0])
            # new equalities: the thin directions, through the middle of the set's extent
            G = thin[:, :d] @ Z.T
            A_eq = np.vstack([E, G])
            b_eq = np.concatenate([e, thin[:, d] + G @ x0])
            if thin[:, d + 1].max() > 1e-12 * (1.0 + float(np.abs(y0).max(initial=0.0))):
                # thin, not exactly flat: intersecting with the mid-plane can cut a long sliver
                # short (the plane leaves it through its nearly parallel sides); the set is
                # projected onto the plane instead, through its vertices
                proj = _project_thin(Ar, br, thin, d)
                if proj is not None:
                    Ay, by = proj
                    Ax = Ay @ Z.T
                    return minimal_hrep(Ax, by + Ax @ x0, A_eq, b_eq, tol, _depth + 1)
            return minimal_hrep(A, b, A_eq, b_eq, tol, _depth + 1)
        # no direction of the candidate rows is thin after all: treat the set as full-dimensional
    keep = certified_minrep(Ar, br, y0, tol, slack)
    if keep is None and d <= 3:
        keep = _irredundant_by_vertices(Ar, br, tol, y0)
    if keep is None:
        rng = np.random.default_rng(12345)
        pairs = central_partners(Ar, br)
        keep = np.sort(_irredundant(Ar, br, y0, tol, rng, None if pairs is None else pairs[0]))
    if Z is None:  # no equalities: the rows are already in x coordinates
        # (+ 0.0: no -0.0 offsets, e.g. from -lo of a box, in the written rows)
        return MinimalHRep(Ar[keep], br[keep] + 0.0, E, e, False, y0, radius)
    Ak = Ar[keep] @ Z.T  # back to x coordinates, orthogonal to the equality normals
    bk = br[keep] + Ak @ x0
    return MinimalHRep(Ak, bk, E, e, False, x0 + Z @ y0, radius)


def _merged_rows(Ar, br):
    """Unit rows in the canonical order (normals rounded to 10 digits, sorted, then by offset),
    duplicate normals merged to the tightest offset."""
    key = np.round(Ar, 10)
    order = np.lexsort(np.vstack([br, key.T[::-1]]))
    key = key[order]
    first = np.ones(order.size, dtype=bool)
    first[1:] = np.any(key[1:] != key[:-1], axis=1)
    sel = order[first] if not first.all() else order
    return Ar[sel], br[sel]


def box_hrep(lo, hi, tol: Tolerance) -> MinimalHRep | None:
    """The canonical form of the box ``{x : lo <= x <= hi}`` without an LP: its ``2 n`` rows are
    its facets, in the order :func:`minimal_hrep` gives them, the centre ``(lo + hi) / 2`` (a
    Chebyshev centre) and the radius ``min (hi - lo) / 2``.  ``None`` where the box is empty or
    so thin that :func:`minimal_hrep`'s flat-set rule (its implicit equalities, its warning on a
    collapse by scale) must decide."""
    n = lo.size
    Ar, br = _merged_rows(np.vstack([np.eye(n), -np.eye(n)]), np.concatenate([hi, 0.0 - lo]))
    if Ar.shape[0] != 2 * n:
        return None
    center = 0.5 * (lo + hi)
    radius = 0.5 * float(np.min(hi - lo))
    if not radius > _flat_bound(br, _rounding_floor(center), tol):
        return None
    return MinimalHRep(Ar, br + 0.0, np.zeros((0, n)), np.zeros(0), False, center, radius)


def canonical_of_facets(A, b, Ae, be) -> MinimalHRep:
    """The canonical form of a bounded, non-empty set whose inequality rows are known to be exactly
    its facets, orthogonal to the orthonormal equality rows ``Ae`` (as
    :func:`invsets.geometry.cddwrap.qhull_facets` proves them): rows scaled to unit norm, the
    Chebyshev centre by one LP, no redundancy LP."""
    n = A.shape[1]
    nr = np.linalg.norm(A, axis=1)
    A, b = A / nr[:, None], b / nr
    tol = Tolerance()
    # rows equal up to rounding (normals and offsets within 1e-9, in the spirit of minimal_hrep's
    # duplicate merge, but by distance, so that no rounding boundary splits a pair) count once,
    # with the largest offset (every point stays inside); distinct facets are all kept, also
    # those thinner than the tolerance that minimal_hrep's LPs would drop as redundant within it
    from scipy.spatial import cKDTree

    scale = 1.0 + float(np.abs(b).max(initial=0.0))
    order = np.argsort(-b, kind="stable")
    A, b = A[order], b[order]
    drop = np.zeros(A.shape[0], dtype=bool)
    for i, j in sorted(cKDTree(np.hstack([A, b[:, None] / scale])).query_pairs(1e-9)):
        if not drop[i]:
            drop[j] = True  # j > i: the smaller offset
    A, b = A[~drop], b[~drop]
    E, e, x0, Z, _ = affine_hull(Ae, be, n, tol)
    Ar, br = A @ Z, b - A @ x0
    y0, radius = _chebyshev(Ar, br)
    if y0 is None:
        raise SolverError("the Chebyshev centre LP of a set given by its facets failed; "
                          "the facet data may be badly scaled")
    return MinimalHRep(A, b, E, e, False, x0 + Z @ y0, radius)


def naive_redundant_rows(A, b, tol: Tolerance, backend="highs"):
    """Baseline: one LP per row on the full system (used by the benchmarks and tests).

    Row ``i`` is redundant when ``max a_i x`` subject to all other current rows
    (and ``a_i x <= b_i + 1``) does not exceed ``b_i``; redundant rows are
    removed as they are found.  Returns the indices of the irredundant rows.
    """
    norms = np.linalg.norm(A, axis=1)
    A, b = A / norms[:, None], b / norms
    alive = np.ones(A.shape[0], dtype=bool)
    for i in range(A.shape[0]):
        bb = b.copy()
        bb[i] += 1.0
        res = solve_lp(-A[i], A[alive], bb[alive], backend=backend)
        if res.optimal and -res.fun <= b[i] + tol.bound(b[i]):
            alive[i] = False
    return np.flatnonzero(alive)
