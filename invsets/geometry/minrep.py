"""Redundancy removal classified by DAQP's ``minrep`` and certified row by row.

:func:`certified_minrep` is the fast path of
:func:`invsets.geometry.redundancy.minimal_hrep` for a full-dimensional set
``{y : Ar y <= br}`` (unit rows, an interior point ``y0`` known).  DAQP's
``minrep`` (D. Arnström, D. Axehill, "A dual active-set solver for embedded
quadratic programming using recursive LDL^T updates", IEEE TAC 2022; its
redundancy removal runs the same solver in C, one call for all rows) proposes
the irredundant rows ``K``; nothing it says is taken on trust:

* a **kept** row ``j`` is shown not to be implied by the other kept rows by a
  witness point: a ray from ``y0`` along ``a_j`` (:func:`_kept_witnessed`) leaves
  ``P_K = {y : A_K y <= b_K}`` through row ``j`` alone, and at the next row it
  meets, the point satisfies every other row and exceeds row ``j``.  A ray
  blocked by another row walks along it (:func:`_walked_witnesses`: a new origin
  just short of the blocking row, the direction turned parallel to it), which
  finds most of the small facets the first rays miss.  Rows without such a ray
  get one DAQP LP each (row ``j`` raised by 1; with many of them the batched dual
  simplex method of :func:`_batched_dual_simplex` first), and the optima are
  checked as witness points, all at once (:func:`_witness_ok`); what is left
  gets one certified LP each (:class:`invsets.geometry.lp.RowLPs`, one warm-started model,
  against the rows still kept, so that of two nearly equal rows one stays; until a row goes,
  the LP is the one DAQP answered before, and that answer is finished rather than asked again).  A
  kept row is dropped only when the others imply it to the absolute tolerance
  (``max a_j y <= b_j + tol.atol``).
* a **removed** row ``j`` is proved redundant for ``P_K`` by a Farkas
  certificate ``y >= 0``, ``A_K^T y = a_j``, ``b_K . y <= b_j + tol.bound(b_j)``
  (then ``a_j y <= b_j + tol`` on ``P_K``, hence ``P = P_K``): DAQP's multipliers
  of the LP ``max a_j y`` over ``P_K`` (over the rows with the nearest normals
  first when ``P_K`` has many), one call per row, checked together
  (:func:`_farkas_ok`); an LP's optimal basis is tried on all rows still open
  (rows with nearby normals share it, :func:`_removed_by_lps`).  With many
  removed rows the batched dual simplex method goes first, from a box around
  ``P_K`` (``2 d`` LPs, whose bounds are checked Farkas bounds: valid rows that
  the certificate may use), stopped for a row as soon as its dual bound is below
  its offset; every certificate is recomputed from its basis and checked.
  Whether the batch or one DAQP call per row is cheaper is decided by a cost
  model fitted to timings of both (:func:`_batch_pays`).  A row nothing settles
  gets one certified LP.

In the plane (``d = 2``) all of this is vertex arithmetic instead (:func:`_certify_planar`): the
kept rows in angular order give the vertices, removed rows are checked on them, and each kept
row's witness is the point where its two neighbours meet.  Kept rows whose DAQP LPs carry Farkas
certificates leaning only on proved facets go together (:func:`_implied_together`); the rows
left are decided one LP at a time on one warm-started model (:class:`~invsets.geometry.lp.RowLPs`).

When a removed row turns out to cut ``P_K`` (DAQP misclassifies rows of the 8- and 10-D sliding
domains of ``benchmarks/invsets.py`` that cut by 1e-9..2e-6), the cutting rows are put back
among DAQP's kept ones and everything is certified again (up to :data:`_REPAIR_ROUNDS` rounds),
with the LP route's rule (``tol.bound(b_j)``) for kept rows too, since DAQP's verdict is then in
doubt.  From :data:`_EARLY_REMOVED_DIM` variables on, where that happens, the removed rows are
certified first, against every kept row, so that a repair round wastes no kept-row certificate;
their certificates stand afterwards unless they lean on a kept row dropped since (those rows
are decided again over the rows that stay).  A removed row whose DAQP answer carries no
certificate is finished as the LP facade finishes an uncertified DAQP answer (the face LP,
:func:`~invsets.geometry.lp._daqp_backend._face_lp`, then a crossover) before one certified LP
of its own, without asking DAQP the same LP twice.

Within the rest of the tolerance band (``max a_j y`` between ``b_j + tol.atol``
and ``b_j + tol.bound(b_j)``) DAQP's verdict stands, either way (a line 1.1e-9
deep among 1000 tangent lines stays, as the vertex route of the plane keeps it);
outside it the rule is that of the LP route and of
:func:`~invsets.geometry.redundancy.naive_redundant_rows` (row ``j`` is
redundant when ``max a_j y`` over the other rows is at most
``b_j + tol.bound(b_j)``).  If the repair rounds do not settle a contradiction,
an LP fails or a basis is singular, ``None`` is returned and the caller's own
route decides.

Cost: each DAQP call from Python costs 12-60 us (its setup, not its pivots: 30-37 us at 80
rows, 230 us at 560), about what ``minrep`` needs for all rows of a 25-row system, so the
certificates cannot be as cheap as the classification on small systems (measured breakdown in
``benchmarks/results/geometry.md``).  From 64 rows on the certificates run with one BLAS thread
(:func:`_one_blas_thread`, with threadpoolctl installed): their thin matrix products lose
5-200x to OpenBLAS's thread hand-offs on a loaded 2-core machine.
"""

from __future__ import annotations

import contextlib
import threading

import numpy as np

from ..tolerance import LP_CERT_REL, PIVOT_TOL, PLANAR_MIN_GAP, ROUNDING_REL, SINGULAR_DET, Tolerance
from .lp import RowLPs, _tick
from .planar import polygon_vertices
# DAQP's LP settings and its cached one-sided bounds: those of the LP facade (one source)
from .lp._daqp_backend import _DAQP_LP_SETTINGS as _DAQP_SETTINGS
from .lp._daqp_backend import _daqp_array, _one_sided

try:
    import daqp as _daqp
    import daqp as _daqp_lps  # the LP solver of _row_lps (a name of its own: tests replace _daqp)
except ImportError:  # pragma: no cover - DAQP is a dependency
    _daqp = _daqp_lps = None

__all__ = ["certified_minrep"]

