"""Robust invariant sets of ``x+ = A x + c + w`` with a bounded polytopic disturbance ``w in W``.

Three objects of tube MPC and robust constraint handling:

* :func:`max_robust_positive_invariant`: the maximal robust positive invariant
  (MRPI) set ``O_inf(W)``, the initial states whose trajectories stay in ``X``
  for every disturbance sequence in ``W`` (Kolmanovsky & Gilbert, "Theory and
  computation of disturbance invariant sets for discrete-time linear systems",
  Mathematical Problems in Engineering 4(4), 1998);
* :func:`min_robust_invariant_outer`: an outer ε-approximation of the minimal
  robust positive invariant (mRPI) set ``F_inf = A^0 W ⊕ A W ⊕ A^2 W ⊕ ...``
  (Raković, Kerrigan, Kouramas & Mayne, "Invariant approximations of the
  minimal robust positively invariant set", IEEE TAC 50(3), 2005);
* :func:`robust_pre_set`: the robust one-step pre-set
  ``{x in X : exists u in U, A x + B u + w in T for all w in W}``.

``W`` is any non-empty polytope in ``R^n``: it need not contain the origin,
except for the mRPI approximation, whose construction scales ``W`` (see there).
Every support function of ``W`` is evaluated on its vertices:
``h_W(d) = max_v d·v``.  The derivations, the pruning argument and a worked
example are in ``docs/robust.md``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .._validate import choice, positive_float, positive_int
from ..errors import (
    ArgumentTypeError,
    AssumptionError,
    DimensionError,
    EmptySetError,
    NonFiniteError,
    NotConvergedError,
    UnboundedSetError,
)
from ..geometry.lp import count_lps, max_linear
from ..geometry.polytope import Polytope
from ..geometry.projection import PROJECTION_METHODS
from ..progress import reporter
from ..tolerance import EXACT_INVARIANCE_SLACK
from ._exactness import NearRows, clear_margin
from ._mpi_float import _VERTEX_CHECK_DIM
from .controllable import pre_set
from .mpi import FiniteDeterminationWarning, _constraint_rows, _fmt_eigs, _marginal_and_unstable

__all__ = [
    "max_robust_positive_invariant",
    "RobustInvariantSetInfo",
    "min_robust_invariant_outer",
    "MinimalRPIInfo",
    "robust_pre_set",
]

# a row whose successor r A has norm <= _ZERO_ROW * (1 + |A|) relative to the unit row r is the zero row
_ZERO_ROW = 1e-13
# a stop is "finitely determined" only when no dropped row cut the set by more than this
_EXACT_CUT = 1e-10
# earlier LP maximisers kept as witnesses of cuts
_POOL = 200
# redundancy removal inside the iteration: beyond this many rows and 4x the rows of the last one
_REDUCE_ROWS = 800


@dataclass(frozen=True)
class RobustInvariantSetInfo:
    """Diagnostics of :func:`max_robust_positive_invariant`.

    Attributes
    ----------
    converged : bool
        The stopping test was met (possibly only up to ``tol``), or the set is empty.
    reason : str
        ``"finitely determined"`` (no row dropped as redundant cut the set by
        more than ``1e-10``), ``"tolerance"`` (some cut by at most ``tol``),
        ``"empty"`` (the tightened constraints are infeasible), or ``"max_iter"``.
    iterations : int
        Steps ``k = 1, 2, ...`` run, the step that finds nothing left to add
        included: a finitely determined stop at step ``k`` has ``O_{k-1} = O_k``
        (:attr:`determinedness_index` ``= k - 1``).
    max_violation : float
        When converged: the largest cut of a row dropped as redundant (``<= tol``;
        negative, ``-d``, when every dropped row was redundant with a margin of at
        least ``d``).  With ``reason == "max_iter"``: the largest cut of the last step.
    n_lps : int
        LPs solved.
    unit_eigenvalues, unstable_eigenvalues : tuple of complex
        Eigenvalues of ``A`` of modulus 1 (within ``1e-9``) and ``> 1 + 1e-9``.
    facets_per_iteration : tuple of int
        Number of rows of the iterate after each step.
    tol : float
        As passed.
    """

    converged: bool
    reason: str
    iterations: int
    max_violation: float
    n_lps: int
    unit_eigenvalues: tuple = ()
    unstable_eigenvalues: tuple = ()
    facets_per_iteration: tuple = field(default=(), repr=False)
    tol: float = 0.0

    @property
    def exactly_invariant(self) -> bool:
        """True when the iteration stopped without using the tolerance."""
        return self.reason == "finitely determined"

    @property
    def determinedness_index(self) -> int | None:
        """``iterations - 1`` when ``reason == "finitely determined"``, else ``None``."""
        return self.iterations - 1 if self.reason == "finitely determined" else None


# -- validation ------------------------------------------------------------------------------
def _matrix_A(A, fn):
    try:
        A = np.atleast_2d(np.asarray(A, dtype=float))
    except (TypeError, ValueError):
        raise DimensionError(f"{fn}: A must be a square numeric matrix") from None
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] == 0:
        raise DimensionError(f"{fn}: A must be a square matrix, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise NonFiniteError(f"{fn}: A contains NaN or inf")
    return A


def _set_in(P, name, n, fn):
    if not isinstance(P, Polytope):
        raise ArgumentTypeError(f"{fn}: {name} must be a Polytope, got {type(P).__name__}")
    if P.n != n:
        raise DimensionError(f"{fn}: {name} lives in R^{P.n} but A is {n}x{n}")
    return P


def _disturbance(W, n, fn):
    """Validated ``W`` and its vertices (rows)."""
    _set_in(W, "W", n, fn)
    if W.is_empty:
        raise EmptySetError(f"{fn}: the disturbance set W is empty")
    if not W.is_bounded:
        raise UnboundedSetError(f"{fn}: the disturbance set W must be bounded (a polytope)")
    V = np.asarray(W.vertices, dtype=float)
    if V.shape[0] == 0:  # pragma: no cover - a non-empty bounded set has a vertex
        raise EmptySetError(f"{fn}: the disturbance set W has no vertices")
    return V


def _offset(c, n, fn):
    if c is None:
        return np.zeros(n)
    try:
        c = np.asarray(c, dtype=float).ravel()
    except (TypeError, ValueError):
        raise DimensionError(f"{fn}: c must be a numeric vector of length {n}") from None
    if c.shape != (n,):
        raise DimensionError(f"{fn}: c must have length {n}, got shape {c.shape}")
    if not np.all(np.isfinite(c)):
        raise NonFiniteError(f"{fn}: c contains NaN or inf")
    return c


def _support_rows(D, V):
    """``h_W(d)`` for every row ``d`` of ``D``, with ``W = conv(rows of V)``."""
    return np.max(D @ V.T, axis=1)


def _eigen_split(A):
    ev = np.linalg.eigvals(A)
    unit, unstable = _marginal_and_unstable(ev)
    return ev, unit, unstable


def max_robust_positive_invariant(A, X: Polytope, W: Polytope, c=None, *, tol: float = 1e-6,
                                  max_iter: int = 500, info: bool = False, warn: bool = True,
                                  progress=None):
    """Maximal robust positive invariant set of ``x+ = A x + c + w``, ``w in W``, subject to ``x in X``.

    The set (Kolmanovsky & Gilbert 1998) is

        ``O_inf(W) = {x : A^k x + c_k + sum_{i<k} A^i w_i in X  for all k >= 0, all w_i in W}``

    with ``c_k = sum_{i<k} A^i c``.  For ``X = {F x <= f}`` the worst case over
    the disturbances is a support function, so ``O_inf(W)`` is the intersection
    over ``k`` of the rows

        ``F_j A^k x <= f_j - F_j c_k - sigma_{k,j}``,
        ``sigma_{k,j} = sum_{i<k} h_W(A^{iT} F_j^T)``,

    ``h_W`` the support function of ``W``.  Write ``O_k`` for the intersection of
    the rows of steps ``0..k`` (``O_0 = X``).  Then ``x in O_k`` if and only if
    ``x in X`` and ``A x + c + w in O_{k-1}`` for all ``w in W`` (shift the step
    index of every row by one), and every ``O_k`` contains ``O_inf(W)``.

    Algorithm.  Step ``k = 1, 2, ...`` maximises each candidate row over the
    current set (one LP, :func:`invsets.geometry.lp.max_linear`, certified from
    both sides) and adds it only if it cuts the set by more than ``tol`` (rows
    are unit-normalised, so this is a distance); a point of the current set
    already known to lie beyond the row (an earlier LP maximiser) proves a cut
    without an LP.  A constraint row ``j`` whose step-``k`` row is redundant is
    dropped from the candidates for good, and the loop stops when no candidate
    is left:

    *Pruning argument.*  Suppose the step-``k`` row of ``j`` is redundant on
    ``O_{k-1}``: ``F_j A^k y <= f_j - F_j c_k - sigma_{k,j}`` for all ``y`` in
    ``O_{k-1}``.  Take ``x in O_k`` and ``w in W``; then ``y = A x + c + w``
    lies in ``O_{k-1}``, so

        ``F_j A^{k+1} x + F_j A^k c + F_j A^k w <= f_j - F_j c_k - sigma_{k,j}``.

    Maximise the left side over ``w in W`` (it holds for every ``w``) and use
    ``c_{k+1} = c_k + A^k c`` and ``sigma_{k+1,j} = sigma_{k,j} + h_W(A^{kT} F_j^T)``:

        ``F_j A^{k+1} x <= f_j - F_j c_{k+1} - sigma_{k+1,j}``,

    i.e. the step-``(k+1)`` row of ``j`` is redundant on ``O_k``.  By induction
    it stays redundant at every later step, so dropping it changes no iterate;
    when every candidate is dropped, ``O_k = O_{k+1} = ... = O_inf(W)``.  The
    same argument carries an excess ``δ`` (the row was redundant only up to
    ``δ``) unchanged to every later step.  With ``W = {0}`` this is the pruning
    of :func:`invsets.max_positive_invariant`.

    Every row of the result is a row of some ``O_k``, so the result always
    contains ``O_inf(W)`` (an outer approximation whatever the stop); it equals
    ``O_inf(W)`` when the stop is exact.

    Parameters
    ----------
    A : array_like, shape (n, n)
    X : Polytope
        State constraints in ``R^n`` (may be unbounded).
    W : Polytope
        Disturbance set in ``R^n``: non-empty and bounded, not necessarily
        containing the origin (a biased disturbance is allowed), possibly flat
        (``W = {0}`` gives the nominal MPI set).
    c : array_like, shape (n,), optional
        Affine term of the dynamics.
    tol : float
        A candidate row is added only if it cuts the current set by more than
        ``tol``; a finite number ``> 0``.
    max_iter : int
        Bound on the number of steps, an integer ``>= 1``.
    info : bool
        Also return a :class:`RobustInvariantSetInfo`.
    warn : bool
        Emit :class:`invsets.FiniteDeterminationWarning` when the stop used the
        tolerance, the iteration bound was reached, or ``A`` has an eigenvalue of
        modulus ``>= 1`` (then ``O_inf(W)`` is in general not finitely
        determined, and a disturbance acting along such a direction makes it empty).
    progress : None, bool or callable
        ``None``/``False`` (default): silent; ``True``: a progress line on stderr;
        a callable: called with an :class:`invsets.progress.ProgressInfo` after
        every step (``rows`` of the iterate, ``pending`` candidate rows) and at the
        end; see :mod:`invsets.progress`.  The result does not depend on it.

    Returns
    -------
    Polytope, or (Polytope, RobustInvariantSetInfo) with ``info=True``
        The set in irredundant form; an empty :class:`~invsets.Polytope` when no
        state satisfies the tightened constraints (``W`` too large), with
        ``reason == "empty"``.  The diagnostics: ``reason`` is
        ``"finitely determined"`` (no dropped row cut the set by more than
        ``1e-10``), ``"tolerance"`` (some cut by at most ``tol``: the set is
        robustly invariant only up to about that amount), ``"empty"``, or
        ``"max_iter"`` (the last step still cut by more than ``tol``; the result
        is an outer approximation, not robustly invariant).

    Raises
    ------
    DimensionError, NonFiniteError
        ``A`` not square or not finite, sets or ``c`` of the wrong dimension.
    TypeError
        ``X`` or ``W`` is not a :class:`~invsets.Polytope`.
    EmptySetError, UnboundedSetError
        ``W`` is empty or unbounded.
    ParameterError
        ``tol`` not a finite number ``> 0``, ``max_iter`` not an integer ``>= 1``.

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import Polytope
    >>> A = np.array([[0.5, 1.0], [0.0, 0.5]])
    >>> X = Polytope.box([-1, -1], [1, 1])
    >>> O, inf = max_robust_positive_invariant(A, X, Polytope.box([-0.05, -0.05], [0.05, 0.05]), info=True)
    >>> inf.reason, O.n_facets, O.contains([0.0, 0.85]), O.contains([0.0, 0.95])
    ('finitely determined', 8, True, False)
    >>> E, inf = max_robust_positive_invariant(A, X, Polytope.box([-0.3, -0.3], [0.3, 0.3]), info=True)
    >>> inf.reason, E.is_empty
    ('empty', True)
    """
    fn = "max_robust_positive_invariant"
    A = _matrix_A(A, fn)
    n = A.shape[0]
    _set_in(X, "X", n, fn)
    V = _disturbance(W, n, fn)
    c = _offset(c, n, fn)
    tol = positive_float(tol, "tol", func=fn, hint=" (default 1e-6)")
    max_iter = positive_int(max_iter, "max_iter", func=fn)
    ev, unit, unstable = _eigen_split(A)
    with reporter(progress, fn, None) as prog:
        O, inf = _mrpi_float(A, X, V, c, tol, max_iter, unit, unstable, prog)
        if prog.active:
            prog.finish(inf.reason, inf.iterations, O.n_facets + 2 * O.n_equalities)
    if warn:
        text = _warning_text(inf, tol)
        if text:
            warnings.warn(text, FiniteDeterminationWarning, stacklevel=2)
    return (O, inf) if info else O


def _warning_text(inf, tol):
    parts = []
    v = inf.max_violation
    if inf.reason == "max_iter":
        parts.append(
            f"max_robust_positive_invariant: no convergence after {inf.iterations} steps (last step still "
            f"cut the set by {v:.3g} > tol={tol:g}); the result is an outer approximation of the maximal "
            "robust positive invariant set, not robustly invariant.")
    elif inf.reason == "tolerance":
        parts.append(
            f"max_robust_positive_invariant stopped on its tolerance after {inf.iterations} steps: the set "
            f"is robustly invariant only up to about {v:.2g} (tol={tol:g}).")
    bad = inf.unit_eigenvalues + inf.unstable_eigenvalues
    if bad:
        if not parts:
            parts.append(f"max_robust_positive_invariant: reason {inf.reason!r}.")
        parts.append(
            f"A has eigenvalue(s) of modulus >= 1 ({_fmt_eigs(bad)}): the maximal robust positive invariant set "
            "is in general not finitely determined, and it is empty when the disturbance acts along such "
            "a direction (the tightening then grows without bound).")
    return " ".join(parts)


def _mrpi_float(A, X, V, c, tol, max_iter, unit, unstable, prog=None):
    """The pruned iteration of :func:`max_robust_positive_invariant` in floating point.

    Each candidate row ``r = F_j A^k`` (kept unit-normalised together with its offset ``o``)
    is advanced by ``r -> r A`` and ``o -> o - r·c - h_W(r)``: the recursions
    ``c_{k+1} = c_k + A^k c`` and ``sigma_{k+1,j} = sigma_{k,j} + h_W(A^{kT} F_j^T)`` are linear
    in the row, and ``h_W`` is positively homogeneous, so a positive scaling of ``(r, o)`` commutes
    with the step.  No power of ``A`` is formed (no overflow for unstable ``A``).
    """
    n = A.shape[0]

    def result(P, reason, k, viol, n_lps, history):
        return P, RobustInvariantSetInfo(
            converged=reason != "max_iter", reason=reason, iterations=k, max_violation=float(viol),
            n_lps=n_lps, unit_eigenvalues=unit, unstable_eigenvalues=unstable,
            facets_per_iteration=tuple(history), tol=tol)

    F, f = _constraint_rows(X)
    if F is None:
        return result(Polytope.empty(n), "empty", 0, 0.0, 0, ())
    nrm = np.linalg.norm(F, axis=1)
    F, f = F / nrm[:, None], f / nrm
    G, g = F.copy(), f.copy()
    R, o = F.copy(), f.copy()  # the candidate rows' predecessors (unit rows) and offsets
    zero_thr = _ZERO_ROW * (1.0 + np.linalg.norm(A, 2))
    pool = np.zeros((0, n))
    history = []
    last_reduced = G.shape[0]
    reason, k = "max_iter", 0
    pruned = -np.inf  # largest cut of a row dropped as redundant
    step_cut = np.inf
    near = NearRows(tol)  # candidate rows dropped without a clear margin (_exactness)
    with count_lps() as counter:
        for k in range(1, max_iter + 1):
            o = o - R @ c - _support_rows(R, V)
            R = R @ A
            rn = np.linalg.norm(R, axis=1)
            zero = rn <= zero_thr
            if np.any(o[zero] < -tol):  # 0 <= o < 0: the tightened constraints are infeasible
                reason = "empty"
                break
            if np.any(zero):  # 0 <= o: satisfied everywhere, and by the pruning argument for ever
                pruned = max(pruned, float(np.max(-o[zero])))
                near.constant_rows(o[zero])
            rn[zero] = 1.0
            R, o = R / rn[:, None], o / rn
            cut = np.full(R.shape[0], -np.inf)
            if pool.shape[0]:
                cut = np.max(pool @ R.T, axis=0) - o
            add = (cut > tol) & ~zero
            new_pts = []
            for i in np.flatnonzero(~add & ~zero):
                val, x = max_linear(R[i], G, g)
                if val == -np.inf:
                    reason = "empty"
                    break
                cut[i] = val - o[i]
                if cut[i] > tol:
                    add[i] = True
                else:
                    pruned = max(pruned, float(cut[i]))
                    near.dropped(R[i], o[i], cut[i], rn[i])
                if x is not None:
                    new_pts.append(x)
            if reason == "empty":
                break
            step_cut = float(np.max(cut[~zero], initial=-np.inf))
            Gn, gn = R[add], o[add]
            G, g = np.vstack([G, Gn]), np.concatenate([g, gn])
            if new_pts:
                pool = np.vstack([pool, np.array(new_pts)])
            if pool.shape[0] and Gn.shape[0]:
                pool = pool[np.all(pool @ Gn.T <= gn + 1e-9, axis=1)]
            pool = pool[-_POOL:]
            R, o = R[add], o[add]
            if G.shape[0] > max(4 * last_reduced, _REDUCE_ROWS):
                red = Polytope(G, g).minimal()
                if red.is_empty:
                    reason = "empty"
                    break
                if red.Ae.shape[0]:
                    near.give_up()  # equality rows of the reduced form are no candidates' rows
                G = np.vstack([red.A, red.Ae, -red.Ae])
                g = np.concatenate([red.b, red.be, -red.be])
                last_reduced = G.shape[0]
            history.append(G.shape[0])
            if prog is not None:
                prog.step(k, G.shape[0], R.shape[0])
            if R.shape[0] == 0:
                reason = "tolerance"
                if pruned <= _EXACT_CUT:
                    # with an eigenvalue of modulus >= 1 a cut of "zero" in floating point may be an
                    # artefact of nearly parallel rows; a clear margin, or the vertex test, settles it
                    exact = not (unit or unstable) or pruned < -clear_margin(tol)
                    if not exact:  # the near rows by LP duals (any dimension), else the vertices
                        exact = near.hold(G, g)
                    if not exact and n <= _VERTEX_CHECK_DIM:
                        exact = _robust_vertex_violation(A, c, V, G, g) <= EXACT_INVARIANCE_SLACK
                    if exact:
                        reason = "finitely determined"
                break
        n_lps = counter.total
    if reason == "empty":
        return result(Polytope.empty(n), "empty", k, 0.0, n_lps, history)
    O = Polytope(G, g).minimal()
    if O.is_empty:
        return result(Polytope.empty(n), "empty", k, 0.0, n_lps, history)
    viol = step_cut if reason == "max_iter" else pruned
    return result(O, reason, k, viol, n_lps, history)


def _robust_vertex_violation(A, c, V, G, g):
    """``max G (A v + c + w) - g`` over the vertices ``v`` of ``{G x <= g}`` and ``w`` of ``W``."""
    try:
        P = Polytope(G, g).vertices
    except Exception:  # noqa: BLE001 - unbounded or enumeration failure: no exactness claim
        return np.inf
    if P.shape[0] == 0:
        return np.inf
    img = ((P @ A.T + c)[:, None, :] + V[None, :, :]).reshape(-1, A.shape[0])
    return float(np.max(img @ G.T - g))


# -- the minimal robust positive invariant set: outer approximation -------------------------
@dataclass(frozen=True)
class MinimalRPIInfo:
    """Diagnostics of :func:`min_robust_invariant_outer`.

    Attributes
    ----------
    s : int
        Number of terms of the partial sum ``F_s = W ⊕ A W ⊕ ... ⊕ A^{s-1} W``.
    alpha : float
        The smallest ``α`` with ``A^s W ⊆ α W`` (``α°(s)`` of Raković et al.).
    error_bound : float
        ``α / (1 - α) · max_j h_{F_s}(±e_j)``: the result lies in
        ``F_inf ⊕ {e : |e|_inf <= error_bound}``; at most ``epsilon``.
    epsilon : float
        As requested.
    """

    s: int
    alpha: float
    error_bound: float
    epsilon: float


def min_robust_invariant_outer(A, W: Polytope, epsilon: float = 1e-4, *, max_terms: int = 200,
                               info: bool = False, progress=None):
    """Outer ε-approximation of the minimal robust positive invariant set of ``x+ = A x + w``, ``w in W``.

    The mRPI set ``F_inf = ⊕_{i>=0} A^i W`` (the limit of the reachable sets from
    the origin; contained in every closed robust positive invariant set) is in
    general not a polytope.  Following Raković, Kerrigan, Kouramas & Mayne
    (IEEE TAC 50(3), 2005), with ``W = {w : f_i w <= g_i}`` (``g_i > 0``):

    1. for ``s = 1, 2, ...`` compute ``α°(s) = max_i h_W(A^{sT} f_i^T) / g_i``,
       the smallest ``α`` with ``A^s W ⊆ α W``, and
       ``M(s) = max_j h_{F_s}(±e_j) = max_j sum_{i<s} h_W(±A^{iT} e_j)``;
    2. stop at the first ``s`` with ``α <= ε / (ε + M(s))``, i.e.
       ``α / (1 - α) · M(s) <= ε``;
    3. return ``F(α, s) = (1 - α)^{-1} F_s``, ``F_s = ⊕_{i<s} A^i W``.

    Guarantee (Raković et al. 2005; the derivation follows): ``F(α, s)`` is a
    compact convex robust positive invariant set and

        ``F_inf ⊆ F(α, s) ⊆ F_inf ⊕ B_inf(ε)``,

    with ``B_inf(ε) = {x : |x|_inf <= ε}`` the ε-ball of the **infinity norm**:
    every point of the result lies within ε of ``F_inf`` in each coordinate (so
    within ``ε sqrt(n)`` in the Euclidean norm), and the Hausdorff distance in
    the infinity norm is at most ε.  Why: ``A^s W ⊆ α W`` gives
    ``F_inf = ⊕_k A^{ks} F_s ⊆ ⊕_k α^k F_s = F(α, s)``; and
    ``F(α, s) = F_s ⊕ α (1 - α)^{-1} F_s`` (``F_s`` is convex) with ``F_s ⊆ F_inf``
    (``0 in W``) and ``α (1 - α)^{-1} F_s ⊆ B_inf(α M(s) / (1 - α))``.  Invariance:
    ``A F(α, s) ⊕ W ⊆ (1 - α)^{-1} (A W ⊕ ... ⊕ A^{s-1} W ⊕ α W) ⊕ W = F(α, s)``.

    Cost: ``F_s`` is the Minkowski sum of ``s`` polytopes, computed on vertices
    (Qhull prunes the sums after every term).  In the plane it has at most
    ``s`` times as many vertices as ``W``; in ``R^3`` and up the counts grow like
    ``(s m)^(n-1)`` (``m`` the number of facets of ``W``): a box ``W`` in ``R^3``
    with ``s = 30`` gives about 8000 vertices and as many facets.  A larger
    ``epsilon`` means a smaller ``s``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Strictly stable (every eigenvalue strictly inside the unit circle).
    W : Polytope
        Disturbance set with the origin in its interior (then ``α°(s) -> 0``).
        A disturbance with a bias, ``W = w0 ⊕ W0`` with ``0`` in the interior of
        ``W0``, has ``F_inf(W) = (I - A)^{-1} w0 ⊕ F_inf(W0)``: call the function
        with ``W0`` and translate.
    epsilon : float
        The accuracy ε, a finite number ``> 0``.
    max_terms : int
        Bound on ``s``, an integer ``>= 1``.
    info : bool
        Also return a :class:`MinimalRPIInfo` (``s``, ``α``, the achieved bound).
    progress : None, bool or callable
        ``None``/``False`` (default): silent; ``True``: a progress line on stderr;
        a callable: called with an :class:`invsets.progress.ProgressInfo` after
        each term ``s`` of the test of step 2 (``rows = s``) and at the end; see
        :mod:`invsets.progress`.

    Returns
    -------
    Polytope, or (Polytope, MinimalRPIInfo) with ``info=True``

    Raises
    ------
    AssumptionError
        ``A`` has an eigenvalue of modulus ``>= 1``, or the origin is not in the
        interior of ``W``.
    NotConvergedError
        The test of step 2 failed for every ``s <= max_terms``.
    ParameterError
        ``epsilon`` or ``max_terms`` outside the values allowed above.

    Examples
    --------
    >>> from invsets import Polytope
    >>> F = min_robust_invariant_outer([[0.5]], Polytope.box([-1], [1]), epsilon=1e-3)
    >>> [round(float(v), 3) for v in sorted(F.vertices.ravel())]   # F_inf = [-2, 2]
    [-2.0, 2.0]
    """
    fn = "min_robust_invariant_outer"
    A = _matrix_A(A, fn)
    n = A.shape[0]
    V = _disturbance(W, n, fn)
    epsilon = positive_float(epsilon, "epsilon", func=fn, hint=" (default 1e-4)")
    max_terms = positive_int(max_terms, "max_terms", func=fn)
    rho = float(np.max(np.abs(np.linalg.eigvals(A))))
    if rho >= 1.0 - 1e-12:
        raise AssumptionError(
            f"{fn}: A must be strictly stable (spectral radius < 1), its spectral radius is {rho:.6g}; "
            "the minimal robust positive invariant set is then unbounded or not defined")
    Wm = W.minimal()
    scale = 1.0 + float(np.max(np.abs(V)))
    if Wm.Ae.shape[0] or Wm.A.shape[0] == 0 or np.min(Wm.b) <= 1e-12 * scale:
        raise AssumptionError(
            f"{fn}: the origin must lie in the interior of W (Raković et al. 2005 scale W); for a biased "
            "W = w0 + W0 use F_inf(W) = (I - A)^-1 w0 + F_inf(W0)")
    Fw, gw = Wm.A, Wm.b
    E = np.vstack([np.eye(n), -np.eye(n)])
    hE = np.zeros(2 * n)  # h_{F_s}(±e_j)
    Ms = np.eye(n)  # A^s
    terms = []  # the vertices of A^i W, i < s
    alpha = s = None
    prog = reporter(progress, fn, None, "terms")
    for s in range(1, max_terms + 1):
        terms.append(V @ Ms.T)
        hE += _support_rows(E @ Ms, V)
        Ms = A @ Ms
        alpha = max(float(np.max(_support_rows(Fw @ Ms, V) / gw)), 0.0)
        prog.step(s, s)
        if alpha < 1.0 and alpha * float(np.max(hE)) <= epsilon * (1.0 - alpha):
            break
    else:
        prog.abort()
        raise NotConvergedError(
            f"{fn}: no s <= max_terms={max_terms} with A^s W ⊆ α W and α/(1-α) M(s) <= epsilon={epsilon:g} "
            f"(last α = {alpha:.3g}, spectral radius {rho:.6g}); raise max_terms or epsilon")
    S = terms[0]
    for T in terms[1:]:
        S = Polytope.from_vertices((S[:, None, :] + T[None, :, :]).reshape(-1, n)).vertices
    P = Polytope.from_vertices(S / (1.0 - alpha))
    bound = alpha / (1.0 - alpha) * float(np.max(hE))
    prog.finish("error bound met", s, s)
    return (P, MinimalRPIInfo(s, alpha, bound, epsilon)) if info else P


# -- the robust pre-set ------------------------------------------------------------------------
def robust_pre_set(A, B, target: Polytope, X: Polytope | None, U: Polytope | None, W: Polytope,
                   method: str = "auto") -> Polytope:
    """Robust one-step set ``{x in X : exists u in U, A x + B u + w in target for all w in W}``.

    Since ``A x + B u + w in T`` for all ``w in W`` if and only if
    ``A x + B u in T ⊖ W`` (Pontryagin difference), this is
    ``pre_set(A, B, target ⊖ W, X, U)`` (:func:`invsets.pre_set`): the
    projection onto ``x`` of ``{(x, u) : u in U, A x + B u in T ⊖ W}``,
    intersected with ``X``.  The input is chosen knowing ``x`` but not ``w``.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m), or None
        ``None``: the autonomous robust pre-set ``{x in X : A x + w in T for all w}``
        (then ``U`` is ignored and may be ``None``).
    target : Polytope
        The set ``T`` in ``R^n``.
    X : Polytope or None
        State constraints (``None``: no intersection).
    U : Polytope or None
        Input constraints in ``R^m``.
    W : Polytope
        Non-empty bounded disturbance set in ``R^n``.
    method : str
        Projection method, as in :func:`invsets.pre_set`.

    Returns
    -------
    Polytope
        In irredundant form; empty (not an error) when ``target ⊖ W`` is empty,
        i.e. no state can be steered robustly into ``target``.

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import Polytope
    >>> A, B = np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([[0.0], [1.0]])
    >>> T, U = Polytope.box([-1, -1], [1, 1]), Polytope.box([-0.5], [0.5])
    >>> W = Polytope.box([-0.1, -0.1], [0.1, 0.1])
    >>> P = robust_pre_set(A, B, T, None, U, W)      # {|x1 + x2| <= 0.9, |x2| <= 1.4}
    >>> P.equals(Polytope([[1, 1], [-1, -1], [0, 1], [0, -1]], [0.9, 0.9, 1.4, 1.4]))
    True
    >>> robust_pre_set(A, B, T, None, U, 12 * W).is_empty    # W too large: T ⊖ W is empty
    True
    """
    fn = "robust_pre_set"
    choice(method, "method", PROJECTION_METHODS, func=fn)
    A = _matrix_A(A, fn)
    n = A.shape[0]
    _set_in(target, "target", n, fn)
    if X is not None:
        _set_in(X, "X", n, fn)
    _disturbance(W, n, fn)
    if target.is_empty:
        return Polytope.empty(n)
    T = (target - W).minimal()
    if T.is_empty:
        return Polytope.empty(n)
    if B is None:
        U = None
    return pre_set(A, B, T, X=X, U=U, method=method)
