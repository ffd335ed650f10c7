"""Helpers for users' own tests."""

from __future__ import annotations

from .geometry.polytope import Polytope
from .geometry.predicates import inclusion_margin
from .tolerance import Tolerance, as_tolerance

__all__ = ["assert_polytopes_equal"]


def assert_polytopes_equal(P: Polytope, Q: Polytope, atol: float | Tolerance | None = 1e-7) -> None:
    """Assert that ``P`` and ``Q`` are the same set, up to ``atol``.

    Compares sets (two inclusions through support functions), not arrays, and
    reports both inclusion margins when it fails.

    >>> from invsets import Polytope, assert_polytopes_equal
    >>> assert_polytopes_equal(Polytope.box([0], [1]), Polytope.from_vertices([[1], [0]]))
    """
    tol = as_tolerance(atol)
    if P.n != Q.n:
        raise AssertionError(f"sets live in R^{P.n} and R^{Q.n}")
    if P.is_empty != Q.is_empty:
        raise AssertionError(f"one set is empty and the other is not (P empty: {P.is_empty}, Q empty: {Q.is_empty})")
    if P.is_empty:
        return
    m_pq, m_qp = inclusion_margin(P, Q), inclusion_margin(Q, P)
    if m_pq < -tol.atol or m_qp < -tol.atol:
        raise AssertionError(
            f"sets differ: P sticks out of Q by {max(0.0, -m_pq):.3g}, Q sticks out of P by "
            f"{max(0.0, -m_qp):.3g} (atol {tol.atol:.3g})"
        )
