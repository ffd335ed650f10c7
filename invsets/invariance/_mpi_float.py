"""The floating-point engine of :func:`~invsets.invariance.mpi.max_positive_invariant`:
Gilbert-Tan with pruning, witnesses and mirror pairs (module docstring of
:mod:`invsets.invariance.mpi`, ``docs/theory.md`` section 2)."""

from __future__ import annotations

import numpy as np

from ..geometry.lp import count_lps, max_linear, max_linear_many, warm_highspy_preferred
from ..geometry.polytope import Polytope
from ..geometry.redundancy import _chebyshev, central_partners, minimal_hrep
from ..geometry.support_oracle import SupportOracle
from ..tolerance import EXACT_INVARIANCE_SLACK, as_tolerance
from ._exactness import NearRows, clear_margin
from ._mpi_info import InvariantSetInfo
from ._spectral import steady_state_projector


def _constraint_rows(X: Polytope):
    can = X._canon()
    if can.empty:
        return None, None
    F = np.vstack([can.A, can.Ae, -can.Ae])
    f = np.concatenate([can.b, can.be, -can.be])
    return F, f


def _equilibrium_in(A, c, G, g):
    """A fixed point ``x = A x + c`` inside ``{G x <= g}``, or None.

    A fixed point in ``X`` lies in every iterate of the MPI iteration (and in the
    MPI set), so it can serve as the common origin of the witness rays."""
    n = A.shape[0]
    if not c.any():  # linear dynamics: the origin is a fixed point
        return np.zeros(n) if np.all(g >= -1e-12) else None
    M = np.eye(n) - A
    x, *_ = np.linalg.lstsq(M, c, rcond=None)
    if np.linalg.norm(M @ x - c) > 1e-10 * (1.0 + np.linalg.norm(c)):
        return None
    return x if np.all(G @ x <= g + 1e-12) else None


def _symmetry(A, c, F, G, g):
    """Mirror map of the constraint rows when every iterate is centrally symmetric, else (None, None).

    If ``{G x <= g}`` (the rows ``F`` of ``X`` first, then any invariant rows) is symmetric about
    a fixed point ``s = A s + c``, then so is every iterate, because ``x -> 2 s - x`` commutes with
    the dynamics: ``A (2 s - x) + c = 2 s - (A x + c)``.  The successor of a row's mirror is then
    the mirror of its successor, which cuts by the same amount (symmetric boxes and norms under
    linear dynamics, the usual case).  Returns ``(mirror, s)`` with ``mirror[j]`` the mirror of
    row ``j`` of ``F``."""
    pairs = central_partners(G, g)
    if pairs is None:
        return None, None
    partner, s = pairs
    nF = F.shape[0]
    if np.any(partner[:nF] >= nF):
        return None, None
    if np.abs(A @ s + c - s).max() > 1e-10 * (1.0 + float(np.abs(s).max())):
        return None, None
    return partner[:nF], s


def _ray_points(G, g, x0, D):
    """Points where the rays ``x0 + t d`` (columns of ``D``) leave ``{G x <= g}`` (rows of the result)."""
    GD = G @ D
    slack = np.maximum(g - G @ x0, 0.0)
    # slack / GD where GD > 1e-12, inf elsewhere (divided only where it is kept: no warnings)
    T = np.divide(slack[:, None], GD, out=np.full(GD.shape, np.inf), where=GD > 1e-12)
    t = T.min(axis=0)
    ok = np.isfinite(t)
    return x0 + (D[:, ok] * t[ok]).T


