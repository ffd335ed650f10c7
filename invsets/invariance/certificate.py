"""Exact invariance certificates and the MPI "sandwich".

:func:`certify_invariance` decides ``A P + c ⊆ P`` exactly: the vertices (and
rays, lines) of ``P`` are enumerated in rational arithmetic by cddlib's GMP
mode, mapped with :class:`fractions.Fraction` products, and checked against
every row of ``P``.  The rational data is the set's exact H-representation
when it was computed in rational arithmetic (``max_positive_invariant(...,
exact=True)``), else its floating-point H-representation read as exact
rationals; the report says which.

Why both matter: a set computed in floating point and stored with float rows
generally fails an exact check by ~1e-16, because invariant sets have vertices
whose images lie exactly on their boundary; the exact verdict is meaningful
only for sets computed exactly (or with a margin).  The floating-point worst
violation is reported in either case.

:func:`mpi_sandwich` brackets the true MPI set between an exactly invariant
inner set (λ-contractive MPI computed in rational arithmetic) and the last
iterate of the tolerance-stopped iteration (every iterate contains the MPI
set, and dropping rows that cut by less than ``tol`` only enlarges it), and
bounds their Hausdorff distance.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import math

import numpy as np

from .. import _validate as check
from ..errors import ArgumentTypeError, DimensionError, EmptySetError
from ..geometry.cddwrap import exact_h_to_v
from ..geometry.polytope import Polytope
from . import rational as Q
from .mpi import InvariantSetInfo, _validate, max_positive_invariant

__all__ = ["certify_invariance", "InvarianceCertificate", "mpi_sandwich", "Sandwich", "hausdorff_distance"]


@dataclass(frozen=True)
class InvarianceCertificate:
    """Result of :func:`certify_invariance`.

    Attributes
    ----------
    invariant : bool
        Exact verdict: every vertex maps into the set (and rays/lines into its
        recession cone / lineality space) in rational arithmetic.
    max_violation : float
        Largest normalised amount ``(g_i (A v + c) - g_i) / |g_i|`` by which a
        point of the set is mapped beyond a row, in floating point (``<= 0``:
        inside).  For an unbounded set it is attained at a vertex, unless a ray
        or line is mapped out of the recession cone / lineality space: then the
        images leave the set by arbitrarily much and it is ``inf``.
    exact_violation : Fraction or None
        The same maximum (unnormalised rows) in exact arithmetic; ``None`` when
        it is unbounded (``max_violation == inf``).
    n_vertices, n_rows : int
    source : str
        Which rational H-representation was checked.
    """

    invariant: bool
    max_violation: float
    exact_violation: Fraction
    n_vertices: int
    n_rows: int
    source: str
    arithmetic: str = "rational: cddlib GMP vertex enumeration, fractions.Fraction products"

    def __bool__(self) -> bool:
        return self.invariant


def _exact_rows(P: Polytope):
    ex = P.exact_hrep()
    if ex is not None:
        G, g = [list(r) for r in ex[0]], list(ex[1])
        return G, g, [], [], "exact rational H-representation (computed in rational arithmetic)"
    A, b, Ae, be = P._h()
    return (Q.to_fraction_matrix(A), Q.to_fraction_vector(b), Q.to_fraction_matrix(Ae),
            Q.to_fraction_vector(be), "floating-point H-representation read as exact rationals")


def certify_invariance(P: Polytope, A, c=None) -> InvarianceCertificate:
    """Exact check of positive invariance ``A x + c in P`` for all ``x in P``.

    Parameters
    ----------
    P : Polytope
    A : array_like, shape (n, n)
        Floats (taken at their exact binary value) or ``Fraction`` entries.
    c : array_like, shape (n,), optional

    Returns
    -------
    InvarianceCertificate

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import Polytope, certify_invariance
    >>> cert = certify_invariance(Polytope.box([-1, -1], [1, 1]), np.array([[0.5, 0.5], [-0.5, 0.5]]))
    >>> cert.invariant, cert.max_violation
    (True, 0.0)
    """
    if not isinstance(P, Polytope):
        raise ArgumentTypeError(f"P must be a Polytope, got {type(P).__name__}")
    n = P.n
    Aobj = np.asarray(A, dtype=object) if not isinstance(A, np.ndarray) else A
    if Aobj.shape != (n, n):
        raise DimensionError(f"A must be {n}x{n} for a set in R^{n}, got shape {np.shape(A)}")
    if P.is_empty:
        raise EmptySetError("certify_invariance: the set is empty (trivially invariant); nothing to certify")
    Aq = Q.to_fraction_matrix(Aobj)
    cq = [Fraction(0)] * n if c is None else Q.to_fraction_vector(np.asarray(c, dtype=object).ravel())
    G, g, Ge, ge, source = _exact_rows(P)
    V, R, L = exact_h_to_v(G, g, Ge if Ge else None, ge if Ge else None)
    rows = list(zip(G, g)) + list(zip(Ge, ge)) + [([-v for v in r], -b) for r, b in zip(Ge, ge)]
    norms = [float(np.linalg.norm([float(v) for v in r])) or 1.0 for r, _ in rows]
    worst_q = None
    worst_f = -np.inf
    ok = True
    for v in V:
        w = [a + b for a, b in zip(Q.matvec(Aq, v), cq)]
        for (r, bi), nr in zip(rows, norms):
            d = sum((x * y for x, y in zip(r, w)), Fraction(0)) - bi
            if worst_q is None or d > worst_q:
                worst_q = d
            worst_f = max(worst_f, float(d) / nr)
            if d > 0:
                ok = False
    # a ray r with g_i (A r) > 0 (a line l with g_i (A l) != 0) carries the images A (v + t r) + c
    # beyond row i by an amount growing linearly in t: the violation has no finite maximum
    escapes = False
    for ray in R:
        w = Q.matvec(Aq, ray)
        for r, _ in rows:
            if sum((x * y for x, y in zip(r, w)), Fraction(0)) > 0:
                escapes = True
    for line in L:
        w = Q.matvec(Aq, line)
        for r, _ in rows:
            if sum((x * y for x, y in zip(r, w)), Fraction(0)) != 0:
                escapes = True
    if escapes:
        return InvarianceCertificate(False, math.inf, None, len(V), len(rows), source)
    return InvarianceCertificate(ok, float(worst_f), worst_q if worst_q is not None else Fraction(0),
                                 len(V), len(rows), source)


def hausdorff_distance(inner: Polytope, outer: Polytope) -> float:
    """Hausdorff distance between bounded sets with ``inner ⊆ outer``: ``max_{v in vert(outer)} dist(v, inner)``.

    The distance to a convex set is a convex function, so its maximum over
    ``outer`` is attained at a vertex; each distance is a small QP (cvxpy + Clarabel).
    """
    import cvxpy as cp

    can = inner._canon()
    x = cp.Variable(inner.n)
    v = cp.Parameter(inner.n)
    cons = [can.A @ x <= can.b]
    if can.Ae.shape[0]:
        cons.append(can.Ae @ x == can.be)
    prob = cp.Problem(cp.Minimize(cp.sum_squares(x - v)), cons)
    best = 0.0
    for vert in outer.vertices:
        if inner.contains(vert, tol=1e-12):
            continue
        v.value = vert
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12)
        best = max(best, float(np.linalg.norm(vert - x.value)))
    return best


@dataclass(frozen=True)
class Sandwich:
    """``inner ⊆ O_inf ⊆ outer`` with ``hausdorff`` = d_H(inner, outer) bounding both gaps."""

    inner: Polytope
    outer: Polytope
    hausdorff: float
    inner_certificate: InvarianceCertificate
    inner_info: InvariantSetInfo
    outer_info: InvariantSetInfo


def mpi_sandwich(A, X: Polytope, c=None, *, tol: float = 1e-6, contraction: float = 0.99,
                 max_iter: int = 500, exact_inner: bool = True, constraints_exact=None,
                 progress=None) -> Sandwich:
    """Bracket the MPI set: exactly invariant inner set, outer iterate, and their Hausdorff distance.

    ``inner`` is the λ-contractive MPI set (``contraction``), computed in
    rational arithmetic when ``exact_inner`` and certified by
    :func:`certify_invariance`; it is invariant and lies in ``X``, hence inside
    the true MPI set.  ``outer`` is the tolerance-stopped iterate, which
    contains the true MPI set.  ``A`` may hold ``Fraction`` entries (then the
    inner set and its certificate use them exactly; see
    :meth:`invsets.SlidingDesign.exact`), and ``constraints_exact`` gives ``X``'s
    rows as rationals.  ``tol``, ``contraction`` and ``max_iter`` are checked as
    in :func:`max_positive_invariant` (:class:`~invsets.errors.ParameterError`).
    ``progress`` is passed to both iterations (outer first, then inner; see
    :mod:`invsets.progress`).
    """
    fn = "mpi_sandwich"
    tol = check.nonneg_float(tol, "tol", func=fn, hint=" (default 1e-6)")
    contraction = check.open_unit(contraction, "contraction", func=fn, hint=" (default 0.99)")
    max_iter = check.positive_int(max_iter, "max_iter", func=fn)
    A_in = A
    A, c = _validate(A, X, c)
    outer, oinf = max_positive_invariant(A, X, c, tol=tol, max_iter=max_iter, info=True, warn=False,
                                         progress=progress)
    cval = contraction if any(abs(e) >= 1 - 1e-9 for e in np.linalg.eigvals(A)) else None
    inner, iinf = max_positive_invariant(A_in if exact_inner else A, X, c, contraction=cval, exact=exact_inner,
                                         max_iter=max_iter, info=True, warn=False,
                                         constraints_exact=constraints_exact, progress=progress)
    cert = certify_invariance(inner, A_in if exact_inner else A, c)
    return Sandwich(inner, outer, hausdorff_distance(inner, outer), cert, iinf, oinf)