# the kernel's named thresholds (meanings in invsets/tolerance.py)
_CERT_TOL = LP_CERT_REL
_PIVOT_TOL = PIVOT_TOL
_ROUND_TOL = ROUNDING_REL
_SINGULAR = SINGULAR_DET
# pivots of the batched dual simplex method: 2 d + _DUAL_ITERS_EXTRA (rows still open after that
# many get one LP each; on the benchmark families 1-3 % of the rows are left, measured)
_DUAL_ITERS_EXTRA = 2
# the local LPs of _removed_by_lps: the rows with the nearest normals, this many per dimension
# (+ 2), when there are at least three times as many rows and _LOCAL_MIN_ROWS (below that a
# DAQP call costs about the same on 26 rows as on all of them: 30-37 us at 80 rows; on the
# 200-row benchmark rows the local LPs save about 20 %, at 136 rows nothing, measured)
_LOCAL_PER_DIM = 4
_LOCAL_MIN_ROWS = 160
# _removed_by_lps tries an LP's basis on the rows still open only when at least this many are (a
# try costs a d x d solve and its checks, about two LPs' worth of numpy calls)
_TRANSFER_MIN_OPEN = 6
# rays walked along the blocking rows (_walked_witnesses): rounds, and the step towards the
# blocking row (a fraction of its hit time); 3 rounds at 0.999 left 13 of 39, 26 of 56 and 88
# of 199 rows without a witness on the random-offset rows n = 6, 100/200/2000 rows (1 round at
# 0.99: 20, 35, 110; a step of 0.5 hardly helps), measured
_WALK_ROUNDS = 3
_WALK_STEP = 0.999
# rounds of witness rays per kept row (_kept_witnessed)
_WITNESS_ROUNDS = 1


def _walk_pays(r: int, k: int) -> bool:
    """Whether the walked rays (:func:`_walked_witnesses`) are worth trying on ``r`` kept rows of
    ``k``: they prove about 60 % of them (measured on the random-offset rows), each saving a DAQP
    call of about ``40 + 0.3 k`` us, at about ``250 + 0.05 r k`` us per round (fixed numpy work
    and two ``r x k`` products); a handful of rows is cheaper by LP."""
    return 0.6 * r * (40.0 + 0.3 * k) > _WALK_ROUNDS * (250.0 + 0.05 * r * k)


def _batch_pays(r: int, k: int, d: int) -> bool:
    """Whether ``r`` problems over ``k`` rows in ``d`` variables go to the batched dual simplex
    method rather than one DAQP call each (:func:`_row_lps`, checked together).  A model of the
    costs fitted to timings of both on the benchmark families (2-6 variables, 12-1762 problems,
    38-1600 rows; one process, 2026-12-17): a DAQP call costs about ``40 + 0.3 k`` us, the batch
    about ``1000 d`` us (its 2 d box LPs and fixed numpy work per pivot) plus ``5 d + 0.01 k d``
    us per problem; within ~30 % of the measured times, and the crossover lies near 100 problems."""
    return 1000.0 * d + r * (5.0 * d + 0.01 * k * d) < r * (40.0 + 0.3 * k)


def _kept_witnessed(AK, sK, thr, rounds=_WITNESS_ROUNDS, blocks=False):
    """Rows of ``P_K = {y : AK y <= bK}`` proved facets by a witness ray (module docstring).

    ``sK > 0`` are the slacks at the interior point ``y0``.  The ray ``y0 + t v_j`` along
    ``v_j = a_j`` meets row ``i`` at ``s_i / (a_i . v_j)``; when row ``j`` is met first, alone,
    and the next row only at ``t2``, the point at ``t2`` satisfies every other row and exceeds
    row ``j`` by ``(t2 - t1) a_j . v_j``: if that is more than ``thr_j``, row ``j`` is a facet.
    A ray blocked by row ``h`` is turned parallel to ``h`` (``v_j -= (a_h . v_j) a_h``) and tried
    again, up to ``rounds`` times (on the benchmark families a second to fourth round proves
    almost no further row, measured: one LP per row left is cheaper).  Returns a boolean mask;
    with ``blocks``, after the first round, also the row that met each ray first (other than its
    own) and its hit time (``inf`` if none), for :func:`_walked_witnesses`."""
    k = AK.shape[0]
    W = AK / sK[:, None]  # row i scaled by 1 / s_i: (W v)_i = 1 / (hit time of row i)
    wit = np.zeros(k, dtype=bool)
    todo = np.arange(k)
    V = AK  # ray directions, one row per candidate (never written in place)
    for rnd in range(rounds):
        if todo.size == 0:
            break
        Q = V @ W.T  # (u, k): inverse hit times of row i by ray j, one ray per row of Q
        u = np.arange(todo.size)
        q1 = Q[u, todo]  # own row (a copy: fancy indexing)
        Q[u, todo] = -np.inf
        h = np.argmax(Q, axis=1)
        q2 = Q[u, h]
        # own row first and alone; margin (t2 - t1) a_j . v_j with t = 1 / q (t2 = inf if q2 <= 0)
        if rnd == 0:  # v_j = a_j, a unit row: a_j . v_j = 1 (no NaN, no warning context needed)
            t2 = np.divide(1.0, q2, out=np.full(q2.shape, np.inf), where=q2 > 0.0)
            t1 = np.divide(1.0, q1, out=np.zeros(q1.shape), where=q1 > 0.0)  # q1 <= 0 fails below
            ok = (q1 > 0.0) & (q1 > q2 * (1 + 1e-9)) & (t2 - t1 > thr[todo] / (V * V).sum(axis=1))
        else:
            av = (AK[todo] * V).sum(axis=1)
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                gap = np.where(q2 > 0.0, 1.0 / q2, np.inf) - 1.0 / q1  # NaN (q1 <= 0) fails below
                ok = (q1 > 0.0) & (q1 > q2 * (1 + 1e-9)) & (gap * av > thr[todo])
        wit[todo[ok]] = True
        if blocks and rnd == 0:
            # the rows that met each failed ray first: where _walked_witnesses goes on
            return wit, h, np.divide(1.0, q2, out=np.full(q2.shape, np.inf), where=q2 > 0.0)
        if rnd + 1 == rounds:
            break
        keep = ~ok & (q1 > 0.0)
        todo, V, h = todo[keep], V[keep], h[keep]
        Ah = AK[h]
        V = V - (Ah * V).sum(axis=1)[:, None] * Ah
    return wit