def _mpi_float(A, X, c, tol, max_iter, contraction, unit, ev_all, unstable=(), prog=None):
    """Floating-point Gilbert-Tan iteration with pruning and witnesses (see :func:`max_positive_invariant`)."""
    n = A.shape[0]

    def empty(k, n_lps=0, history=()):
        return Polytope.empty(n), InvariantSetInfo(True, "empty", k, 0.0, unit, n_lps, tuple(history), tol,
                                                   contraction, unstable_eigenvalues=unstable)

    F, f = _constraint_rows(X)
    if F is None:
        return empty(0)
    nrm = np.linalg.norm(F, axis=1)
    F, f = F / nrm[:, None], f / nrm
    G, g = F.copy(), f.copy()
    if contraction is not None:
        Pi = steady_state_projector(A)
        if np.any(Pi != 0):
            T = F @ Pi
            tn = np.linalg.norm(T, axis=1)
            ok = tn > 1e-12
            if np.any(contraction * f[~ok] < 0):
                return empty(0)
            G = np.vstack([G, T[ok] / tn[ok, None]])
            g = np.concatenate([g, contraction * f[ok] / tn[ok]])
    # origin of the witness rays: a fixed point in X (it is in every iterate), else the
    # Chebyshev centre of the current iterate, recomputed when a new row cuts it off
    x0 = _equilibrium_in(A, c, G, g)
    fixed_origin = x0 is not None
    mirror, centre = _symmetry(A, c, F, G, g)
    Ainv = None  # A^+, for the preimages of the witnesses (from the second step on)
    rng = np.random.Generator(np.random.PCG64(20171))  # = default_rng(20171), half the set-up cost
    # warm-started HiGHS models, for LPs DAQP does not take (lp.warm_highspy_preferred); built on
    # first use from the rows of that moment (the same rows it would have gained step by step)
    oracle = None
    alive = np.arange(F.shape[0])  # rows j of F whose successors F A^k are still candidates
    wit = None  # per alive row: the point of the previous iterate that its last row cut off
    pool = np.zeros((0, n))  # maximisers of earlier LPs that lie in the current iterate
    Mk = np.eye(n)
    ck = np.zeros(n)
    history = []
    final = None  # the last iterate as a Polytope, when the exactness check below built it
    grown = False  # whether a row was added to (or removed from) the rows of X
    # candidate rows dropped without a clear margin, for the exactness check at the stop (the
    # contraction rows are no candidates' rows: with them the record proves nothing)
    near = NearRows(tol, usable=G.shape[0] == F.shape[0])
    last_reduced = G.shape[0]
    reason, k = "max_iter", 0
    pruned_viol = -np.inf  # largest violation of a row dropped as redundant: the invariance defect
    step_cut = np.inf
    with count_lps() as counter:
        for k in range(1, max_iter + 1):
            ck = A @ ck + c
            Mk = A @ Mk
            Fa = F[alive]
            cand = Fa @ Mk
            off = f[alive] - Fa @ ck
            cn = np.sqrt(np.einsum("ij,ij->i", cand, cand))  # row norms (np.linalg.norm: 3x the cost)
            zero = cn <= 1e-14
            zany = bool(zero.any())
            if zany:
                if np.any(off[zero] < -tol):
                    reason = "empty"
                    break
                # constant rows 0 <= off: satisfied (within tol), never cut again
                pruned_viol = max(pruned_viol, float(np.max(-off[zero])))
                near.constant_rows(off[zero])
                cn[zero] = 1.0
            cand, off = cand / cn[:, None], off / cn
            if not fixed_origin and (x0 is None or np.any(G @ x0 > g)):
                x0, _ = _chebyshev(G, g)
                if x0 is None:
                    reason = "empty"
                    break
            # 1. witnesses, no LP: points of the current iterate beyond a candidate row prove that it
            #    cuts.  Rays from x0 along the candidate normals, towards the preimages A^+(w - c) of
            #    the points w the row's predecessor cut off (A^+(w - c) is mapped onto w, which lies in
            #    the previous iterate), and along a few random directions; plus earlier LP maximisers.
            dirs = [cand.T, rng.standard_normal((n, 2 * n))]
            if wit is not None:
                if Ainv is None:
                    # only a heuristic for witness directions (every witness is checked): the
                    # inverse where it exists (a quarter of the cost of the SVD of pinv)
                    try:
                        Ainv = np.linalg.inv(A)
                    except np.linalg.LinAlgError:
                        Ainv = None
                    if Ainv is None or not np.all(np.isfinite(Ainv)) or np.abs(Ainv).max() > 1e12:
                        Ainv = np.linalg.pinv(A)
                dw = (wit - x0).T
                pre = ((wit - c) @ Ainv.T - x0).T
                sc = 0.05 * np.sqrt(np.einsum("ij,ij->j", dw, dw))
                dirs += [pre, dw, dw + sc * rng.standard_normal(dw.shape), dw + sc * rng.standard_normal(dw.shape)]
            W = np.concatenate([pool, _ray_points(G, g, x0, np.concatenate(dirs, axis=1))])
            if mirror is not None:
                W = np.concatenate([W, 2 * centre - W])
            vals = W @ cand.T
            best = np.argmax(vals, axis=0)
            cut = vals[best, np.arange(cand.shape[0])] - off
            add = (cut > tol) & ~zero if zany else cut > tol
            new_wit = W[best]
            # 2. one LP for each candidate no witness decided; in a centrally symmetric iteration
            #    the mirror of a decided row gets the same cut and the mirrored maximiser
            new_pts = []
            if mirror is not None:
                pos = np.full(F.shape[0], -1)
                pos[alive] = np.arange(alive.size)
                mate = pos[mirror[alive]]  # position of each candidate's mirror (-1: not a candidate)
                add |= (mate >= 0) & add[np.maximum(mate, 0)]
                by_lp = {}
            warm = warm_highspy_preferred(n, G.shape[0])  # G is fixed during the step's LPs
            if warm and oracle is None:
                oracle = SupportOracle(G, g)
            todo = np.flatnonzero(~add & ~zero if zany else ~add).tolist()
            answers = None
            if not warm and len(todo) >= _BATCH_LPS:
                # the step's LPs all run over the same rows G: one batch (the DAQP calls in one
                # loop, their certificates checked together), in the order of the loop below;
                # a row whose mirror comes first in that order takes its mirror's LP instead
                keys = [int(alive[i]) for i in todo]
                if mirror is not None:
                    seen = set()
                    first = []
                    for key in keys:  # (seen: the keys that get an LP, as by_lp below)
                        first.append(int(mirror[key]) not in seen)
                        if first[-1]:
                            seen.add(key)
                else:
                    first = [True] * len(keys)
                rows = [i for i, f in zip(todo, first) if f]
                if len(rows) >= _BATCH_LPS:
                    answers = dict(zip(rows, max_linear_many(cand[rows], G, g)))
            for i in todo:
                key = int(alive[i])
                derived = mirror is not None and int(mirror[key]) in by_lp
                if derived:
                    val, xm = by_lp[int(mirror[key])]
                    val, x = val - off[int(mate[i])] + off[i], (None if xm is None else 2 * centre - xm)
                else:
                    if warm:
                        val, x = oracle.max(cand[i], key)
                    elif answers is not None:
                        val, x = answers[i]
                    else:
                        val, x = max_linear(cand[i], G, g)
                    if mirror is not None:
                        by_lp[key] = (val, x)
                if val == -np.inf:
                    reason = "empty"
                    break
                cut[i] = val - off[i]
                if cut[i] > tol:
                    add[i] = True
                    if x is not None:
                        new_wit[i] = x
                else:
                    pruned_viol = max(pruned_viol, float(cut[i]))  # redundant for good (see docstring)
                    if not derived:
                        # (a row whose value came from its mirror's LP has its mirror's cut: the
                        # symmetric final set holds one exactly when it holds the other)
                        near.dropped(cand[i], off[i], cut[i], cn[i])
                    if oracle is not None:
                        oracle.drop(key)
                if x is not None:
                    new_pts.append(x)
            if reason == "empty":
                break
            step_cut = float(np.max(cut[~zero], initial=-np.inf)) if zany else float(cut.max(initial=-np.inf))
            if new_pts:
                pool = np.vstack([pool, np.array(new_pts)])
            Gn, gn = cand[add], off[add]
            grown |= Gn.shape[0] > 0
            G = np.concatenate([G, Gn])
            g = np.concatenate([g, gn])
            if oracle is not None:
                oracle.add_rows(Gn, gn)
            if pool.shape[0] and Gn.shape[0]:
                pool = pool[np.all(pool @ Gn.T <= gn + 1e-9, axis=1)][-_POOL:]
            alive, wit = alive[add], new_wit[add]
            if G.shape[0] > max(4 * last_reduced, _REDUCE_ROWS):
                # redundant rows only enlarge the LPs: drop them now and then
                red = minimal_hrep(G, g, np.zeros((0, n)), np.zeros(0), as_tolerance(None))
                if red.empty:
                    reason = "empty"
                    break
                G, g = red.A, red.b
                if red.Ae.shape[0]:
                    near.give_up()  # equality rows of the reduced form are no candidates' rows
                    G = np.vstack([G, red.Ae, -red.Ae])
                    g = np.concatenate([g, red.be, -red.be])
                last_reduced = G.shape[0]
                oracle = None  # rebuilt from the reduced rows on its next use
            history.append(G.shape[0])
            if prog is not None:
                prog.step(k, G.shape[0], alive.size)
            if alive.size == 0:
                # an exact stop is claimed only where the theory allows one: with an eigenvalue of
                # modulus >= 1 and no contraction the set is in general not finitely determined, and a
                # row that cuts "nothing" in floating point is an artefact of nearly parallel rows.
                # Rows dropped with a clear margin (every cut < -clear_margin(tol)) are no such artefact:
                # their successors stay redundant with that margin (module docstring), so the stop is
                # exact whatever the eigenvalues (e.g. an invariant strip along an unstable direction)
                exact_possible = not (unit or unstable) or (contraction is not None and np.all(
                    (np.abs(np.abs(ev_all) - 1) > 1e-9) | (np.abs(ev_all - 1) <= 1e-7)))
                exact_possible |= pruned_viol < -clear_margin(tol)
                if pruned_viol <= 1e-10 and not exact_possible:
                    # the set may still be exactly invariant (e.g. X itself): the rows dropped without
                    # a clear margin hold on it by tight LP certificates, or else (in low dimension)
                    # its vertices decide
                    exact_possible = near.hold(G, g)
                    if not exact_possible and n <= _VERTEX_CHECK_DIM:
                        final = _iterate(X, G, g, grown)
                        exact_possible = _vertex_violation(A, c, G, g, final) <= EXACT_INVARIANCE_SLACK
                reason = "finitely determined" if pruned_viol <= 1e-10 and exact_possible else "tolerance"
                break
        n_lps = counter.total
    if reason == "empty":
        _check_not_spuriously_empty(A, c, F, f, G, g, k)
        return empty(k, n_lps, history)
    # one Polytope for the vertex check and the minimal form: its canonical rows and vertices are
    # computed once and carried over to the result
    O = (final if final is not None else _iterate(X, G, g, grown)).minimal()
    maxviol = step_cut if reason == "max_iter" else pruned_viol
    inf = InvariantSetInfo(reason != "max_iter", reason, k, float(maxviol), unit, n_lps, tuple(history),
                           tol, contraction, unstable_eigenvalues=unstable)
    return O, inf


