"""Pre-sets, N-step controllable sets and the maximal control invariant set.

For ``x+ = A x + B u`` with ``x in X`` and ``u in U`` (thesis definition 2.2;
Borrelli, Bemporad & Morari, *Predictive Control for Linear and Hybrid
Systems*, 2017, ch. 10):

* ``Pre(T) = {x : exists u in U with A x + B u in T}``: the projection onto
  ``x`` of the lifted polyhedron ``{(x, u) : u in U, A x + B u in T}``;
* ``K_1(T) = Pre(T) ∩ X`` (one-step controllable set), ``K_N(T)`` by
  recursion;
* ``C_inf``: ``C_0 = X``, ``C_{k+1} = C_k ∩ Pre(C_k)`` until
  ``C_k ⊆ Pre(C_k)`` up to ``tol``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .. import _validate as check
from ..errors import DimensionError, NonFiniteError
from ..geometry.lp import count_lps
from ..geometry.polytope import Polytope
from ..geometry.predicates import inclusion_margin
from ..geometry.projection import PROJECTION_METHODS, project
from ..interop.control import input_matrices, is_system
from ..progress import reporter
from .mpi import FiniteDeterminationWarning

__all__ = [
    "pre_set",
    "one_step_controllable_set",
    "n_step_controllable_set",
    "max_control_invariant",
    "ControlInvariantInfo",
]


def _system(A, B, target: Polytope, U):
    if is_system(A):  # a StateSpace gives A and B (invsets.interop)
        A, B = input_matrices(A, B, "the controllable-set functions")
    A = np.atleast_2d(np.asarray(A, dtype=float))
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise DimensionError(f"A must be square, got shape {A.shape}")
    n = A.shape[0]
    if not isinstance(target, Polytope) or target.n != n:
        raise DimensionError(f"the target set must be a Polytope in R^{n}")
    if B is None:
        B = np.zeros((n, 0))
    B = np.asarray(B, dtype=float)
    if B.ndim == 1:
        B = B.reshape(n, -1)
    if B.shape[0] != n:
        raise DimensionError(f"B must have {n} rows, got shape {B.shape}")
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise NonFiniteError("A or B contains NaN or inf")
    m = B.shape[1]
    if m and (U is None or not isinstance(U, Polytope) or U.n != m):
        raise DimensionError(f"U must be a Polytope in R^{m} (B has {m} columns)")
    return A, B, n, m


def pre_set(A, B, target: Polytope, X: Polytope | None = None, U: Polytope | None = None,
            method: str = "auto") -> Polytope:
    """``Pre(target) = {x : exists u in U, A x + B u in target}``, intersected with ``X`` if given.

    ``B=None`` gives the autonomous pre-set ``{x : A x in target}`` (a preimage,
    no projection) -- unless ``A`` is a discrete-time python-control ``StateSpace``, whose
    ``B`` is then used (:mod:`invsets.interop`; for the autonomous pre-set of a system pass
    its matrix, ``pre_set(sys.A, None, target)``).  ``method`` (one of ``"auto"``, ``"vertex"``, ``"fourier"``,
    ``"cdd"``) is passed to :func:`invsets.project`; another value raises
    :class:`~invsets.errors.ParameterError`.

    >>> import numpy as np
    >>> from invsets import Polytope, pre_set
    >>> A, B = np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([[0.0], [1.0]])
    >>> T = Polytope.box([-1, -1], [1, 1])
    >>> P = pre_set(A, B, T, U=Polytope.box([-0.5], [0.5]))
    >>> P.contains([-1.0, 1.4]), P.contains([-1.5, 1.6]), P.n_facets   # {|x1 + x2| <= 1, |x2| <= 1.5}
    (True, False, 4)
    """
    check.choice(method, "method", PROJECTION_METHODS, func="pre_set")
    A, B, n, m = _system(A, B, target, U)
    if X is not None and (not isinstance(X, Polytope) or X.n != n):
        raise DimensionError(f"X must be a Polytope in R^{n}")
    T = target._canon()
    if T.empty:
        return Polytope.empty(n)
    if m == 0:
        P = target.preimage(A)
        return P if X is None else P & X
    Uc = U._canon()
    if Uc.empty:
        return Polytope.empty(n)
    AB = np.hstack([A, B])
    rows = [T.A @ AB, np.hstack([np.zeros((Uc.A.shape[0], n)), Uc.A])]
    offs = [T.b, Uc.b]
    eq_rows = [T.Ae @ AB, np.hstack([np.zeros((Uc.Ae.shape[0], n)), Uc.Ae])]
    eq_offs = [T.be, Uc.be]
    if X is not None:
        Xc = X._canon()
        rows.append(np.hstack([Xc.A, np.zeros((Xc.A.shape[0], m))]))
        offs.append(Xc.b)
        eq_rows.append(np.hstack([Xc.Ae, np.zeros((Xc.Ae.shape[0], m))]))
        eq_offs.append(Xc.be)
    lifted = Polytope._from_h(np.vstack(rows), np.concatenate(offs), np.vstack(eq_rows), np.concatenate(eq_offs))
    return project(lifted, list(range(n)), method=method).minimal()


def one_step_controllable_set(A, B, target: Polytope, X: Polytope, U: Polytope) -> Polytope:
    """``K_1(target) = Pre(target) ∩ X``: states in ``X`` that one admissible input brings into ``target``."""
    return pre_set(A, B, target, X=X, U=U)


def n_step_controllable_set(A, B, target: Polytope, X: Polytope, U: Polytope, N: int, *,
                            progress=None) -> Polytope:
    """``K_N(target)``: states of ``X`` steerable into ``target`` in ``N`` admissible steps.

    ``K_0 = target ∩ X``, ``K_j = Pre(K_{j-1}) ∩ X``; ``N`` is an integer ``>= 0``
    (else :class:`~invsets.errors.ParameterError`).  ``progress`` (``None``: silent,
    ``True``: a bar on stderr, or a callable receiving an
    :class:`invsets.progress.ProgressInfo` with ``total = N`` and ``rows`` the
    inequalities of ``K_j``) reports each step; see :mod:`invsets.progress`.
    """
    fn = "n_step_controllable_set"
    N = check.nonneg_int(N, "N", func=fn)
    K = (target & X).minimal()
    with reporter(progress, fn, N) as prog:
        for j in range(1, N + 1):
            K = pre_set(A, B, K, X=X, U=U)
            prog.step(j, K.n_facets)
        if prog.active:
            prog.finish("empty" if K.is_empty else "done", N, K.n_facets)
    return K


@dataclass(frozen=True)
class ControlInvariantInfo:
    """Diagnostics of :func:`max_control_invariant` (fields as in :class:`InvariantSetInfo`).

    ``iterations`` is the number of steps run: step ``k`` compares ``C_{k-1}`` with
    ``Pre(C_{k-1})``, so a finitely determined stop at step ``k`` means that ``C_{k-1}`` is
    control invariant (:attr:`determinedness_index` ``= k - 1``).  ``margin`` is the inclusion
    margin of ``C_k`` in ``Pre(C_k)`` at the stop (``>= -tol`` when converged).
    """

    converged: bool
    reason: str
    iterations: int
    margin: float
    n_lps: int
    facets_per_iteration: tuple

    @property
    def determinedness_index(self) -> int | None:
        """``iterations - 1`` when ``reason == "finitely determined"``, else ``None``."""
        return self.iterations - 1 if self.reason == "finitely determined" else None


def max_control_invariant(A, B, X: Polytope, U: Polytope, *, tol: float = 1e-6, max_iter: int = 200,
                          info: bool = False, warn: bool = True, progress=None):
    """Maximal control invariant set ``C_inf`` of ``x+ = A x + B u``, ``x in X``, ``u in U``.

    Iterates ``C_{k+1} = C_k ∩ Pre(C_k)`` from ``C_0 = X`` and stops when
    ``C_k ⊆ Pre(C_k)`` up to ``tol`` (then ``C_k`` is control invariant up to
    ``tol``; exactly when the margin is ``>= 0``).  At most ``max_iter`` steps.
    ``tol`` is a finite number ``>= 0`` (``0``: stop only on an inclusion without
    tolerance) and ``max_iter`` an integer ``>= 1``; other values raise
    :class:`~invsets.errors.ParameterError`.  ``progress`` (``None``: silent,
    ``True``: a bar on stderr, or a callable receiving an
    :class:`invsets.progress.ProgressInfo` after each step, ``rows`` the
    inequalities of ``C_k``) does not change the result; see :mod:`invsets.progress`.

    >>> import numpy as np
    >>> from invsets import Polytope, max_control_invariant
    >>> A, B = np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([[0.0], [1.0]])
    >>> U = Polytope.box([-1], [1])
    >>> C, inf = max_control_invariant(A, B, Polytope.box([-5, -5], [5, 5]), U, info=True)
    >>> inf.converged, C.issubset(pre_set(A, B, C, U=U))
    (True, True)
    """
    fn = "max_control_invariant"
    tol = check.nonneg_float(tol, "tol", func=fn, hint=" (default 1e-6)")
    max_iter = check.positive_int(max_iter, "max_iter", func=fn)
    A, B, n, m = _system(A, B, X, U)
    C = X.minimal()
    history = []
    reason, margin, k = "max_iter", -np.inf, 0
    with count_lps() as counter, reporter(progress, fn, None) as prog:
        for k in range(1, max_iter + 1):
            P = pre_set(A, B, C, U=U)
            margin = inclusion_margin(C, P)
            if C.is_empty:
                reason = "empty"
                break
            if margin >= -tol:
                reason = "finitely determined" if margin >= -1e-10 else "tolerance"
                break
            C = (C & P).minimal()
            history.append(C.n_facets)
            prog.step(k, C.n_facets)
            if C.is_empty:
                reason = "empty"
                break
        n_lps = counter.total
        prog.finish(reason, k, C.n_facets)
    res = ControlInvariantInfo(reason != "max_iter", reason, k, float(margin), n_lps, tuple(history))
    if warn and reason == "max_iter":
        warnings.warn(
            f"max_control_invariant: no convergence in {max_iter} steps (inclusion margin {margin:.3g}); "
            "the result is an outer approximation of C_inf",
            FiniteDeterminationWarning,
            stacklevel=2,
        )
    return (C, res) if info else C