def _walked_witnesses(AK, bK, y0, thr, todo, h, th, rounds=_WALK_ROUNDS, step=_WALK_STEP):
    """Rows of ``todo`` proved facets of ``P_K`` by rays that walk along the rows blocking them.

    A kept row ``j`` without a witness ray from ``y0`` (:func:`_kept_witnessed`) is usually a
    small facet off to the side; its ray along ``a_j`` is blocked by row ``h[j]`` at time
    ``th[j]``.  The ray starts again from ``o' = o + step t_h v`` (inside, just short of ``h``)
    along ``v`` turned parallel to ``h`` (normalised), i.e. it slides along the blocking facet
    towards ``j``; each ray is tested as in :func:`_kept_witnessed`, with the slacks taken at its
    own origin (a ray from a point inside ``P_K`` that meets row ``j`` first, alone, and the next
    row only at ``t2``: the point at ``t2`` satisfies every other row and exceeds row ``j`` by
    ``(t2 - t1) a_j . v > thr_j``).  Origins that are not strictly inside are never used.  On
    the random-offset family this proves 55-95 % of the rows left by the plain rays (measured),
    each of which would cost an LP.  Returns a boolean mask over the rows of ``AK``."""
    k = AK.shape[0]
    wit = np.zeros(k, dtype=bool)
    go = np.isfinite(th)
    todo, h, t2 = todo[go], h[go], th[go]
    O = np.broadcast_to(y0, (todo.size, y0.size))
    V = AK[todo]
    AKT = AK.T
    for _ in range(rounds):
        if todo.size == 0:
            break
        # the next origin, just short of the blocking row, and the direction turned along it
        O = O + (step * t2)[:, None] * V
        Ah = AK[h]
        V = V - (Ah * V).sum(axis=1)[:, None] * Ah
        nv = np.sqrt((V * V).sum(axis=1))
        good = nv > 1e-9
        if not good.all():
            todo, O, V, nv = todo[good], O[good], V[good], nv[good]
        V = V / nv[:, None]
        S = bK - O @ AKT  # (u, k) slacks at the origins
        P = V @ AKT  # a_i . v
        u = np.arange(todo.size)
        T = np.full(S.shape, np.inf)
        np.divide(S, P, out=T, where=P > _PIVOT_TOL)  # hit times (inf: never met)
        t1 = T[u, todo]
        av = P[u, todo]
        T[u, todo] = np.inf
        h = np.argmin(T, axis=1)
        t2 = T[u, h]
        inside = S.min(axis=1) > 0.0
        ok = inside & (t1 < t2 * (1 - 1e-9)) & ((t2 - t1) * av > thr[todo])
        wit[todo[ok]] = True
        go = ~ok & inside & np.isfinite(t2)
        todo, O, V, h, t2 = todo[go], O[go], V[go], h[go], t2[go]
    return wit


def _start_bases(G, AR, own):
    """Dual-feasible starting bases (rows of ``G``, ``-1`` where none was found) for the problems
    ``max a_r . y`` over ``G y <= g``: the row's own index ``own[r]`` (when ``>= 0``) with its
    ``d - 1`` nearest normals (``y = e_own``), else the ``d`` rows whose normals are nearest to
    ``a_r`` when ``a_r`` lies in their cone."""
    r, d = AR.shape
    m = G.shape[0]
    if m < d:
        return np.full((r, d), -1)
    sim = AR @ G.T  # (r, m)
    has = own >= 0
    sim[np.flatnonzero(has), own[has]] = np.inf  # the own row first
    S = np.argpartition(-sim, d - 1, axis=1)[:, :d] if m > d else np.tile(np.arange(m), (r, 1))
    GS = G[S]  # (r, d, d)
    ok = np.abs(np.linalg.det(GS)) > _SINGULAR
    if np.any(ok):
        y = _solve_t(GS[ok], AR[ok])
        ok[ok] = np.all(np.isfinite(y), axis=1) & (y.min(axis=1) >= -1e-12)
    return np.where(ok[:, None], S, -1)


def _solve_t(GB, a):
    """``y`` with ``GB[r]^T y[r] = a[r]`` for a stack of non-singular ``(d, d)`` matrices."""
    return np.linalg.solve(np.transpose(GB, (0, 2, 1)), a[:, :, None])[:, :, 0]


