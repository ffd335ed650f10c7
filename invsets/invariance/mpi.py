"""Maximal positive invariant (MPI) sets of ``x+ = A x + c`` under ``x in X``.

The MPI set (definition 2.1 of the thesis) is

    ``O_inf = {x : A^k x + c_k in X for all k >= 0}``,  ``c_k = sum_{j<k} A^j c``.

Algorithm (Gilbert & Tan, "Linear systems with state and control constraints:
the theory and application of maximal output admissible sets", IEEE TAC 36(9),
1991): start from ``O_0 = X = {F x <= f}`` and add, step ``k = 1, 2, ...``, the
rows ``F A^k x <= f - F c_k``.  A row is kept only if it cuts the current
set by more than ``tol`` (rows are unit-normalised, so ``tol`` is a distance).

Two refinements avoid most LPs (derivation in ``docs/theory.md``, section 2):
a constraint row ``j`` whose successor ``F_j A^k`` is redundant on the current
set (up to ``δ <= tol``) stays redundant at every later step (for ``x`` in
``O_k``, ``A x`` lies in ``O_{k-1}``), so it is dropped from the candidates for
good and the iteration stops when no row is left; and a candidate is proved to
cut by a *witness*, a point of the current set beyond it (rays from a fixed
point of the dynamics towards the point its predecessor cut off, towards that
point's preimage, along the normal and a few random directions, plus earlier LP
maximisers), so that an LP is solved only for the candidates no witness
decides.  The largest ``δ`` of a dropped row bounds the invariance defect of
the result and is reported as ``InvariantSetInfo.max_violation``.  When ``X``
is centrally symmetric about a fixed point of the dynamics, every iterate is
too, and one LP decides a row and its mirror (:func:`_symmetry`).

Finite determination.  When every eigenvalue of ``A`` is strictly inside the
unit circle and the equilibrium lies in the interior of ``X``, the set is
finitely determined and the stop is exact.  The closed loops of the thesis
have eigenvalues equal to one (the artificial reference of (4.9) is a state;
the sliding variable is conserved under (4.13)), and then the exact iteration
in general never stops: the tolerance stop returns a set that is invariant
only up to about ``tol``.  :func:`max_positive_invariant` records this in its
diagnostics and warns.  Whatever the eigenvalues, a stop at which every dropped
row was redundant with a clear margin (all cuts below ``-max(tol, 1e-9)``) is
exact, since the margins carry over to the later steps: an invariant strip
along an unstable direction, say.

λ-contraction (``contraction=λ``, after Limon, Alvarado, Alamo & Camacho, "MPC
for tracking piecewise constant references for constrained linear systems",
Automatica 44(9), 2008): when the unit eigenvalue is semisimple (a conserved
quantity), every trajectory converges to ``Π x`` with ``Π`` the spectral
projector onto the eigenvalue one.  Adding the invariant constraint
``Π x in λ X`` (the steady state must lie in the λ-scaled constraints) makes the
set finitely determined for every ``λ < 1``; the result is exactly invariant
and contained in the true MPI set.  With ``exact=True`` the whole iteration
runs in rational arithmetic (cddlib's GMP LPs), so the result can be certified
exactly by :func:`invsets.certify_invariance`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from fractions import Fraction

import cdd
import cdd.gmp
import numpy as np

from .. import _validate as check
from ..errors import ArgumentTypeError, AssumptionError, DimensionError, NonFiniteError
from ..geometry.lp import count_lps, max_linear, warm_highspy_preferred
from ..geometry.polytope import Polytope
from ..geometry.redundancy import _chebyshev, central_partners, minimal_hrep
from ..geometry.support_oracle import SupportOracle
from ..interop.control import is_system, state_matrix
from ..progress import reporter
from ..tolerance import as_tolerance
from . import rational as Q

__all__ = [
    "max_positive_invariant",
    "InvariantSetInfo",
    "FiniteDeterminationWarning",
    "steady_state_projector",
]


class FiniteDeterminationWarning(UserWarning):
    """The MPI iteration stopped on its tolerance, not on exact finite determination."""


@dataclass(frozen=True)
class InvariantSetInfo:
    """Diagnostics of an invariant-set iteration.

    Attributes
    ----------
    converged : bool
        The stopping test was met (possibly only up to ``tol``).
    reason : str
        ``"finitely determined"`` (the last step's rows were all redundant
        without tolerance), ``"tolerance"`` (some were redundant only up to
        ``tol``), ``"empty"`` (the set became empty), or ``"max_iter"``.
    iterations : int
        Number of steps ``k = 1, 2, ...`` run, each adding the rows of
        ``F A^k x <= ...``.  The step that finds nothing left to add counts, so a
        finitely determined iteration that stops at step ``k`` has
        ``O_{k-1} = O_k``: its determinedness index is ``k - 1``
        (:attr:`determinedness_index`).
    max_violation : float
        When converged: the largest amount by which a row dropped as redundant
        still cut the set (``<= tol``; ``<= 1e-10`` for an exact stop); it
        bounds how far ``A x + c`` can leave the set for ``x`` in it.  A
        negative value ``-d`` means that no dropped row cut the set: each was
        redundant with a margin of at least ``d``.  With ``reason ==
        "max_iter"``: the largest cut of the last step.
    unit_eigenvalues : tuple of complex
        Eigenvalues of ``A`` of modulus 1 (within ``1e-9``).
    unstable_eigenvalues : tuple of complex
        Eigenvalues of ``A`` of modulus ``> 1 + 1e-9``.
    n_lps : int
        LPs solved.
    facets_per_iteration : tuple of int
        Number of rows of the set after each step.
    tol, contraction, exact : as passed.
    """

    converged: bool
    reason: str
    iterations: int
    max_violation: float
    unit_eigenvalues: tuple
    n_lps: int
    facets_per_iteration: tuple = field(repr=False)
    tol: float = 0.0
    contraction: float | None = None
    exact: bool = False
    unstable_eigenvalues: tuple = ()

    @property
    def exactly_invariant(self) -> bool:
        """True when the iteration stopped without using the tolerance.

        With ``exact=True`` this is a proof (rational arithmetic throughout).  In floating point
        it says that no row was dropped with a cut above the LP accuracy (1e-10): the set is then
        invariant up to rounding, and :func:`invsets.certify_invariance` of its float
        H-representation can still fail by about 1e-16.  For a certified set use ``exact=True``
        (with ``contraction=`` where A has eigenvalues of modulus 1)."""
        return self.reason == "finitely determined"

    @property
    def determinedness_index(self) -> int | None:
        """The smallest ``t`` with ``O_t = O_{t+1}`` (then ``O_t`` is the MPI set), i.e.
        ``iterations - 1``, when the iteration was finitely determined; ``None`` otherwise.

        >>> import numpy as np
        >>> from invsets import Polytope, max_positive_invariant
        >>> _, inf = max_positive_invariant(0.5 * np.eye(2), Polytope.box([-1, -1], [1, 1]), info=True)
        >>> inf.iterations, inf.determinedness_index   # the box itself is invariant: t* = 0
        (1, 0)
        """
        return self.iterations - 1 if self.reason == "finitely determined" else None


def _validate(A, X, c):
    if is_system(A):  # a StateSpace: its A (invsets.interop)
        A = state_matrix(A, "max_positive_invariant")
    try:
        A = np.atleast_2d(np.asarray(A, dtype=float))
    except (TypeError, ValueError):
        raise DimensionError("A must be a square numeric matrix") from None
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise DimensionError(f"A must be square, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise NonFiniteError("A contains NaN or inf")
    if not isinstance(X, Polytope):
        raise ArgumentTypeError(f"X must be a Polytope, got {type(X).__name__}")
    if X.n != A.shape[0]:
        raise DimensionError(f"X lives in R^{X.n} but A is {A.shape[0]}x{A.shape[0]}")
    n = A.shape[0]
    if c is None:
        c = np.zeros(n)
    else:
        c = np.asarray(c, dtype=float).ravel()
        if c.shape != (n,):
            raise DimensionError(f"c must have length {n}, got shape {c.shape}")
        if not np.all(np.isfinite(c)):
            raise NonFiniteError("c contains NaN or inf")
    return A, c


def steady_state_projector(A, atol: float = 1e-9):
    """Spectral projector ``Π`` onto the eigenvalue one of ``A`` (float).

    Every trajectory of ``x+ = A x`` converges to ``Π x`` when the eigenvalue one
    is semisimple and all other eigenvalues lie strictly inside the unit circle.

    Raises
    ------
    AssumptionError
        If another eigenvalue has modulus ``>= 1`` or the eigenvalue one is not
        semisimple (then no such limit exists).
    """
    from scipy.linalg import null_space

    atol = check.nonneg_float(atol, "atol", func="steady_state_projector")
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    ev = np.linalg.eigvals(A)
    near_one = np.abs(ev - 1.0) <= 1e-7
    bad = ev[~near_one & (np.abs(ev) >= 1 - atol)]
    if bad.size:
        raise AssumptionError(
            f"λ-contraction needs every eigenvalue other than 1 strictly inside the unit circle; "
            f"A has {np.round(bad, 6).tolist()}"
        )
    V = null_space(A - np.eye(n), rcond=1e-9)
    W = null_space((A - np.eye(n)).T, rcond=1e-9)
    if V.shape[1] != int(near_one.sum()) or V.shape[1] != W.shape[1]:
        raise AssumptionError("the eigenvalue 1 of A is not semisimple (Jordan block): no steady state exists")
    if V.shape[1] == 0:
        return np.zeros((n, n))
    return V @ np.linalg.solve(W.T @ V, W.T)


def _exact_projector(Aq):
    n = len(Aq)
    M = [[Aq[i][j] - (1 if i == j else 0) for j in range(n)] for i in range(n)]
    V = Q.nullspace(M)  # list of column vectors
    Mt = [list(r) for r in zip(*M)]
    W = Q.nullspace(Mt)
    if not V:
        return [[Fraction(0)] * n for _ in range(n)]
    if len(V) != len(W):
        raise AssumptionError("the eigenvalue 1 of A is not semisimple: no steady state exists")
    Vm = [list(r) for r in zip(*V)]  # n x p
    WtV = [[sum(w[i] * v[i] for i in range(n)) for v in V] for w in W]  # p x p
    inv = Q.inverse(WtV)
    Wt = W  # p x n (rows)
    return Q.matmul(Vm, Q.matmul(inv, Wt))


def _constraint_rows(X: Polytope):
    can = X._canon()
    if can.empty:
        return None, None
    F = np.vstack([can.A, can.Ae, -can.Ae])
    f = np.concatenate([can.b, can.be, -can.be])
    return F, f


def max_positive_invariant(
    A,
    X: Polytope,
    c=None,
    *,
    tol: float = 1e-6,
    max_iter: int = 500,
    contraction: float | None = None,
    exact: bool = False,
    info: bool = False,
    warn: bool = True,
    constraints_exact=None,
    progress=None,
):
    """Maximal positive invariant set of ``x+ = A x + c`` subject to ``x in X``.

    Parameters
    ----------
    A : array_like, shape (n, n)
    X : Polytope
        Constraint set in ``R^n``.
    c : array_like, shape (n,), optional
        Affine term (e.g. the equivalent dynamics (3.60) of the thesis).
    tol : float
        A candidate row is added only if it cuts the current set by more than
        ``tol`` (a distance: rows are unit-normalised).  A finite number ``>= 0``;
        ``tol=0`` keeps every row that cuts at all in floating point (with an
        eigenvalue of modulus 1 the loop then typically runs to ``max_iter``).
        Ignored when ``exact`` (but still checked).
    max_iter : int
        Bound on the number of steps, an integer ``>= 1``; the loop never runs longer.
    contraction : float in (0, 1), optional
        λ of the λ-contractive variant (module docstring): adds
        ``Π x in λ X``, which makes the set finitely determined and exactly
        invariant, at the price of a slightly smaller set.
    exact : bool
        Run the iteration in rational arithmetic (cddlib GMP LPs, no
        tolerance).  Only sensible when the set is finitely determined (stable
        ``A``, or ``contraction`` given); the result carries its exact
        H-representation for :func:`invsets.certify_invariance`.
    info : bool
        Also return an :class:`InvariantSetInfo`.
    warn : bool
        Emit :class:`FiniteDeterminationWarning` when the stop used the tolerance
        or the iteration bound was reached.
    constraints_exact : (F, f), optional
        With ``exact``: the rows of ``X`` as rationals (lists of ``Fraction``),
        when ``X``'s float rows are roundings of exact data.
    progress : None, bool or callable
        ``None``/``False`` (default): silent; ``True``: a progress line on stderr
        (tqdm if installed); a callable: called with an
        :class:`invsets.progress.ProgressInfo` after every step (``rows`` = rows
        of the iterate, ``pending`` = candidate rows still undecided) and once at
        the end (``done=True``).  The result does not depend on it.

    With ``exact=True``, ``A`` (and ``c``) may hold :class:`fractions.Fraction`
    entries: floats are read at their exact binary value, which turns an
    eigenvalue one into ``1 ± 1e-16`` when ``A`` was computed in floating point;
    the function then refuses rather than iterate for ever.

    Returns
    -------
    Polytope, or (Polytope, InvariantSetInfo) with ``info=True``
        The set in irredundant form.

    Raises
    ------
    ParameterError
        ``tol``, ``max_iter`` or ``contraction`` outside the values allowed above.

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import Polytope, max_positive_invariant
    >>> A = np.array([[0.5, 1.0], [0.0, 0.5]])
    >>> O, inf = max_positive_invariant(A, Polytope.box([-1, -1], [1, 1]), info=True)
    >>> inf.reason, O.n_facets
    ('finitely determined', 6)
    """
    A_in, c_in = A, c
    A, c = _validate(A, X, c)
    if is_system(A_in):  # a StateSpace: its float A
        A_in = A
    n = A.shape[0]
    fn = "max_positive_invariant"
    prog = reporter(progress, fn, None)
    tol = check.nonneg_float(tol, "tol", func=fn, hint=" (0: keep every row that cuts at all; default 1e-6)")
    max_iter = check.positive_int(max_iter, "max_iter", func=fn)
    if contraction is not None:
        contraction = check.open_unit(contraction, "contraction", func=fn, hint=" (or None for no contraction)")
        if np.any(c != 0):
            raise AssumptionError("contraction= is implemented for linear dynamics (c = 0); shift coordinates first")
    ev = np.linalg.eigvals(A)
    unit, unstable = _marginal_and_unstable(ev)
    if not X.is_empty and X.n_facets == 0 and X.n_equalities == 0:
        # X = R^n: every trajectory stays in it, so O_inf = O_0 = O_1 = R^n (index 0)
        inf = InvariantSetInfo(True, "finitely determined", 1, 0.0, unit, 0, (), tol, contraction,
                               unstable_eigenvalues=unstable)
        return (Polytope.full(n), inf) if info else Polytope.full(n)
    if exact:
        Aq = Q.to_fraction_matrix(np.asarray(A_in, dtype=object) if not isinstance(A_in, np.ndarray) else A_in)
        cq = Q.to_fraction_vector(np.zeros(n) if c_in is None else np.asarray(c_in, dtype=object).ravel())
        n_one = int(np.sum(np.abs(ev - 1.0) <= 1e-7))
        if contraction is None and unstable:
            raise AssumptionError(
                "exact=True needs a finitely determined set, which is not guaranteed when A has "
                f"eigenvalue(s) of modulus > 1 ({_fmt_eigs(unstable)}); use the floating-point iteration "
                "(exact=False)"
            )
        if contraction is None and unit:
            raise AssumptionError(
                "exact=True needs a finitely determined set, but A has eigenvalue(s) of modulus 1 "
                f"({_fmt_eigs(unit)}); pass contraction=λ<1"
            )
        n_one_exact = len(_exact_nullspace_one(Aq)) if contraction is not None else n_one
        if n_one_exact != n_one:
            raise AssumptionError(
                f"A has {n_one} eigenvalue(s) within 1e-7 of 1 in floating point but "
                f"{n_one_exact} exactly equal to 1 as rationals: its entries are roundings. "
                "Give A with exact fractions.Fraction entries (e.g. SlidingDesign.exact())"
            )
        try:
            O, inf = _mpi_exact(Aq, X, cq, max_iter, contraction, unit, constraints_exact, unstable, prog)
        except BaseException:
            prog.abort()
            raise
    else:
        try:
            O, inf = _mpi_float(A, X, c, tol, max_iter, contraction, unit, ev, unstable, prog)
        except BaseException:
            prog.abort()
            raise
    if prog.active:
        prog.finish(inf.reason, inf.iterations, O.n_facets + 2 * O.n_equalities)
    if warn and inf.reason in ("tolerance", "max_iter"):
        warnings.warn(_warning_text(inf, tol, exact, _face_distance(O)), FiniteDeterminationWarning, stacklevel=2)
    return (O, inf) if info else O


def _marginal_and_unstable(ev):
    """Eigenvalues of modulus 1 (within 1e-9) and of modulus > 1 + 1e-9, as tuples of complex."""
    mod = np.abs(ev)
    unit = tuple(complex(e) for e in ev[np.abs(mod - 1.0) <= 1e-9])
    unstable = tuple(complex(e) for e in ev[mod > 1.0 + 1e-9])
    return unit, unstable


def _fmt_eigs(evs, most: int = 4) -> str:
    """``0.5, 0.98±0.199j``-style list of at most ``most`` eigenvalues (conjugates shown once)."""
    out = []
    for e in evs:
        if abs(e.imag) <= 1e-12:
            out.append(f"{e.real:.6g}")
        elif e.imag > 0:
            out.append(f"{e.real:.6g}±{e.imag:.6g}j")
    text = ", ".join(out[:most])
    return text + (", ..." if len(out) > most else "")


def _face_distance(P) -> float:
    """The size a violation is compared with in the warning: the smallest distance from the
    Chebyshev centre of ``P`` to its facets (its inradius), or nan when it has none."""
    try:
        _, r = P.chebyshev_center()
    except Exception:  # noqa: BLE001 - empty, unbounded or degenerate: no relative figure
        return float("nan")
    return float(r) if np.isfinite(r) and r > 0 else float("nan")


def _warning_text(inf, tol, exact, size=float("nan")) -> str:
    """The :class:`FiniteDeterminationWarning` message for a stop on the tolerance or the bound;
    ``size`` (the set's inradius) turns the violation into a relative figure when it is large."""
    v = inf.max_violation
    if inf.reason == "max_iter":
        bound = "" if exact else f" > tol={tol:g}"
        msg = (
            f"max_positive_invariant: no convergence after {inf.iterations} steps "
            f"(last step still cut the set by {v:.3g}{bound}); the result is an "
            "outer approximation of the MPI set, not invariant. "
        )
    elif v > 0:
        msg = (
            f"max_positive_invariant stopped on its tolerance after {inf.iterations} steps: the set is "
            f"invariant only up to about {v:.2g} (tol={tol:g}). "
        )
        if np.isfinite(size) and v > 1e-3 * size:
            # tol is a distance: against a small set it is a large error (a box of half-width
            # 1e-5 with tol=1e-6 was invariant only to 10 % of its size)
            msg += (f"That is {v / size:.1%} of the set's inradius ({size:.2g}): pass a smaller tol, "
                    "or rescale the problem. ")
    else:
        msg = (
            f"max_positive_invariant stopped after {inf.iterations} steps with no row dropped as redundant "
            f"cutting the set (largest cut {v:.2g} <= 0), but with a margin within the numerical accuracy "
            f"(tol={tol:g}) of zero, so exact invariance is not claimed. "
        )
    unit, unstable = inf.unit_eigenvalues, inf.unstable_eigenvalues
    kinds = ([f"of modulus 1 ({_fmt_eigs(unit)})"] if unit else []) + (
        [f"of modulus > 1 ({_fmt_eigs(unstable)})"] if unstable else [])
    if kinds:
        msg += (f"A has eigenvalue(s) {' and '.join(kinds)}, so the exact MPI set is generally not "
                "finitely determined. ")
        if unstable or any(abs(e - 1.0) > 1e-7 for e in unit):
            msg += ("contraction= does not apply (it needs every eigenvalue other than 1 strictly inside "
                    "the unit circle).")
        elif inf.contraction is None:
            msg += "Pass contraction=λ<1 for an exactly invariant set."
    return msg.rstrip()


def _equilibrium_in(A, c, G, g):
    """A fixed point ``x = A x + c`` inside ``{G x <= g}``, or None.

    A fixed point in ``X`` lies in every iterate of the MPI iteration (and in the
    MPI set), so it can serve as the common origin of the witness rays."""
    n = A.shape[0]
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
    with np.errstate(divide="ignore", invalid="ignore"):
        T = np.where(GD > 1e-12, slack[:, None] / GD, np.inf)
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
    Ainv = np.linalg.pinv(A)
    rng = np.random.default_rng(20171)
    oracle = SupportOracle(G, g)  # warm-started HiGHS models, for LPs DAQP does not take (lp.warm_highspy_preferred)
    alive = np.arange(F.shape[0])  # rows j of F whose successors F A^k are still candidates
    wit = None  # per alive row: the point of the previous iterate that its last row cut off
    pool = np.zeros((0, n))  # maximisers of earlier LPs that lie in the current iterate
    Mk = np.eye(n)
    ck = np.zeros(n)
    history = []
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
            cn = np.linalg.norm(cand, axis=1)
            zero = cn <= 1e-14
            if np.any(off[zero] < -tol):
                reason = "empty"
                break
            if np.any(zero):  # constant rows 0 <= off: satisfied (within tol), never cut again
                pruned_viol = max(pruned_viol, float(np.max(-off[zero])))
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
                dw = (wit - x0).T
                pre = ((wit - c) @ Ainv.T - x0).T
                sc = 0.05 * np.linalg.norm(dw, axis=0)
                dirs += [pre, dw, dw + sc * rng.standard_normal(dw.shape), dw + sc * rng.standard_normal(dw.shape)]
            W = np.vstack([pool, _ray_points(G, g, x0, np.hstack(dirs))])
            if mirror is not None:
                W = np.vstack([W, 2 * centre - W])
            vals = W @ cand.T
            best = np.argmax(vals, axis=0)
            cut = vals[best, np.arange(cand.shape[0])] - off
            add = (cut > tol) & ~zero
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
            for i in np.flatnonzero(~add & ~zero):
                key = int(alive[i])
                if mirror is not None and int(mirror[key]) in by_lp:
                    val, xm = by_lp[int(mirror[key])]
                    val, x = val - off[int(mate[i])] + off[i], (None if xm is None else 2 * centre - xm)
                else:
                    val, x = (oracle.max(cand[i], key) if warm_highspy_preferred(n, G.shape[0])
                              else max_linear(cand[i], G, g))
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
                    oracle.drop(key)
                if x is not None:
                    new_pts.append(x)
            if reason == "empty":
                break
            step_cut = float(np.max(cut[~zero], initial=-np.inf))
            if new_pts:
                pool = np.vstack([pool, np.array(new_pts)])
            Gn, gn = cand[add], off[add]
            G = np.vstack([G, Gn])
            g = np.concatenate([g, gn])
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
                    G = np.vstack([G, red.Ae, -red.Ae])
                    g = np.concatenate([g, red.be, -red.be])
                last_reduced = G.shape[0]
                oracle = SupportOracle(G, g)
            history.append(G.shape[0])
            if prog is not None:
                prog.step(k, G.shape[0], alive.size)
            if alive.size == 0:
                # an exact stop is claimed only where the theory allows one: with an eigenvalue of
                # modulus >= 1 and no contraction the set is in general not finitely determined, and a
                # row that cuts "nothing" in floating point is an artefact of nearly parallel rows.
                # Rows dropped with a clear margin (every cut < -max(tol, 1e-9)) are no such artefact:
                # their successors stay redundant with that margin (module docstring), so the stop is
                # exact whatever the eigenvalues (e.g. an invariant strip along an unstable direction)
                exact_possible = not (unit or unstable) or (contraction is not None and np.all(
                    (np.abs(np.abs(ev_all) - 1) > 1e-9) | (np.abs(ev_all - 1) <= 1e-7)))
                exact_possible |= pruned_viol < -max(tol, 1e-9)
                if pruned_viol <= 1e-10 and not exact_possible and n <= 4:
                    # the set may still be exactly invariant (e.g. X itself): check its vertices
                    exact_possible = _vertex_violation(A, c, G, g) <= 1e-12
                reason = "finitely determined" if pruned_viol <= 1e-10 and exact_possible else "tolerance"
                break
        n_lps = counter.total
    if reason == "empty":
        _check_not_spuriously_empty(A, c, F, f, G, g, k)
        return empty(k, n_lps, history)
    O = Polytope._from_h(G, g).minimal()
    maxviol = step_cut if reason == "max_iter" else pruned_viol
    inf = InvariantSetInfo(reason != "max_iter", reason, k, float(maxviol), unit, n_lps, tuple(history),
                           tol, contraction, unstable_eigenvalues=unstable)
    return O, inf


_POOL = 200  # earlier LP maximisers kept as witnesses
# redundant rows are removed during the iteration only beyond this many rows (and 4x the rows
# after the previous removal).  A removal costs about as much as the final minimal form, and
# highspy's LPs grow slowly with the row count: 200 made the 8-state sliding domains of
# benchmarks/invsets.py 1.4-2.4x slower than 800 (e.g. MIMO n=8 𝒮̄ 166 ms vs 69-75 ms), while
# slowly converging 5-8-state MPI sets with 200-400 facets took about the same time either way
# (Intel Xeon, 2026-12-15).
_REDUCE_ROWS = 800


def _vertex_violation(A, c, G, g) -> float:
    """Largest ``G (A v + c) - g`` over the vertices ``v`` of ``{G x <= g}`` (inf if unbounded)."""
    try:
        V = Polytope._from_h(G, g).vertices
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


def _exact_max(a, G, g):
    """max a.x s.t. G x <= g in exact rational arithmetic; returns (value or None if unbounded)."""
    rows = [[gi] + [-v for v in Gi] for Gi, gi in zip(G, g)]
    rows.append([Fraction(0)] + list(a))
    lp = cdd.gmp.linprog_from_array(rows, obj_type=cdd.LPObjType.MAX)
    cdd.gmp.linprog_solve(lp, solver=cdd.LPSolverType.CRISS_CROSS)  # see invsets.geometry.lp
    st = lp.status
    if st == cdd.LPStatusType.OPTIMAL:
        return lp.obj_value
    if st in (cdd.LPStatusType.INCONSISTENT, cdd.LPStatusType.STRUC_INCONSISTENT):
        return "infeasible"
    return None  # unbounded


def _exact_nullspace_one(Aq):
    n = len(Aq)
    return Q.nullspace([[Aq[i][j] - (1 if i == j else 0) for j in range(n)] for i in range(n)])


def _mpi_exact(Aq, X, cq, max_iter, contraction, unit, constraints_exact=None, unstable=(), prog=None):
    n = len(Aq)

    def empty(k, n_lps=0, history=()):
        return Polytope.empty(n), InvariantSetInfo(True, "empty", k, 0.0, unit, n_lps, tuple(history), 0.0,
                                                   contraction, True, unstable)

    if constraints_exact is not None:
        Fq = [list(r) for r in constraints_exact[0]]
        fq = list(constraints_exact[1])
    else:
        F, f = _constraint_rows(X)
        if F is None:
            return empty(0)
        Fq = Q.to_fraction_matrix(F)
        fq = Q.to_fraction_vector(f)
    G, g = [list(r) for r in Fq], list(fq)
    if contraction is not None:
        lam = Fraction(str(contraction))
        Pi = _exact_projector(Aq)
        T = Q.matmul(Fq, Pi)
        for row, fi in zip(T, fq):
            if any(v != 0 for v in row):
                G.append(row)
                g.append(lam * fi)
            elif lam * fi < 0:
                return empty(0)
    Mk = Q.identity(n)
    ck = [Fraction(0)] * n
    history, n_lps = [], 0
    reason, k, maxviol = "max_iter", 0, float("inf")
    for k in range(1, max_iter + 1):
        ck = [a + b for a, b in zip(Q.matvec(Aq, ck), cq)]
        Mk = Q.matmul(Aq, Mk)
        cand = Q.matmul(Fq, Mk)
        off = [fi - v for fi, v in zip(fq, Q.matvec(Fq, ck))]
        added = 0
        maxviol = float("-inf")
        for a, bi in zip(cand, off):
            if all(v == 0 for v in a):
                if bi < 0:
                    reason = "empty"
                    break
                continue
            val = _exact_max(a, G, g)
            n_lps += 1
            if val == "infeasible":
                reason = "empty"
                break
            viol = None if val is None else val - bi
            maxviol = max(maxviol, float("inf") if viol is None else float(viol))
            if viol is None or viol > 0:
                G.append(a)
                g.append(bi)
                added += 1
        if reason == "empty":
            break
        if added:
            G, g = _exact_reduce(G, g)
        history.append(len(G))
        if prog is not None:
            prog.step(k, len(G))
        if not added:
            reason = "finitely determined"
            break
    if reason == "empty":
        return empty(k, n_lps, history)
    O = Polytope._from_exact(G, g)
    return O, InvariantSetInfo(reason != "max_iter", reason, k, maxviol, unit, n_lps, tuple(history), 0.0,
                               contraction, True, unstable)


def _exact_reduce(G, g):
    """Irredundant subset of rational rows (cddlib GMP redundancy removal)."""
    rows = [[gi] + [-v for v in Gi] for Gi, gi in zip(G, g)]
    mat = cdd.gmp.matrix_from_array(rows, rep_type=cdd.RepType.INEQUALITY)
    cdd.gmp.matrix_redundancy_remove(mat)
    out = mat.array
    return [[-v for v in r[1:]] for r in out], [r[0] for r in out]
