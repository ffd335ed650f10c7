"""The exact engine of :func:`~invsets.invariance.mpi.max_positive_invariant` (``exact=True``):
Gilbert-Tan in rational arithmetic with cddlib's GMP LPs and redundancy removal."""

from __future__ import annotations

from fractions import Fraction

import cdd
import cdd.gmp

from ..geometry.polytope import Polytope
from . import rational as Q
from ._mpi_float import _constraint_rows
from ._mpi_info import InvariantSetInfo
from ._spectral import _exact_projector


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