def _batched_dual_simplex(G, g, AR, bound, y0, max_iter, own=None, box_bounds=None):
    """Dual simplex method for ``max a_r . y s.t. G y <= g``, one problem per row ``a_r`` of ``AR``
    (problem ``r`` has its own row ``own[r]`` of ``G`` raised by 1, when ``own[r] >= 0``).

    Each problem starts from a dual-feasible basis (:func:`_start_bases`, else a box of
    half-width ``M`` around ``y0``: rows ``+-e_i`` with the signs of ``a_r``) and pivots (the most
    violated row enters; the ratio test keeps the multipliers non-negative) until its dual bound
    ``g_B . y_B`` is at most ``bound[r]`` with no box row in the basis (redundant), or the basis
    point is primal feasible (the optimum), or ``max_iter`` pivots are spent.

    Returns ``(proved, above, X)``: ``proved`` the problems whose bound was reached, each
    certificate recomputed by a fresh solve and checked (``y >= -tol``,
    ``|G_B^T y - a| <= tol (1 + |a|)``, ``g_B . y <= bound``); ``above`` those whose optimum
    lies above their bound, with ``X`` its maximiser (the caller checks it as a witness).
    """
    r, d = AR.shape
    m = G.shape[0]
    own = np.full(r, -1) if own is None else own
    Gx = np.vstack([G, np.eye(d), -np.eye(d)])
    if box_bounds is None:
        M = 1e3 * (1.0 + float(np.abs(g).max(initial=0.0)) + float(np.abs(y0).max(initial=0.0)))
        gx = np.concatenate([g, y0 + M, M - y0])
        mreal = m
        B = _start_bases(G, AR, own)
    else:  # a box known to contain the set: its rows may stay in a certificate
        gx = np.concatenate([g, box_bounds[0], -box_bounds[1]])
        mreal = m + 2 * d
        B = np.full((r, d), -1)
    cols = np.arange(d)
    box = B[:, 0] < 0
    B[box] = np.where(AR[box] >= 0, m + cols, m + d + cols)
    Binv = np.zeros((r, d, d))
    bi = np.flatnonzero(box)
    Binv[bi[:, None], cols, cols] = np.where(AR[bi] >= 0, 1.0, -1.0)
    if bi.size < r:
        Binv[~box] = np.linalg.inv(Gx[B[~box]])
    proved = np.zeros(r, dtype=bool)
    above = np.zeros(r, dtype=bool)
    X = np.zeros((r, d))
    GxT = np.ascontiguousarray(Gx.T)
    gxt = gx + _PIVOT_TOL * (1.0 + np.abs(gx))  # a row is violated beyond this
    # working copies of the open problems (compacted as problems finish)
    idx, Bo, Io, ow, Ao, bo = np.arange(r), B.copy(), Binv, own, AR, bound
    for _ in range(max_iter + 1):
        k = idx.size
        if k == 0:
            break
        ar = np.arange(k)
        gB = gx[Bo]
        hown = np.flatnonzero(ow >= 0)
        if hown.size:
            gB[hown] += Bo[hown] == ow[hown, None]
        x = np.einsum("rij,rj->ri", Io, gB)  # basic point G_B^-1 g_B
        obj = np.einsum("ri,ri->r", Ao, x)
        done = (obj <= bo) & (Bo.max(axis=1) < mreal)
        viol = x @ GxT
        viol -= gxt
        if hown.size:
            viol[hown, ow[hown]] -= 1.0
        kin = np.argmax(viol, axis=1)
        opt = ~done & (viol[ar, kin] <= 0.0)  # primal feasible: the optimum, above the bound
        if np.any(done):
            proved[idx[done]] = True
            B[idx[done]] = Bo[done]
        if np.any(opt):
            above[idx[opt]] = Bo[opt].max(axis=1) < mreal
            X[idx[opt]] = x[opt]
        go = ~done & ~opt
        if not go.all():
            idx, Bo, Io, ow, Ao, bo, kin = idx[go], Bo[go], Io[go], ow[go], Ao[go], bo[go], kin[go]
            k = idx.size
            ar = np.arange(k)
            if k == 0:
                break
        Gk = Gx[kin]  # (k, d) entering rows
        w = np.einsum("rji,rj->ri", Io, Gk)  # w_i = G_k . Binv[:, i]
        y = np.einsum("rji,rj->ri", Io, Ao)  # y_i = a . Binv[:, i]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(w > _PIVOT_TOL, np.maximum(y, 0.0) / w, np.inf)
        p = np.argmin(t, axis=1)
        ok = np.isfinite(t[ar, p])  # no positive w: the LP is infeasible (left undecided)
        if not ok.all():
            idx, Bo, Io, ow, Ao, bo, kin, Gk, w, p = (v[ok] for v in (idx, Bo, Io, ow, Ao, bo, kin, Gk, w, p))
            ar = np.arange(idx.size)
        col = Io[ar, :, p]  # (k, d)
        u = np.einsum("rj,rji->ri", Gk, Io)  # G_k^T Binv
        u[ar, p] -= 1.0
        u /= w[ar, p][:, None]
        Io = Io - col[:, :, None] * u[:, None, :]
        Bo = Bo.copy()
        Bo[ar, p] = kin
    # final check of every claimed certificate, from a fresh solve
    idx = np.flatnonzero(proved)
    if idx.size:
        Bi = B[idx]
        GB = Gx[Bi]  # (k, d, d)
        y = np.full((idx.size, d), np.nan)
        nz = np.abs(np.linalg.det(GB)) > _SINGULAR
        if np.any(nz):
            y[nz] = _solve_t(GB[nz], AR[idx][nz])
        res = np.abs(np.einsum("rij,ri->rj", GB, y) - AR[idx]).max(axis=1)
        gB = gx[Bi] + (Bi == own[idx][:, None])
        val = np.einsum("ri,ri->r", gB, np.maximum(y, 0.0))
        good = ((y.min(axis=1) >= -_CERT_TOL) & (res <= _CERT_TOL * (1.0 + np.abs(AR[idx]).max(axis=1)))
                & (val <= bound[idx]))
        proved[idx[~good]] = False
    return proved, above, X


def _row_lps(G, g, AR, own=None):
    """``max AR[r] . y  s.t.  G y <= g`` (row ``own[r]`` of ``G`` raised by 1 when given), one DAQP
    call per problem in a plain loop: ``(X, Y, ok)`` with the maximisers ``X``, DAQP's multipliers
    ``Y`` (rows of ``G``) and ``ok`` where DAQP reported an optimum.  Nothing is trusted: the
    callers check ``X`` as witness points (:func:`_witness_ok`) or ``Y`` as Farkas certificates
    (:func:`_farkas_ok`), all problems at once; each call is counted as one LP."""
    k, d = AR.shape
    m = G.shape[0]
    X = np.zeros((k, d))
    Y = np.zeros((k, m))
    ok = np.zeros(k, dtype=bool)
    if _daqp_lps is None or k == 0 or m == 0:
        return X, Y, ok
    G = _daqp_array(G)
    g = _daqp_array(g)
    C = _daqp_array(-AR)
    bl, sense = _one_sided(m)  # shared, read-only by convention: never written here
    solve = _daqp_lps.solve
    for r in range(k):
        if own is None:
            gr = g
        else:
            gr = g.copy()
            gr[own[r]] += 1.0
        try:
            x, _, flag, info = solve(None, C[r], G, gr, bl, sense, **_DAQP_SETTINGS)
        except Exception:  # noqa: BLE001 - any failure: the problem is left to the LP route
            continue
        _tick("daqp")
        if flag == 1:
            X[r] = x
            Y[r] = info["lam"]
            ok[r] = True
    return X, Y, ok


