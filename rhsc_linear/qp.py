"""Parametric QP data in Clarabel's form and the solver back ends.

A controller's QP at time ``k`` depends on the measured state and the
reference only through a parameter vector ``p`` (``p = [x(k); r_k]`` for
(4.22)/(4.23), ``p = [x(k); θ]`` for (2.27)), and only affinely through the
vectors of the problem::

    minimise    ½ zᵀ P z + q(p)ᵀ z
    subject to  A z + s = b(p),   s ∈ {0}^e × R_+^i,
    q(p) = q0 + Q_p p,   b(p) = b0 + B_p p.

:class:`QPAssembler` builds ``P, A`` (sparse, fixed) and ``q0, Q_p, b0, B_p``
once from block terms; :class:`ClarabelQP` keeps one persistent
``clarabel.DefaultSolver`` and per step only updates ``q`` and ``b``
(``DefaultSolver.update``, which requires presolve to be off) before solving.

Scaling: :class:`ClarabelQP` hands Clarabel the problem in the variables
``z = D z~`` (``D`` a positive diagonal, e.g. the extents of 𝒳, 𝒰 and the
terminal set, so that ``z~`` is of order one whatever the units of the data)
with every constraint row divided by its largest coefficient.  Both are exact
reformulations; solutions are mapped back to ``z`` and checked against the
unscaled rows.  Without it, an input in other units (``B/s``, ``s·𝒰``) makes
Clarabel stop at a point it reports solved that is not optimal.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from .result import QPSize

__all__ = ["QPAssembler", "ParametricQP", "ClarabelQP"]


@dataclass(frozen=True)
class ParametricQP:
    """The data of a parametric QP (see the module docstring); equality rows come first."""

    P: sp.csc_matrix
    q0: np.ndarray
    Qp: np.ndarray
    A: sp.csc_matrix
    b0: np.ndarray
    Bp: np.ndarray
    n_eq: int
    n_ineq: int
    blocks: dict

    @cached_property
    def _A_matvec(self):
        # scipy.sparse's matvec costs tens of µs of Python overhead; small QPs use a dense copy
        return self.A.toarray() if self.A.shape[0] * self.A.shape[1] <= 400_000 else self.A

    @property
    def size(self) -> QPSize:
        return QPSize(self.P.shape[0], self.n_eq, self.n_ineq, int(self.P.nnz), int(self.A.nnz))

    @property
    def q_depends_on_p(self) -> bool:
        return bool(np.any(self.Qp))

    def q(self, p) -> np.ndarray:
        return self.q0 + self.Qp @ p

    def b(self, p) -> np.ndarray:
        return self.b0 + self.Bp @ p

    def residual(self, z, p=None, b=None) -> float:
        """Largest violation of ``A z + s = b``, ``s ∈ {0}^e × R_+^i`` by ``z`` (0 if none)."""
        res = self._A_matvec @ z - (self.b(p) if b is None else b)
        e = self.n_eq
        v = float(np.max(np.abs(res[:e]))) if e else 0.0
        if res.shape[0] > e:
            v = max(v, float(np.max(res[e:])))
        return max(v, 0.0)


class QPAssembler:
    """Collects cost terms and constraint rows over named variable blocks.

    Parameters
    ----------
    blocks : list of (name, size)
        The decision vector ``z`` is the concatenation of the blocks.
    n_param : int
        Length of the parameter vector ``p``.
    """

    def __init__(self, blocks, n_param: int):
        self.blocks = {}
        off = 0
        for name, size in blocks:
            self.blocks[name] = slice(off, off + int(size))
            off += int(size)
        self.nz, self.npar = off, int(n_param)
        self._P = np.zeros((off, off))
        self._q0 = np.zeros(off)
        self._Qp = np.zeros((off, self.npar))
        self._rows = {"eq": [], "ineq": []}

    def _row_block(self, terms, k):
        F = np.zeros((k, self.nz))
        for where, M in terms:
            sl = self.blocks[where] if isinstance(where, str) else where
            F[:, sl] += np.asarray(M, dtype=float).reshape(k, sl.stop - sl.start)
        return F

    def _rhs(self, k, E, e):
        E = (
            np.zeros((k, self.npar))
            if E is None
            else np.asarray(E, dtype=float).reshape(k, self.npar)
        )
        e = np.zeros(k) if e is None else np.asarray(e, dtype=float).reshape(k)
        return E, e

    def add_squares(self, terms, E=None, e=None) -> None:
        """Add ``||Σ F_j z_j - (E p + e)||²`` to the cost (``terms`` = [(block or slice, F_j)])."""
        k = np.asarray(terms[0][1]).reshape(-1, np.asarray(terms[0][1]).shape[-1]).shape[0]
        F = self._row_block(terms, k)
        E, e = self._rhs(k, E, e)
        self._P += 2.0 * F.T @ F
        self._q0 += -2.0 * F.T @ e
        self._Qp += -2.0 * F.T @ E

    def add_linear(self, where, c) -> None:
        """Add ``cᵀ z_block`` to the cost."""
        sl = self.blocks[where] if isinstance(where, str) else where
        self._q0[sl] += np.asarray(c, dtype=float)

    def add_rows(self, kind: str, terms, E=None, e=None) -> None:
        """Add rows ``Σ F_j z_j <= E p + e`` (``kind="ineq"``) or ``== E p + e`` (``kind="eq"``)."""
        k = np.asarray(terms[0][1]).shape[0]
        if k == 0:
            return
        F = self._row_block(terms, k)
        E, e = self._rhs(k, E, e)
        self._rows[kind].append((F, E, e))

    def add_polytope(self, terms, A, b, Ae, be) -> None:
        """Constrain ``w = Σ F_j z_j`` to ``{A w <= b, Ae w = be}`` (``terms`` give the ``F_j``)."""
        self.add_rows("ineq", [(s, np.asarray(A) @ np.asarray(F)) for s, F in terms], e=b)
        if len(be):
            self.add_rows("eq", [(s, np.asarray(Ae) @ np.asarray(F)) for s, F in terms], e=be)

    def build(self) -> ParametricQP:
        parts = self._rows["eq"] + self._rows["ineq"]
        n_eq = sum(F.shape[0] for F, _, _ in self._rows["eq"])
        n_ineq = sum(F.shape[0] for F, _, _ in self._rows["ineq"])
        A = np.vstack([F for F, _, _ in parts]) if parts else np.zeros((0, self.nz))
        Bp = np.vstack([E for _, E, _ in parts]) if parts else np.zeros((0, self.npar))
        b0 = np.concatenate([e for _, _, e in parts]) if parts else np.zeros(0)
        A[np.abs(A) < 1e-15] = 0.0
        P = 0.5 * (self._P + self._P.T)
        P[np.abs(P) < 1e-15] = 0.0
        return ParametricQP(
            sp.triu(sp.csc_matrix(P)).tocsc(),
            self._q0.copy(),
            self._Qp.copy(),
            sp.csc_matrix(A),
            b0,
            Bp,
            n_eq,
            n_ineq,
            dict(self.blocks),
        )


class ClarabelQP:
    """A persistent Clarabel solver for a :class:`ParametricQP`; :meth:`solve` updates ``q``, ``b``.

    ``scale`` (positive, one entry per variable, default ones) is the
    diagonal ``D`` of the module docstring.  Results do not depend on earlier
    solves (an interior-point method starts from scratch each time).
    :meth:`solve` holds a lock (one solve at a time per object, safe to call
    from several threads); pickling and ``copy.deepcopy`` rebuild the solver.
    """

    def __init__(self, qp: ParametricQP, settings, scale=None, iterate: bool = False):
        self.iterate = bool(iterate)
        import threading

        self.qp = qp
        self.settings = settings
        nz = qp.P.shape[0]
        d = np.ones(nz) if scale is None else np.asarray(scale, dtype=float).reshape(nz)
        if not np.all(np.isfinite(d) & (d > 0)):
            raise ValueError("scale must be positive and finite")
        self.scale = d
        Ds = sp.diags(d)
        A = (qp.A @ Ds).tocsc()
        rn = np.asarray(abs(A).max(axis=1).todense()).ravel() if A.shape[0] else np.zeros(0)
        rn[rn <= 0] = 1.0
        self._row = 1.0 / rn
        E = sp.diags(self._row)
        self._A = (E @ A).tocsc()
        self._P = sp.triu(Ds @ qp.P @ Ds).tocsc()
        self._q0, self._Qp = d * qp.q0, d[:, None] * qp.Qp
        self._b0, self._Bp = self._row * qp.b0, self._row[:, None] * qp.Bp
        self._update_q = qp.q_depends_on_p
        self._lock = threading.Lock()
        self._build()

    def _build(self):
        import clarabel

        qp = self.qp
        cones = []
        if qp.n_eq:
            cones.append(clarabel.ZeroConeT(qp.n_eq))
        if qp.n_ineq:
            cones.append(clarabel.NonnegativeConeT(qp.n_ineq))
        self._solver = clarabel.DefaultSolver(
            self._P, self._q0.copy(), self._A, self._b0.copy(), cones, self.settings.clarabel()
        )

    def __getstate__(self):
        state = self.__dict__.copy()
        del state["_solver"], state["_lock"]
        return state

    def __setstate__(self, state):
        import threading

        self.__dict__.update(state)
        self._lock = threading.Lock()
        self._build()

    def solve(self, p):
        """Solve for ``p``; return ``(z or None, status, iterations, solver_time, wall_time)``.

        ``z`` is in the unscaled variables of :attr:`qp`: the solution when ``status`` is
        ``"Solved"``, else ``None`` -- or, when the solver was built with ``iterate=True``, its
        last iterate (to be verified by the caller).
        """
        t0 = time.perf_counter()
        p = np.asarray(p, dtype=float)
        b = self._b0 + self._Bp @ p
        with self._lock:
            if self._update_q:
                self._solver.update(q=self._q0 + self._Qp @ p, b=b)
            else:
                self._solver.update(b=b)
            sol = self._solver.solve()
            status = str(sol.status)
            x = np.array(sol.x, dtype=float)
            ok = x.shape == self.scale.shape and (self.iterate or status == "Solved")
            z = self.scale * x if ok else None
            iters, stime = int(sol.iterations), float(sol.solve_time)
        return z, status, iters, stime, time.perf_counter() - t0