def _iterate(X, G, g, grown):
    """The current iterate ``{G x <= g}`` as a Polytope: ``X``'s canonical form itself when no row
    was added (``G`` holds ``X``'s canonical rows, equalities as two rows: ``X`` is invariant),
    so that its canonical form and vertices are not computed a second time."""
    can = X._canon()
    if not grown and G.shape[0] == can.A.shape[0] + 2 * can.Ae.shape[0]:
        return X.minimal()
    return Polytope._from_h(G, g)


_POOL = 200  # earlier LP maximisers kept as witnesses
# a step's LPs go to lp.max_linear_many from this many on (40 rows in 5 variables: 4 LPs 86 us
# batched against 135 us one by one, 2 LPs 80 against 68 us; AMD EPYC, 2026-12-24)
_BATCH_LPS = 4
# redundant rows are removed during the iteration only beyond this many rows (and 4x the rows
# after the previous removal).  A removal costs about as much as the final minimal form, and
# highspy's LPs grow slowly with the row count: 200 made the 8-state sliding domains of
# benchmarks/invsets.py 1.4-2.4x slower than 800 (e.g. MIMO n=8 𝒮̄ 166 ms vs 69-75 ms), while
# slowly converging 5-8-state MPI sets with 200-400 facets took about the same time either way
# (Intel Xeon, 2026-12-15).
_REDUCE_ROWS = 800