def _removed_by_lps(G, g, AR, bound, with_y: bool = False):
    """Rows ``r`` proved ``max AR[r] . y <= bound[r]`` over ``G y <= g``: one DAQP LP for a row,
    whose multipliers are checked as a Farkas certificate (:func:`_farkas_ok`), and its optimal
    basis ``B`` (``d`` rows) tried at once on every row still open: ``y = G_B^-T a_r >= 0`` with
    ``g_B . y <= bound[r]`` proves row ``r`` without an LP (rows with nearby normals, such as the
    families of nearly parallel rows an invariant-set iteration leaves, share the basis).  The
    transfer stops paying when most tries fail (random normals), and is then left off.

    With many rows, a row's LP first runs on the ``_LOCAL_PER_DIM d + 2`` rows of ``G`` whose
    normals are nearest to its own (a certificate over a subset of the rows is one over all of
    them; DAQP's cost grows with the rows: about 12 us at 25 rows, 55 us at 80, 230 us at 560),
    and on all rows only when that does not prove it (the local multipliers' bound is only a
    filter here: every certificate is checked in full by :func:`_farkas_ok` at the end).
    ``with_y``: ``(proved, Y, X, asked, full)``: ``Y[r]`` the certificate of a proved row over
    ``G``; for the others, ``asked`` where the LP over all of ``G`` was asked of DAQP and ``full``
    where DAQP answered it (its point ``X[r]`` and multipliers ``Y[r]``, uncertified), so that the
    caller can finish that answer without asking DAQP the same LP again."""
    r, d = AR.shape
    proved = np.zeros(r, dtype=bool)
    X = np.zeros((r, d))
    asked = np.zeros(r, dtype=bool)
    full = np.zeros(r, dtype=bool)
    if _daqp_lps is None or r == 0 or G.shape[0] == 0:
        return (proved, np.zeros((r, G.shape[0])), X, asked, full) if with_y else proved
    m = G.shape[0]
    G = _daqp_array(G)
    g = _daqp_array(g)
    C = _daqp_array(-AR)
    bl, sense = _one_sided(m)  # shared, read-only by convention: never written here
    s_loc = _LOCAL_PER_DIM * d + 2
    near = None
    if m >= max(3 * s_loc, _LOCAL_MIN_ROWS):
        near = np.argpartition(-(AR @ G.T), s_loc - 1, axis=1)[:, :s_loc]  # (r, s_loc)
        bl_loc, sense_loc = bl[:s_loc], sense[:s_loc]
    solve = _daqp_lps.solve
    opened = np.ones(r, dtype=bool)
    Y = np.zeros((r, m))
    lp_done = np.zeros(r, dtype=bool)
    tries = wins = 0
    tol_a = _CERT_TOL * (1.0 + np.abs(AR).max(axis=1))
    for j in range(r):
        if not opened[j]:
            continue
        opened[j] = False
        lam = None
        if near is not None:
            nj = near[j]
            gj = g[nj]
            try:
                _, _, flag, info = solve(None, C[j], G[nj], gj, bl_loc, sense_loc, **_DAQP_SETTINGS)
            except Exception:  # noqa: BLE001 - the full LP below decides
                flag = 0
            _tick("daqp")
            if flag == 1 and float(info["lam"] @ gj) <= bound[j]:  # checked in full below
                lam = info["lam"]
                Y[j, nj] = lam
        if lam is None:
            asked[j] = True
            try:
                x, _, flag, info = solve(None, C[j], G, g, bl, sense, **_DAQP_SETTINGS)
            except Exception:  # noqa: BLE001 - the row is left to the LP route
                continue
            _tick("daqp")
            if flag != 1:
                continue
            Y[j] = info["lam"]
            X[j] = x
            full[j] = True
        lp_done[j] = True
        if tries >= 2 and 2 * wins < tries:
            continue  # the bases do not carry over here: one LP per row is cheaper
        S = (Y[j] > 0.0).nonzero()[0]
        if S.size != d:
            continue
        rest = opened.nonzero()[0]
        if rest.size < _TRANSFER_MIN_OPEN:
            continue
        tries += 1
        GS = G[S]
        try:
            Yt = np.linalg.solve(GS.T, AR[rest].T)  # (d, |rest|)
        except np.linalg.LinAlgError:
            continue
        Yp = np.maximum(Yt, 0.0)
        ok = ((Yt.min(axis=0) >= -_CERT_TOL) & (g[S] @ Yp <= bound[rest])
              & (np.abs(GS.T @ Yp - AR[rest].T).max(axis=0) <= tol_a[rest]))
        if ok.any():
            wins += 1
            done = rest[ok]
            proved[done] = True
            opened[done] = False
            if with_y:
                Y[np.ix_(done, S)] = Yp[:, ok].T
    if lp_done.any():
        proved[lp_done] = _farkas_ok(G, g, AR[lp_done], bound[lp_done], Y[lp_done])
    return (proved, Y, X, asked, full) if with_y else proved


def _farkas_ok(G, g, AR, bound, Y):
    """Rows ``r`` whose ``Y[r]`` proves ``max AR[r] . y <= bound[r]`` over ``G y <= g`` (Farkas:
    ``y >= -tol``, ``|G^T y - a| <= tol (1 + |a|)``, ``g . y+ <= bound``), all rows at once."""
    Yp = np.maximum(Y, 0.0)
    res = np.abs(Yp @ G - AR).max(axis=1)
    return ((Y.min(axis=1, initial=0.0) >= -_CERT_TOL) & (res <= _CERT_TOL * (1.0 + np.abs(AR).max(axis=1)))
            & (Yp @ g <= bound))


def _implied_together(G, g, thr, rows, Y, wit):
    """Rows of ``rows`` that may all be dropped at once: each is implied by the other rows to
    ``thr`` (DAQP's multipliers ``Y`` of its LP, own row raised by 1, checked as Farkas
    certificates: ``max G[j] . y <= g[j] + thr[j]`` over the system with row ``j`` at ``g[j] + 1``,
    hence over the other rows, since an interior point lies below row ``j``), by a certificate
    that leans only on rows already proved to stay (``wit``) -- so no later decision can take
    its support away, and of two (nearly) equal unproved rows neither goes here.

    Certificates that lean on other rows of the batch are composed first: with ``D`` the rows
    whose own certificates hold and ``Y = [Y_DD  Y_DN]`` their multipliers, substituting each
    row of ``D`` by its certificate gives ``Y_eff = (I - Y_DD)^-1 Y_DN`` over the other rows (a
    chain of nearly equal rows converging to a facet, as an MPI iteration leaves, resolves to
    that facet).  Whatever the algebra, a row goes only when its composed certificate passes
    the Farkas check itself and leans on proved rows only.  The rows left are decided one LP
    at a time by the caller."""
    if rows.size == 0:
        return rows
    Yp = np.maximum(Y, 0.0)
    u = np.arange(rows.size)
    own = Yp[u, rows]
    # (own row unused: its raised offset plays no part, and the certificate is one of the others)
    cert = (own == 0.0) & _farkas_ok(G, g, G[rows], g[rows] + thr[rows], Y)
    D, Yeff = rows[cert], Yp[cert]
    if D.size == 0:
        return D
    inD = np.zeros(G.shape[0], dtype=bool)
    inD[D] = True
    M = Yeff[:, D]  # zero diagonal (own multipliers are 0)
    if M.any():
        try:
            C = np.zeros_like(Yeff)
            C[:, ~inD] = np.linalg.solve(np.eye(D.size) - M, Yeff[:, ~inD])
            C[C < _ROUND_TOL] = 0.0  # rounding residue of the solve (checked below)
            Yeff = C
            ok = _farkas_ok(G, g, G[D], g[D] + thr[D], Yeff)
        except np.linalg.LinAlgError:  # a cycle of equal rows: the plain certificates (checked above)
            ok = np.ones(D.size, dtype=bool)
    else:
        ok = np.ones(D.size, dtype=bool)
    # a certificate may lean on proved rows only (a plain one leaning on a row of D fails here)
    return D[ok & ~np.any((Yeff > 0.0) & ~wit[None, :], axis=1)]


