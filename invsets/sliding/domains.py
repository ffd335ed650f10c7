"""The sliding-domain sets of chapter 4: 𝒯 (4.11), 𝒮 = proj_x 𝒯, 𝒮̄ (4.16), 𝒬ˢˢ (4.17).

All are computed with :func:`invsets.max_positive_invariant`; the keyword
arguments ``tol``, ``max_iter``, ``contraction``, ``exact``, ``info`` and ``warn``
are passed through (see its docstring for the tolerance stop and the
λ-contractive variant).  Both closed loops have unit eigenvalues (the
artificial reference is constant under (4.9); the sliding variable is
conserved under (4.14)), so the default tolerance stop warns.  With
``exact=True`` the iteration uses the design's rational matrices
(:meth:`SlidingDesign.exact`), so the result can be certified exactly against
``design.exact().A_eq`` / ``design.exact().Abar_eq``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _validate as check
from ..errors import ArgumentTypeError, AssumptionError, DimensionError
from ..geometry.polytope import Polytope
from ..geometry.projection import PROJECTION_METHODS
from ..invariance.mpi import max_positive_invariant
from .design import SlidingDesign

__all__ = [
    "equivalent_constraint_set",
    "invariant_sliding_domain",
    "sliding_domain_projection",
    "reduced_invariant_sliding_domain",
    "steady_state_sets",
    "SteadyStateSets",
]


def _check(design: SlidingDesign, X: Polytope, U: Polytope, need_origin: bool = True):
    if not isinstance(design, SlidingDesign):
        raise ArgumentTypeError(f"design must be a SlidingDesign, got {type(design).__name__}")
    if not isinstance(X, Polytope) or X.n != design.n:
        raise DimensionError(f"X must be a Polytope in R^{design.n}")
    if not isinstance(U, Polytope) or U.n != design.m:
        raise DimensionError(f"U must be a Polytope in R^{design.m}")
    if need_origin:
        for name, S in (("X", X), ("U", U)):
            if S.is_empty:
                raise AssumptionError(f"{name} is empty; the sets of chapter 4 need the origin in its interior")
            if not S.is_full_dim:
                raise AssumptionError(
                    f"{name} is flat: it has dimension {S.dim} in R^{S.n} within the tolerance policy (a set "
                    "thinner than about 1e-8 counts as flat, guide section 7); rescale the variables so that "
                    f"{name} has a size well above 1e-8, or give it full dimension"
                )
            if not S.is_bounded:
                raise AssumptionError(
                    f"{name} is unbounded; the sliding domains of chapter 4 take X and U as polytopes "
                    "(bounded sets containing the origin, section 4.2.1), and an unbounded "
                    f"{name} gives sets that are unbounded or not finitely determined.  Intersect "
                    f"{name} with a box of the physical range, e.g. {name} & Polytope.box(-l, l)"
                )
            # (a full-dimensional set's canonical rows have b > 0 exactly when 0 is interior)
            if np.any(S._canon().b <= 0):
                raise AssumptionError(
                    f"{name} must contain the origin in its interior (section 4.2.1); shift the coordinates "
                    "so that the operating point is at 0"
                )


def equivalent_constraint_set(design: SlidingDesign, X: Polytope, U: Polytope) -> Polytope:
    """``𝒲ᵉᵠ = {w = [x; r~] : x in X, K x + L r~ in U}`` (4.10), in ``R^(n+m)``."""
    _check(design, X, U, need_origin=False)
    n, m = design.n, design.m
    Wx = X.preimage(np.hstack([np.eye(n), np.zeros((n, m))]))
    Wu = U.preimage(np.hstack([design.K, design.L]))
    return Wx & Wu


def _exact_rows(P: Polytope):
    """Rows ``F x <= f`` of ``P`` (equalities as two rows) read exactly as rationals."""
    from ..invariance import rational as Q

    A, b, Ae, be = P._h()
    F = Q.to_fraction_matrix(A) + Q.to_fraction_matrix(Ae) + [[-v for v in r] for r in Q.to_fraction_matrix(Ae)]
    f = Q.to_fraction_vector(b) + Q.to_fraction_vector(be) + [-v for v in Q.to_fraction_vector(be)]
    return F, f


def _exact_constraints(Fx, fx, Fu, fu, KL):
    """Rational rows of ``{x in X, KL x in U}`` for ``x`` possibly augmented (Fx padded)."""
    from ..invariance import rational as Q

    k = len(KL[0])
    rows = [list(r) + [0] * (k - len(r)) for r in Fx]
    return rows + Q.matmul(Fu, KL), list(fx) + list(fu)


def invariant_sliding_domain(design: SlidingDesign, X: Polytope, U: Polytope, **kw):
    """Invariant sliding domain 𝒯 (4.11): MPI set of (4.9) in 𝒲ᵉᵠ, a set of ``w = [x; r~]``.

    >>> from invsets import SlidingDesign, Polytope, invariant_sliding_domain
    >>> d = SlidingDesign([[0.7, 0.5], [-0.8, 1.6]], [[0], [0.7]], [[1, 0]], [[-0.6, 1.0]])
    >>> T = invariant_sliding_domain(d, Polytope.box([-1, -1], [1, 1]), Polytope.box([-1], [1]), warn=False)
    >>> T.n, T.n_facets, T.n_vertices      # thesis section 4.4.1: 12 inequalities, 20 vertices
    (3, 12, 20)
    """
    _check(design, X, U)
    W = equivalent_constraint_set(design, X, U)
    if kw.get("exact"):
        ex = design.exact()
        Fx, fx = _exact_rows(X)
        Fu, fu = _exact_rows(U)
        KL = [list(k) + list(l) for k, l in zip(ex.K, ex.L)]
        kw["constraints_exact"] = _exact_constraints(Fx, fx, Fu, fu, KL)
        return max_positive_invariant(np.array(ex.A_eq, dtype=object), W, **kw)
    return max_positive_invariant(design.A_eq, W, **kw)


def sliding_domain_projection(T: Polytope, design: SlidingDesign, method: str = "auto") -> Polytope:
    """``𝒮 = proj_x 𝒯`` (section 4.2.3): the states for which some artificial reference makes ``[x; r~] in 𝒯``.

    ``method`` is one of ``"auto"``, ``"vertex"``, ``"fourier"``, ``"cdd"`` (see :func:`invsets.project`).
    """
    check.choice(method, "method", PROJECTION_METHODS, func="sliding_domain_projection")
    if T.n != design.n + design.m:
        raise DimensionError(f"T must live in R^{design.n + design.m} (w = [x; r~])")
    return T.project(list(range(design.n)), method=method).minimal()


def reduced_invariant_sliding_domain(design: SlidingDesign, X: Polytope, U: Polytope, **kw):
    """Reduced invariant sliding domain 𝒮̄ (4.16): MPI set of (4.14) in ``X ∩ {K̄ x in U}`` (4.15).

    >>> from invsets import SlidingDesign, Polytope, reduced_invariant_sliding_domain
    >>> d = SlidingDesign([[0.7, 0.5], [-0.8, 1.6]], [[0], [0.7]], [[1, 0]], [[-0.6, 1.0]])
    >>> S = reduced_invariant_sliding_domain(d, Polytope.box([-1, -1], [1, 1]), Polytope.box([-1], [1]), warn=False)
    >>> S.n_facets, S.n_vertices           # thesis section 4.4.1: 6 inequalities, 6 vertices
    (6, 6)
    """
    _check(design, X, U)
    Xeq = X & U.preimage(design.Kbar)
    if kw.get("exact"):
        ex = design.exact()
        Fx, fx = _exact_rows(X)
        Fu, fu = _exact_rows(U)
        kw["constraints_exact"] = _exact_constraints(Fx, fx, Fu, fu, ex.Kbar)
        return max_positive_invariant(np.array(ex.Abar_eq, dtype=object), Xeq, **kw)
    return max_positive_invariant(design.Abar_eq, Xeq, **kw)


@dataclass(frozen=True)
class SteadyStateSets:
    """The set 𝒬ˢˢ of feasible steady states (4.17) and its projections 𝒳ˢˢ, 𝒰ˢˢ, 𝒴ˢˢ."""

    Q: Polytope
    X: Polytope
    U: Polytope
    Y: Polytope


def steady_state_sets(design: SlidingDesign, X: Polytope, U: Polytope) -> SteadyStateSets:
    """𝒬ˢˢ (4.17) in ``R^(n+2m)`` (``q = [x; u; y]``) and its projections on ``x``, ``u`` and ``y``.

    The steady states form a line (segment) per output through the origin:
    ``q = [N; M; I] r`` (4.18), so 𝒬ˢˢ is an ``m``-dimensional polytope.
    """
    _check(design, X, U, need_origin=False)
    n, m = design.n, design.m
    Aeq = np.block([[design.A - np.eye(n), design.B, np.zeros((n, m))],
                    [design.C, np.zeros((m, m)), -np.eye(m)]])
    Qx = X.preimage(np.hstack([np.eye(n), np.zeros((n, 2 * m))]))
    Qu = U.preimage(np.hstack([np.zeros((m, n)), np.eye(m), np.zeros((m, m))]))
    Qs = (Qx & Qu & Polytope(np.zeros((0, n + 2 * m)), np.zeros(0), Aeq, np.zeros(n + m))).minimal()
    return SteadyStateSets(
        Qs,
        Qs.project(list(range(n))).minimal(),
        Qs.project(list(range(n, n + m))).minimal(),
        Qs.project(list(range(n + m, n + 2 * m))).minimal(),
    )
