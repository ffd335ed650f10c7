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
along an unstable direction, say.  A stop whose dropped rows cut by at most
1e-10 is also checked for exact invariance (to 1e-12): the rows dropped without
a clear margin are proved to hold on the final set by the duals of one LP each
(every row of the final set is a row of ``X`` or an added candidate, so its
successor was a candidate of the next step), and where that proof fails, the
vertices of the final set decide in up to four dimensions (a set such as a box
that is invariant itself, or sliding domains whose rows of the conserved
quantity map onto themselves).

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

Layout: this module holds the public function and its argument checks; the diagnostics
(:class:`InvariantSetInfo`, the warning) live in ``_mpi_info``, the spectral helpers
(:func:`steady_state_projector`, eigenvalue classification) in ``_spectral``, the engines in
``_mpi_float`` and ``_mpi_exact``.  Every name is re-exported here.
"""

from __future__ import annotations

import warnings

import numpy as np

from .. import _validate as check
from ..errors import ArgumentTypeError, AssumptionError, DimensionError, NonFiniteError
from ..geometry.polytope import Polytope
from ..interop.control import is_system, state_matrix
from ..progress import reporter
from . import rational as Q
from ._mpi_exact import _exact_max, _exact_reduce, _mpi_exact
from ._mpi_float import (
    _POOL,
    _REDUCE_ROWS,
    _check_not_spuriously_empty,
    _constraint_rows,
    _equilibrium_in,
    _mpi_float,
    _ray_points,
    _symmetry,
    _vertex_violation,
)
from ._mpi_info import FiniteDeterminationWarning, InvariantSetInfo, _face_distance, _warning_text
from ._spectral import (
    _exact_nullspace_one,
    _exact_projector,
    _fmt_eigs,
    _marginal_and_unstable,
    steady_state_projector,
)

__all__ = [
    "max_positive_invariant",
    "InvariantSetInfo",
    "FiniteDeterminationWarning",
    "steady_state_projector",
]

# the public objects are documented and pickled under this module's name, where they lived before
for _obj in (InvariantSetInfo, FiniteDeterminationWarning, steady_state_projector):
    _obj.__module__ = __name__
del _obj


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