def _witness_ok(G, g, own, X, thr):
    """Rows ``r`` whose point ``X[r]`` satisfies every row of ``G y <= g`` but ``own[r]`` (to the
    certificate tolerance) and exceeds row ``own[r]`` by more than ``thr[r]``, all at once."""
    k = own.size
    V = X @ G.T - g  # (k, m)
    u = np.arange(k)
    above = V[u, own] > thr
    V[u, own] = -np.inf
    return above & (V.max(axis=1) <= _CERT_TOL * (1.0 + float(np.abs(g).max())))


def certified_minrep(Ar, br, y0, tol: Tolerance, slack=None):
    """Irredundant rows of the full-dimensional ``{y : Ar y <= br}`` (unit rows, ``y0`` interior).

    DAQP's ``minrep`` classifies the rows; every kept row is proved a facet (or at least not
    implied outright by the others) and every removed row proved redundant to the tolerance
    (module docstring).  Returns the sorted indices of the irredundant rows, or ``None`` when
    DAQP is missing, fails, or contradicts a certificate (the caller's own route decides then).
    ``slack = br - Ar @ y0`` may be passed when the caller has it.
    """
    try:
        if Ar.shape[0] < _ONE_THREAD_MIN_ROWS:
            return _certified_minrep(Ar, br, y0, tol, slack)
        with _one_blas_thread():
            return _certified_minrep(Ar, br, y0, tol, slack)
    except np.linalg.LinAlgError:  # a singular basis somewhere: the LP route decides
        return None


# from this many rows on, the certificates run with one BLAS thread: their matrix products are
# thin (inner dimension d <= ~10), and OpenBLAS's two threads turn them into waits on a shared
# machine (a 322 x 6 by 6 x 322 product: 0.14 ms on one thread, 0.8-30 ms on two at load 4-5;
# 1439 x 6 by 6 x 573: 3.7 ms against 11-15 ms; measured 2026-12-17 on the 2-core benchmark VM)
_ONE_THREAD_MIN_ROWS = 64
_BLAS = {"lock": threading.Lock(), "depth": 0, "saved": None, "libs": None}


def _blas_libs():
    """threadpoolctl's controllers of the loaded BLAS libraries (``[]`` without threadpoolctl)."""
    if _BLAS["libs"] is None:
        try:
            from threadpoolctl import ThreadpoolController

            _BLAS["libs"] = [c for c in ThreadpoolController().lib_controllers if c.user_api == "blas"]
        except Exception:  # noqa: BLE001 - threadpoolctl is optional (the ``sweep`` extra)
            _BLAS["libs"] = []
    return _BLAS["libs"]


@contextlib.contextmanager
def _one_blas_thread():
    """BLAS limited to one thread inside the block (with threadpoolctl installed; else a no-op).
    Nested and concurrent blocks share one limit, restored when the last one leaves."""
    libs = _blas_libs()
    if not libs:
        yield
        return
    with _BLAS["lock"]:
        if _BLAS["depth"] == 0:
            _BLAS["saved"] = [c.get_num_threads() for c in libs]
            for c in libs:
                c.set_num_threads(1)
        _BLAS["depth"] += 1
    try:
        yield
    finally:
        with _BLAS["lock"]:
            _BLAS["depth"] -= 1
            if _BLAS["depth"] == 0:
                for c, k in zip(libs, _BLAS["saved"]):
                    c.set_num_threads(k)


#: above this many rows the fast path is skipped: DAQP's minrep grows faster than linearly in the
#: rows (a Fourier-Motzkin system of 42335 rows in R³ took 32 s, where the vertex route of
#: ``minimal_hrep`` takes well under a second); the benchmark's 2000-row cases take 3-30 ms
MAX_ROWS = 4000


def _certified_minrep(Ar, br, y0, tol: Tolerance, slack=None):
    m, d = Ar.shape
    if _daqp is None or m == 0 or d == 0 or m > MAX_ROWS:
        return None
    A = _daqp_array(Ar)
    b = _daqp_array(br)
    try:
        red = np.asarray(_daqp.minrep(A, b))
    except Exception:  # noqa: BLE001 - any failure: the LP route decides
        return None
    if red.shape != (m,):
        return None
    if slack is None:
        slack = b - A @ y0
    if slack.min() <= 0.0:
        return None  # y0 is not interior
    kept = red == 0
    if d == 2:
        K = _certify_planar(A, b, kept, tol)
        if K is not None:
            return K
    out = _certify(A, b, y0, slack, tol, kept, repaired=False)
    for _ in range(_REPAIR_ROUNDS):
        if not isinstance(out, tuple):
            return out
        # DAQP removed rows that cut the set (the 10-D systems of the n = 8 sliding domains:
        # rows cutting by 1e-9..2e-6).  A repair round: those rows back among DAQP's kept ones,
        # and everything certified again; DAQP's verdict no longer counts in the tolerance band
        # (``repaired``), so the rule is the LP route's for every row, in one sequential pass over
        # the kept candidates as there
        kept = kept.copy()
        kept[out[1]] = True
        out = _certify(A, b, y0, slack, tol, kept, repaired=True)
    return None if isinstance(out, tuple) else out


def _neighbour_depths(Ao, bo):
    """For unit rows in angular order: how far each row lies beyond the point where its two
    neighbours meet (``inf`` where they are parallel or open up beyond it: without the row the
    set would be unbounded in a direction the row bounds), and those points (rows of ``Q``; NaN
    where the neighbours do not meet); ``None`` when some neighbours point within
    :data:`~invsets.tolerance.PLANAR_MIN_GAP` of the same direction (the meeting point would carry
    a rounding error of about ``eps / angle``, more than the tolerance)."""
    k = bo.size
    prv, nxt = np.arange(-1, k - 1), np.arange(1, k + 1)
    nxt[-1] = 0
    Ap, bp, An, bn = Ao[prv], bo[prv], Ao[nxt], bo[nxt]  # (index arrays: np.roll costs 5x more)
    det = Ap[:, 0] * An[:, 1] - Ap[:, 1] * An[:, 0]  # sin of the angle from row k - 1 to k + 1
    # neighbours nearly parallel *and alike* meet near the set at an inaccurate point (nearly
    # opposite ones, as a box's, leave the set unbounded without the row: a clear keep)
    if np.any((np.abs(det) <= PLANAR_MIN_GAP) & ((Ap * An).sum(axis=1) > 0.0)):
        return None
    meet = det > 0.0
    Q = np.full(Ao.shape, np.nan)
    dm = det[meet]
    Q[meet, 0] = (bp[meet] * An[meet, 1] - bn[meet] * Ap[meet, 1]) / dm
    Q[meet, 1] = (Ap[meet, 0] * bn[meet] - An[meet, 0] * bp[meet]) / dm
    depth = np.full(bo.shape, np.inf)
    depth[meet] = (Ao[meet] * Q[meet]).sum(axis=1) - bo[meet]
    return depth, Q, meet