#: the exactness check of a stop without a clear margin (the end of the iteration) by the final
#: set's vertices runs up to this dimension (each successor row may exceed its offset by
#: EXACT_INVARIANCE_SLACK there); the check by LPs (_exactness.NearRows) runs in any dimension
_VERTEX_CHECK_DIM = 4


def _vertex_violation(A, c, G, g, P=None) -> float:
    """Largest ``G (A v + c) - g`` over the vertices ``v`` of ``{G x <= g}`` (inf if unbounded);
    ``P``: that set as a Polytope, when the caller has one (its vertices are then cached on it)."""
    if P is None:
        P = Polytope._from_h(G, g)
    try:
        V = P.vertices
    except Exception:  # noqa: BLE001 - unbounded or enumeration failure: no exactness claim
        return np.inf
    if V.shape[0] == 0:
        return np.inf
    return float(np.max((V @ A.T + c) @ G.T - g))


def _check_not_spuriously_empty(A, c, F, f, G, g, k):
    """An equilibrium inside all constraints proves the MPI set non-empty: then an LP lied."""
    from ..errors import SolverError

    xe = _equilibrium_in(A, c, np.vstack([F, G]), np.concatenate([f, g]) + 1e-9)
    if xe is not None:
        raise SolverError(
            f"max_positive_invariant: the LPs reported an empty set at step {k}, but the equilibrium "
            f"{np.round(xe, 6).tolist()} satisfies every constraint; this is a numerical failure, not an "
            "empty set.  Rescale the problem, or use exact=True (with contraction=λ<1 when A has "
            "eigenvalues of modulus 1)"
        )
