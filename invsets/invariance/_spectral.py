"""Spectral helpers of the invariant-set iterations: the steady-state projector (float and
exact) and the eigenvalues of modulus one or more, with their formatting for messages."""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from .. import _validate as check
from ..errors import AssumptionError
from . import rational as Q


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


def _exact_nullspace_one(Aq):
    n = len(Aq)
    return Q.nullspace([[Aq[i][j] - (1 if i == j else 0) for j in range(n)] for i in range(n)])