#: rounds of the planar peeling in _certify_planar (each drops every other row of a run of rows
#: its neighbours imply, so a run of r rows takes about log2(r) rounds)
_PLANAR_ROUNDS = 64


def _certify_planar(A, b, kept, tol: Tolerance):
    """The certificates of :func:`_certify` for a polygon, by vertex arithmetic (no LP).

    The kept rows, in the angular order of their normals: a row whose two neighbours imply it
    (it lies at most ``tol.atol`` beyond the point where they meet, the maximum of the row over
    them) goes -- the rule of :func:`_certify` for kept rows, "implied by the rows still kept" --
    every other row of a run of such rows per round, so that each drop leans on neighbours that
    stay.  The rows left give the vertices (:func:`invsets.geometry.planar.polygon_vertices`,
    which proves ``conv(V) = P_K``); each of them stays with a witness, the point where its
    neighbours meet (checked against every other row), or because its neighbours do not meet;
    and every row removed (by DAQP or here) is checked on the vertices to ``tol.bound(b_j)``,
    the rule of the LP route.  Anything else returns ``None`` and the general certificates
    decide."""
    K = kept.nonzero()[0]
    if K.size < 3:
        return None
    ang = np.arctan2(A[K, 1], A[K, 0])
    idx = K[np.argsort(ang)]  # the kept rows in angular order
    Ao, bo = A[idx], b[idx]
    dropped = []
    for _ in range(_PLANAR_ROUNDS):
        if idx.size < 3:
            return None
        nd = _neighbour_depths(Ao, bo)
        if nd is None:
            return None
        depth, Q, meet = nd
        low = depth <= np.maximum(tol.atol, _ROUND_TOL * (1.0 + np.abs(bo)))
        if not low.any():
            break
        if low.all():
            return None
        # start the cycle at a row that stays, then drop the rows at even places of each run
        s0 = int(np.argmin(low))
        if s0:
            rot = np.r_[s0:idx.size, 0:s0]
            idx, Ao, bo, low = idx[rot], Ao[rot], bo[rot], low[rot]
        start = low & ~np.r_[False, low[:-1]]
        firsts = np.flatnonzero(start)
        run = np.cumsum(start) - 1
        pos = np.arange(idx.size) - firsts[np.maximum(run, 0)]
        take = low & (pos % 2 == 0)
        dropped.append(idx[take])
        idx, Ao, bo = idx[~take], Ao[~take], bo[~take]
    else:
        return None
    V = polygon_vertices(Ao, bo)
    if V is None:
        return None
    # witnesses of the rows left: the neighbours' meeting point satisfies every other row (to the
    # certificate tolerance, relative to its size: far points of nearly parallel neighbours round
    # more), so the row's depth there is its maximum without it
    rows = meet.nonzero()[0]
    if rows.size:
        S = Q[rows] @ Ao.T
        S -= bo
        S[np.arange(rows.size), rows] = -np.inf
        feas = _CERT_TOL * (1.0 + float(np.abs(bo).max()) + np.abs(Q[rows]).max(axis=1))
        if not np.all(S.max(axis=1) <= feas):
            return None
    R = np.concatenate([(~kept).nonzero()[0]] + dropped)
    if R.size:
        M = V @ A[R].T
        M -= b[R]  # in place (planar.py: a second large temporary costs page faults)
        if np.any(M.max(axis=0) > tol.bound(b[R])):
            return None  # a removed row cuts P_K (or nearly): the general route decides
    return np.sort(idx)


#: from this dimension on the removed rows are certified before the kept ones (_certify): DAQP's
#: classification removed cutting rows in 10 of the 17 final sets of 7-10 dimensions among the
#: sliding domains of benchmarks/invsets.py (1 of 17 below), and a repair round redid the kept
#: rows' certificates (measured 2026-12-24)
_EARLY_REMOVED_DIM = 7

#: repair rounds of a DAQP classification that removed cutting rows (each puts them back; on the
#: benchmark's 8- and 10-D sliding domains one or two rounds settle it, measured 2026-12-24)
_REPAIR_ROUNDS = 3


