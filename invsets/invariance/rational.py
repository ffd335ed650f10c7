"""Small exact linear algebra over :class:`fractions.Fraction` (for certificates).

Matrices are lists of lists of ``Fraction``.  Floats are converted with
``Fraction(float)``, which is exact: the rational number *is* the binary
floating-point value.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

__all__ = ["to_fraction_matrix", "to_fraction_vector", "matmul", "matvec", "nullspace", "inverse", "identity"]


def _q(v) -> Fraction:
    if isinstance(v, Fraction):
        return v
    if isinstance(v, (int, np.integer)):
        return Fraction(int(v))
    return Fraction(float(v))


def to_fraction_matrix(M) -> list[list[Fraction]]:
    """Exact rational copy of a matrix (floats, ints or Fractions)."""
    if isinstance(M, np.ndarray) and M.dtype != object:
        M = M.tolist()
    return [[_q(v) for v in row] for row in M]


def to_fraction_vector(v) -> list[Fraction]:
    if isinstance(v, np.ndarray) and v.dtype != object:
        v = v.tolist()
    return [_q(x) for x in v]


def identity(n: int) -> list[list[Fraction]]:
    return [[Fraction(int(i == j)) for j in range(n)] for i in range(n)]


def matmul(A, B):
    Bt = list(zip(*B))
    return [[sum((a * b for a, b in zip(row, col)), Fraction(0)) for col in Bt] for row in A]


def matvec(A, x):
    return [sum((a * b for a, b in zip(row, x)), Fraction(0)) for row in A]


def _rref(M):
    M = [list(r) for r in M]
    rows, cols = len(M), len(M[0]) if M else 0
    piv = []
    r = 0
    for c in range(cols):
        p = next((i for i in range(r, rows) if M[i][c] != 0), None)
        if p is None:
            continue
        M[r], M[p] = M[p], M[r]
        inv = 1 / M[r][c]
        M[r] = [v * inv for v in M[r]]
        for i in range(rows):
            if i != r and M[i][c] != 0:
                f = M[i][c]
                M[i] = [a - f * b for a, b in zip(M[i], M[r])]
        piv.append(c)
        r += 1
        if r == rows:
            break
    return M, piv


def nullspace(M) -> list[list[Fraction]]:
    """Basis of the right null space of ``M`` (as a list of column vectors)."""
    cols = len(M[0])
    R, piv = _rref(M)
    free = [c for c in range(cols) if c not in piv]
    basis = []
    for fcol in free:
        v = [Fraction(0)] * cols
        v[fcol] = Fraction(1)
        for i, pc in enumerate(piv):
            v[pc] = -R[i][fcol]
        basis.append(v)
    return basis


def inverse(M):
    n = len(M)
    aug = [list(row) + [Fraction(int(i == j)) for j in range(n)] for i, row in enumerate(M)]
    R, piv = _rref(aug)
    if piv[:n] != list(range(n)):
        raise ZeroDivisionError("matrix is singular")
    return [row[n:] for row in R]