def _certify(A, b, y0, slack, tol: Tolerance, kept, repaired: bool):
    """Certificates for the classification ``kept`` (module docstring): the certified kept
    rows, ``None`` when the route cannot decide, or ``(K, cutting)`` when removed rows
    ``cutting`` (indices into ``A``) cut ``P_K`` (a wrong classification)."""
    d = A.shape[1]
    K = kept.nonzero()[0]
    R = (~kept).nonzero()[0]
    if K.size == 0:
        return None
    AK, bK, sK = A[K], b[K], slack[K]
    iters = 2 * d + _DUAL_ITERS_EXTRA
    # a kept row goes only when the others imply it to the absolute tolerance (value <= b_j +
    # tol.atol, and at least to rounding); in the rest of the band DAQP's verdict stands.  After a
    # repair the verdict is in doubt, and the rule is that of removed rows (tol.bound(b_j))
    if repaired:
        tK = np.maximum(tol.bound(bK), _ROUND_TOL * (1.0 + np.abs(bK)))
    elif _ROUND_TOL * (1.0 + float(np.abs(bK).max())) <= tol.atol:
        tK = np.full(K.size, float(tol.atol))  # the usual case: the same threshold for every row
    else:
        tK = np.maximum(tol.atol, _ROUND_TOL * (1.0 + np.abs(bK)))
    if R.size:
        AR = A[R]
        bR = b[R] + tol.bound(b[R])  # the rule of the LP route: redundant to tol.bound(b_j)
    early = None
    if R.size and not repaired and d >= _EARLY_REMOVED_DIM:
        # the removed rows first, against every kept row: DAQP removes rows that cut the set in
        # these dimensions (the 8- and 10-D sliding domains), and a repair round needs nothing
        # of the kept rows' certificates, which cost most here
        early = _removed_rows(AK, bK, AR, bR, y0, iters)
        if early is None:
            return None
        if isinstance(early[0], str):
            return K, R[early[1]]
    wit, hb, tb = _kept_witnessed(AK, sK, tK, blocks=True)
    if not wit.all():
        todo = (~wit).nonzero()[0]
        if _walk_pays(todo.size, K.size):
            wit |= _walked_witnesses(AK, bK, y0, tK, todo, hb[todo], tb[todo])
    gone = np.zeros(0, dtype=int)  # kept rows shown implied together by their LP certificates
    asked = None  # (rows, X, Y, ok): DAQP's answers to their LPs over all kept rows (own row raised)
    if not wit.all():
        todo = (~wit).nonzero()[0]
        implied = np.zeros(K.size, dtype=bool)  # DAQP's verdict in doubt: decided one by one below
        if _batch_pays(todo.size, K.size, d):
            # max a_j y over K with row j raised by 1: an optimum above b_j + thr is a witness
            proved, above, X = _batched_dual_simplex(AK, bK, AK[todo], bK[todo] + tK[todo], y0, iters, own=todo)
            implied[todo[proved]] = True
            if np.any(above):
                ja = todo[above]
                wit[ja[_witness_ok(AK, bK, ja, X[above], tK[ja])]] = True
            todo = (~wit & ~implied).nonzero()[0]
        if todo.size:
            # the same LP for each row left, one DAQP call each; the optima are checked as witnesses
            X, Y, ok = _row_lps(AK, bK, AK[todo], own=todo)
            jo = todo[ok]
            wit[jo[_witness_ok(AK, bK, jo, X[ok], tK[jo])]] = True
            left = ok & ~wit[todo]
            gone = _implied_together(AK, bK, tK, todo[left], Y[left], wit)
            asked = (todo, X, Y, ok)
    keep = np.ones(K.size, dtype=bool)
    keep[gone] = False
    if not (wit | ~keep).all():
        # one certified LP each, against the rows still kept: of two (nearly) equal rows only one
        # may go (one warm-started model for all of them); until a row goes, a row's LP is the one
        # DAQP answered above, and that answer is finished instead of asking DAQP again
        lps = RowLPs(AK, bK)
        same = gone.size == 0
        answers = {}
        if asked is not None:
            rows, X, Y, ok = asked
            answers = {int(j): (X[r], Y[r]) for r, j in enumerate(rows) if ok[r]}
        for i in (~keep).nonzero()[0]:
            lps.drop(i)
        for i in (~wit & keep).nonzero()[0]:
            value, x, _ = lps.max(AK[i], raise_row=i, answer=answers.get(int(i)) if same else None)
            if x is None:
                return None
            if value <= bK[i] + tK[i]:
                keep[i] = False  # DAQP kept a row that the rest implies
                lps.drop(i)
                same = False
    if R.size == 0:
        return K[keep]
    if early is not None:
        # the certificates of the early pass hold over the rows still kept unless they lean on
        # a row dropped since; those rows are decided again
        proved, Y = early
        if not keep.all():
            proved = proved & Y.any(axis=1) & ~np.any(Y[:, ~keep] > 0.0, axis=1)
    else:
        proved = np.zeros(R.size, dtype=bool)
    K, AK, bK = K[keep], AK[keep], bK[keep]
    if proved.all():
        return K
    todo = (~proved).nonzero()[0]
    out = _removed_rows(AK, bK, AR[todo], bR[todo], y0, iters)
    if out is None:
        return None
    if isinstance(out[0], str):
        return K, R[todo[out[1]]]
    return K  # increasing: K is a subsequence of the sorted nonzero() indices


def _removed_rows(AK, bK, AR, bR, y0, iters):
    """The removed rows' certificates over ``P_K = {y : AK y <= bK}`` (module docstring): ``None``
    when an LP fails, ``("cut", rows)`` when some of them cut ``P_K`` (beyond ``bR``), else
    ``(proved, Y)`` with every row proved and ``Y[r]`` its Farkas certificate over ``AK`` (a zero
    row where the batched dual simplex method proved it: its certificates are not kept)."""
    k, d = AK.shape
    r = AR.shape[0]
    Y = np.zeros((r, k))
    X = np.zeros((r, d))
    asked = np.zeros(r, dtype=bool)
    full = np.zeros(r, dtype=bool)
    if _batch_pays(r, k, d):
        # a box around P_K, from 2 d certified LPs: valid rows, so a certificate may use them,
        # and a start closer to the optimum than a big box (d pivots fewer; 1.4-3x faster than
        # the big box on the 2000-row benchmark rows, measured, also with 1600 kept rows)
        # (one DAQP call per direction; each bound is the dual bound b_K . y of a checked
        # Farkas certificate, so it holds whatever DAQP's primal answer)
        E = np.vstack([np.eye(d), -np.eye(d)])
        _, YE, ok = _row_lps(AK, bK, E)
        ok[ok] = _farkas_ok(AK, bK, E[ok], np.full(int(ok.sum()), np.inf), YE[ok])
        if not ok.all():
            return None
        ub = np.maximum(YE, 0.0) @ bK
        hi, lo = ub[:d], -ub[d:]
        pad = _CERT_TOL * (1.0 + np.maximum(np.abs(hi), np.abs(lo)))
        proved, above, _ = _batched_dual_simplex(AK, bK, AR, bR, y0, iters, box_bounds=(hi + pad, lo - pad))
        if np.any(above):
            return "cut", above.nonzero()[0]  # removed rows above their bound: back among the kept ones
        rest = (~proved).nonzero()[0]
        if rest.size:
            # one DAQP LP each; its multipliers are checked as Farkas certificates
            pr, Y[rest], X[rest], asked[rest], full[rest] = _removed_by_lps(
                AK, bK, AR[rest], bR[rest], with_y=True)
            proved[rest[pr]] = True
    else:
        proved, Y, X, asked, full = _removed_by_lps(AK, bK, AR, bR, with_y=True)
    if not proved.all():
        cutting = []
        lps = RowLPs(AK, bK)
        for i in (~proved).nonzero()[0]:
            # where DAQP answered this very LP (its multipliers did not prove the row), that answer:
            # its optimum if certified (the row cuts), else finished as RowLPs finishes one -- DAQP
            # is not asked the same LP again
            value, x, y = (lps.max(AR[i], answer=(X[i], Y[i])) if full[i]
                           else lps.max(AR[i], daqp=not asked[i]))
            if x is None:
                return None  # the LP failed: the caller's route decides
            if value > bR[i]:
                cutting.append(i)  # DAQP removed a row that cuts the set
            else:
                # a certified optimum at most bR: y is a Farkas certificate over AK (scipy's
                # HiGHS, the last fallback, gives none: the row keeps no certificate)
                Y[i] = 0.0 if y is None else y
        if cutting:
            return "cut", np.array(cutting)
    return np.ones(r, dtype=bool), Y
