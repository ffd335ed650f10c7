"""Multiparametric QP: critical regions by geometric facet stepping (see :func:`solve_mpqp`).

Notation of the package docstring: ``min ½ zᵀHz + (Fθ + f)ᵀz  s.t.  Gz <= w + Eθ``, ``θ ∈ Θ``.

For an active set ``𝒜`` (rows of ``G`` holding with equality) whose KKT matrix
``[[H, G_𝒜ᵀ], [G_𝒜, 0]]`` is non-singular, the KKT conditions give the optimiser and the
multipliers as affine functions of ``θ``::

    [z; λ_𝒜] = K⁻¹ ([-F; E_𝒜] θ + [-f; w_𝒜]),

valid on the *critical region*  ``{θ ∈ Θ : G_j z(θ) <= w_j + E_j θ (j ∉ 𝒜), λ_𝒜(θ) >= 0}``
(Bemporad et al. 2002, theorem 2).  Its non-redundant rows are its facets.

Algorithm (chosen by measurement, see ``benchmarks/results/explicit.md``): geometric facet
stepping.  From a region, a point ``θ_f`` in the relative interior of each facet (an LP) is
moved a small step ``δ`` across it; unless that point lies in a known region, outside ``Θ`` or
outside the feasible parameter set (the QP there is infeasible), one QP solved at it gives the
optimal active set of the neighbour, whose region is built from the KKT conditions.  Every LP
and QP is solved by DAQP (tens of µs each).  Degeneracy:

* *weakly active* constraints (zero slack and zero multiplier at the QP solution) are left out
  of the active set first and added one by one only when the KKT matrix is singular (a
  semi-definite ``H`` needs them); a candidate set whose region has no interior is rejected;
* *LICQ failures* (dependent active rows): the active rows are reduced to an independent subset
  (pivoted QR) that keeps the strongly active ones first;
* *lower-dimensional regions* (a facet point lying on a region without interior, or on a
  set of measure zero where several active sets are optimal) are not stored: the stepped point is
  perturbed (up to five times, random directions, growing step) until it lands in the interior of
  a full-dimensional region.  For a strictly convex QP ``z*(θ)`` is continuous, so the closures
  of the full-dimensional regions cover the feasible parameter set and a lower-dimensional region
  adds nothing; points on it are evaluated by the neighbouring law (:meth:`MPQPSolution.locate`
  accepts a tolerance).

Limits: ``max_regions`` and ``time_limit`` stop the exploration with the status
``"region_limit"`` / ``"time_limit"`` and the regions found so far; ``"incomplete"`` says that
some facet step could not be resolved (its count is in :attr:`MPQPSolution.unresolved`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import DimensionError, EmptySetError, ParameterError, SolverError, UnboundedSetError
from .. import tolerance as tl
from ..geometry import Polytope

__all__ = ["MPQP", "CriticalRegion", "MPQPSolution", "solve_mpqp", "MPQP_STATUSES"]

#: What :attr:`MPQPSolution.status` can say.
MPQP_STATUSES = ("complete", "incomplete", "region_limit", "time_limit")

_INF = 1e30


def _arr(name, M, shape=None):
    try:
        M = np.array(M, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DimensionError(f"{name} must be numeric ({exc})") from None
    if shape is not None:
        if M.ndim == 1 and len(shape) == 2 and M.size == 0:
            M = M.reshape(shape)
        if M.shape != shape:
            raise DimensionError(f"{name} must have shape {shape}, got {M.shape}")
    if not np.all(np.isfinite(M)):
        raise ParameterError(f"{name} contains NaN or inf; give finite numbers")
    return M


class MPQP:
    """The data of ``min ½ zᵀHz + (Fθ + f)ᵀz  s.t.  Gz <= w + Eθ,  θ ∈ Θ``.

    Parameters
    ----------
    H : (nz, nz) array
        Symmetric positive semi-definite Hessian (positive definite for a unique ``z*``; a
        semi-definite one is accepted, see :func:`solve_mpqp`).
    F : (nz, d) array
    f : (nz,) array
    G : (nc, nz) array
    w : (nc,) array
    E : (nc, d) array
    theta_set : Polytope
        ``Θ``, bounded, in ``R^d``.

    Raises
    ------
    DimensionError
        Inconsistent shapes.
    ParameterError
        Non-finite data, ``H`` not symmetric or with a negative eigenvalue.
    UnboundedSetError, EmptySetError
        ``Θ`` unbounded or empty.

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import Polytope
    >>> from invsets.parametric import MPQP
    >>> # min ½ z² - θ z  s.t.  z <= 1:  z* = min(θ, 1)
    >>> prob = MPQP([[1.0]], [[-1.0]], [0.0], [[1.0]], [1.0], [[0.0]], Polytope.box([-2], [2]))
    >>> prob.solve_qp([0.5])[0].round(8).tolist(), prob.solve_qp([1.5])[0].round(8).tolist()
    ([0.5], [1.0])
    """

    def __init__(self, H, F, f, G, w, E, theta_set):
        H = _arr("H", H)
        if H.ndim != 2 or H.shape[0] != H.shape[1]:
            raise DimensionError(f"H must be square, got shape {H.shape}")
        nz = H.shape[0]
        if not isinstance(theta_set, Polytope):
            raise DimensionError("theta_set must be an invsets.Polytope (Θ)")
        d = theta_set.n
        self.H = 0.5 * (H + H.T)
        if np.abs(H - H.T).max(initial=0.0) > tl.MPQP_MATRIX_REL * max(1.0, np.abs(H).max(initial=0.0)):
            raise ParameterError("H must be symmetric")
        ev = np.linalg.eigvalsh(self.H)
        if ev[0] < -tl.MPQP_MATRIX_REL * max(1.0, ev[-1]):
            raise ParameterError(f"H must be positive semi-definite (smallest eigenvalue {ev[0]:.3g})")
        self.singular = bool(ev[0] <= tl.MPQP_SINGULAR_REL * max(ev[-1], 1e-300))
        self.F = _arr("F", F, (nz, d))
        self.f = _arr("f", f, (nz,))
        G = _arr("G", G)
        if G.ndim != 2 or G.shape[1] != nz:
            raise DimensionError(f"G must have {nz} columns, got shape {G.shape}")
        nc = G.shape[0]
        self.G = G
        self.w = _arr("w", w, (nc,))
        self.E = _arr("E", E, (nc, d))
        if theta_set.is_empty:
            raise EmptySetError("Θ is empty")
        if not theta_set.is_bounded:
            raise UnboundedSetError("Θ must be bounded (give a box around the parameters)")
        if theta_set.n_equalities:
            raise DimensionError("Θ must be full-dimensional (no equality rows)")
        T = theta_set.minimal()
        an = np.linalg.norm(T.A, axis=1)
        self.theta_set = T
        self._TA, self._Tb = np.asarray(T.A) / an[:, None], np.asarray(T.b) / an
        self.nz, self.nc, self.d = nz, nc, d
        lo = np.array([-T.support(-e) for e in np.eye(d)])
        hi = np.array([T.support(e) for e in np.eye(d)])
        # the smallest extent of Θ: steps and interior thresholds are relative to it (a large
        # extent in one coordinate must not make them coarse in the others)
        self.scale = float(max(np.min(hi - lo), tl.MPQP_MIN_EXTENT))
        self._eps_prox = tl.MPQP_PROX if self.singular else 0.0

    def solve_qp(self, theta):
        """The QP at one ``θ`` by DAQP: ``(z, λ, exitflag)`` (``z`` and ``λ`` ``None`` unless
        the flag is 1, optimal; ``-1`` means infeasible)."""
        import daqp

        theta = np.asarray(theta, dtype=float).reshape(self.d)
        x, _f, flag, info = daqp.solve(
            self.H,
            self.F @ theta + self.f,
            self.G,
            self.w + self.E @ theta,
            np.full(self.nc, -_INF),
            np.zeros(self.nc, dtype=np.int32),
            primal_tol=tl.MPQP_DAQP_PRIMAL_TOL,
            eps_prox=self._eps_prox,
            eta_prox=tl.MPQP_DAQP_ETA_PROX,
            iter_limit=10000,
        )
        if flag != 1:
            return None, None, int(flag)
        return np.asarray(x, dtype=float), np.asarray(info["lam"], dtype=float), 1


@dataclass(frozen=True)
class CriticalRegion:
    """A critical region: ``{θ : A θ <= b}`` with its active set and affine laws.

    Attributes
    ----------
    A, b : ndarray
        The region's facets (unit-norm rows, non-redundant).
    active : tuple of int
        The active set ``𝒜`` (rows of ``G``) whose KKT conditions give the laws.
    Kz, kz : ndarray
        ``z*(θ) = Kz θ + kz``.
    Kl, kl : ndarray
        ``λ_𝒜(θ) = Kl θ + kl`` (the other multipliers are zero).
    center, radius : ndarray, float
        Chebyshev centre and radius (``radius > 0``: the region is full-dimensional).
    facet_kind : tuple of str
        What each facet comes from: ``"theta"`` (a row of Θ), ``"primal"`` (an inactive
        constraint becomes active across it) or ``"dual"`` (a multiplier becomes zero).
    """

    A: np.ndarray
    b: np.ndarray
    active: tuple
    Kz: np.ndarray
    kz: np.ndarray
    Kl: np.ndarray
    kl: np.ndarray
    center: np.ndarray
    radius: float
    facet_kind: tuple = ()

    @property
    def polytope(self) -> Polytope:
        """The region as a :class:`~invsets.Polytope`."""
        return Polytope(self.A, self.b)

    def contains(self, theta, tol: float = 1e-9) -> bool:
        """``A θ <= b + tol``."""
        return bool(np.max(self.A @ np.asarray(theta, dtype=float) - self.b) <= tol)

    def z(self, theta) -> np.ndarray:
        """The optimiser ``Kz θ + kz``."""
        return self.Kz @ np.asarray(theta, dtype=float) + self.kz

    def multipliers(self, theta) -> np.ndarray:
        """The multipliers of the active rows, ``Kl θ + kl``."""
        return self.Kl @ np.asarray(theta, dtype=float) + self.kl


@dataclass
class MPQPSolution:
    """The partition computed by :func:`solve_mpqp`.

    Attributes
    ----------
    problem : MPQP
    regions : list of CriticalRegion
    status : str
        One of :data:`MPQP_STATUSES`.
    solve_time : float
        Seconds.
    n_qp, n_lp : int
        QPs and LPs solved.
    unresolved : int
        Facet steps that found no full-dimensional region after the perturbations.
    """

    problem: MPQP
    regions: list
    status: str
    solve_time: float
    n_qp: int = 0
    n_lp: int = 0
    unresolved: int = 0
    _stack: tuple | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return len(self.regions)

    def _stacked(self):
        if self._stack is None or self._stack[-1] != len(self.regions):
            if not self.regions:
                d = self.problem.d
                self._stack = (np.zeros((0, d)), np.zeros(0), np.zeros(0, dtype=np.intp), 0)
            else:
                A = np.vstack([r.A for r in self.regions])
                b = np.concatenate([r.b for r in self.regions])
                starts = np.cumsum([0] + [len(r.b) for r in self.regions[:-1]]).astype(np.intp)
                self._stack = (A, b, starts, len(self.regions))
        return self._stack

    def locate(self, theta, tol: float = 1e-8) -> int:
        """Index of the region containing ``θ`` (the one it violates least), ``-1`` if none
        within ``tol``.  One matrix-vector product over all facets (``O(facets)``)."""
        A, b, starts, n = self._stacked()
        if n == 0:
            return -1
        worst = np.maximum.reduceat(A @ np.asarray(theta, dtype=float) - b, starts)
        i = int(np.argmin(worst))
        return i if worst[i] <= tol else -1

    def evaluate(self, theta, tol: float = 1e-8):
        """``z*(θ)`` by point location, ``None`` if ``θ`` is in no region."""
        i = self.locate(theta, tol)
        return None if i < 0 else self.regions[i].z(theta)

    def summary(self) -> str:
        """One line: regions, status, time, QPs and LPs."""
        return (
            f"{len(self.regions)} regions, status {self.status}, {self.solve_time:.3f} s "
            f"({self.n_qp} QPs, {self.n_lp} LPs, {self.unresolved} unresolved steps)"
        )


class _Explorer:
    def __init__(self, prob: MPQP, tol: float):
        self.p = prob
        self.tol = tol
        self.n_qp = 0
        self.n_lp = 0
        self.n_highs = 0

    # -- LPs -------------------------------------------------------------------------------------
    def _lp(self, M, bu, bl, sense, c):
        import daqp

        self.n_lp += 1
        d1 = M.shape[1]
        x, _f, flag, info = daqp.solve(
            np.zeros((d1, d1)), c, M, bu, bl, sense, primal_tol=tl.MPQP_DAQP_PRIMAL_TOL, iter_limit=5000
        )
        if flag == 1 and self._certified(M, bu, bl, sense, c, x, info["lam"]):
            return x, flag
        # DAQP cycles on some degenerate LPs (flag -2) and, rarely, stops at a point it calls
        # optimal that is not (its KKT certificate fails): HiGHS decides those
        return self._highs(M, bu, bl, sense, c)

    @staticmethod
    def _certified(M, bu, bl, sense, c, x, lam) -> bool:
        """The KKT conditions of ``min cᵀx, bl <= Mx <= bu`` at DAQP's point and multipliers
        (``c + Mᵀλ = 0``, ``λ >= 0`` on upper rows and complementary), up to the proximal
        perturbation (``1e-6``) of DAQP's LP mode."""
        lam = np.asarray(lam, dtype=float)
        Mx = M @ x
        scale = 1.0 + float(np.abs(bu[np.abs(bu) < 1e29]).max(initial=0.0))
        if np.any(Mx > bu + tl.MPQP_KKT_PRIMAL_REL * scale):
            return False
        if np.abs(c + M.T @ lam).max() > tl.MPQP_KKT_STATIONARITY_REL * (1.0 + np.abs(c).max()):
            return False
        ineq = sense != 5
        li = lam[ineq]
        if np.any(li < -tl.MPQP_KKT_DUAL_TOL):
            return False
        return bool(np.all(li * (bu[ineq] - Mx[ineq]) <= tl.MPQP_KKT_DUAL_TOL * scale))

    def _highs(self, M, bu, bl, sense, c):
        from scipy.optimize import linprog

        self.n_highs += 1
        eq = sense == 5
        res = linprog(
            c,
            A_ub=M[~eq] if np.any(~eq) else None,
            b_ub=bu[~eq] if np.any(~eq) else None,
            A_eq=M[eq] if np.any(eq) else None,
            b_eq=bu[eq] if np.any(eq) else None,
            bounds=[(None, None)] * M.shape[1],
            method="highs",
        )
        if res.status == 0:
            return res.x, 1
        return np.zeros(M.shape[1]), -1 if res.status == 2 else -3

    def margin(self, A, b):
        """``max t`` s.t. ``A θ + t <= b`` (unit rows), ``t <= scale``: ``(t, θ)``
        (``t = -inf`` when infeasible)."""
        d = A.shape[1]
        M = np.zeros((A.shape[0] + 1, d + 1))
        M[:-1, :d] = A
        M[:-1, d] = 1.0
        M[-1, d] = 1.0
        bu = np.concatenate([b, [self.p.scale]])
        c = np.zeros(d + 1)
        c[d] = -1.0
        x, flag = self._lp(M, bu, np.full(len(bu), -_INF), np.zeros(len(bu), dtype=np.int32), c)
        if flag != 1:
            return -np.inf, None
        return float(x[d]), np.asarray(x[:d], dtype=float)

    def facets(self, A, b):
        """Indices of the facets of ``{A θ <= b}`` (unit rows, full-dimensional) and a point in
        the relative interior of each (the centre of the largest ball of the facet's plane)."""
        p = self.p
        d = A.shape[1]
        # rows that cannot be touched inside the bounding box are redundant: 2d LPs save most
        lo, hi = np.empty(d), np.empty(d)
        for k in range(d):
            for sgn, out in ((1.0, hi), (-1.0, lo)):
                c = np.zeros(d)
                c[k] = -sgn
                x, flag = self._lp(
                    A, b, np.full(len(b), -_INF), np.zeros(len(b), dtype=np.int32), c
                )
                out[k] = x[k] if flag == 1 else (np.inf if sgn > 0 else -np.inf)
        if np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)):
            reach = np.maximum(A * lo, A * hi).sum(axis=1)
            cand = np.flatnonzero(~(reach < b - tl.MPQP_REACH_REL * p.scale))
        else:  # a box LP failed: test every row
            cand = np.arange(len(b))
        M = np.zeros((A.shape[0] + 1, d + 1))
        M[:-1, :d] = A
        M[:-1, d] = 1.0
        M[-1, d] = 1.0
        bu = np.concatenate([b, [p.scale]])
        bl = np.full(len(bu), -_INF)
        sense = np.zeros(len(bu), dtype=np.int32)
        c = np.zeros(d + 1)
        c[d] = -1.0
        out, pts = [], []
        for i in cand:
            M[i, d], bl[i], sense[i] = 0.0, b[i], 5  # row i as the equality a_i θ = b_i
            x, flag = self._lp(M, bu, bl, sense, c)
            M[i, d], bl[i], sense[i] = 1.0, -_INF, 0
            if flag == 1 and x[d] > self.tol * p.scale:
                out.append(int(i))
                pts.append(np.asarray(x[:d], dtype=float))
        return out, pts

    # -- regions ---------------------------------------------------------------------------------
    def kkt(self, act):
        p = self.p
        k = len(act)
        GA = p.G[list(act)]
        K = np.block([[p.H, GA.T], [GA, np.zeros((k, k))]])
        if np.linalg.cond(K) > 1e12:
            return None
        rhs_t = np.vstack([-p.F, p.E[list(act)]])
        rhs_c = np.concatenate([-p.f, p.w[list(act)]])
        sol_t = np.linalg.solve(K, rhs_t)
        sol_c = np.linalg.solve(K, rhs_c)
        nz = p.nz
        return sol_t[:nz], sol_c[:nz], sol_t[nz:], sol_c[nz:]

    def region(self, act):
        """The full-dimensional critical region of ``act`` or ``None``."""
        p = self.p
        law = self.kkt(act)
        if law is None:
            return None
        Kz, kz, Kl, kl = law
        inactive = np.setdiff1d(np.arange(p.nc), np.asarray(act, dtype=int))
        Ai = p.G[inactive] @ Kz - p.E[inactive]
        bi = p.w[inactive] - p.G[inactive] @ kz
        A = np.vstack([Ai, -Kl, p._TA])
        b = np.concatenate([bi, kl, p._Tb])
        kind = ["primal"] * len(bi) + ["dual"] * len(kl) + ["theta"] * len(p._Tb)
        nrm = np.linalg.norm(A, axis=1)
        zero = nrm <= tl.MPQP_ZERO_ROW
        if np.any(b[zero] < -tl.MPQP_ZERO_ROW_SLACK):
            return None
        keep = ~zero
        A, b, nrm = A[keep], b[keep], nrm[keep]
        kind = [k for k, q in zip(kind, keep) if q]
        A, b = A / nrm[:, None], b / nrm
        # (near-)duplicates would hide each other's facet (each is redundant given the other):
        # of rows with the same direction (cosine above 1 - 1e-12) keep the tightest
        order = np.argsort(b, kind="stable")
        cos = A[order] @ A[order].T
        kept = []
        for a_idx in range(len(order)):
            if not kept or cos[a_idx, kept].max() < 1.0 - tl.MPQP_PARALLEL_COS:
                kept.append(a_idx)
        uniq = np.sort(order[kept])
        A, b = A[uniq], b[uniq]
        kind = [kind[i] for i in uniq]
        t, c = self.margin(A, b)
        if not t > self.tol * p.scale:
            return None
        facets, points = self.facets(A, b)
        reg = CriticalRegion(
            A[facets],
            b[facets],
            tuple(int(a) for a in act),
            Kz,
            kz,
            Kl,
            kl,
            c,
            t,
            tuple(kind[i] for i in facets),
        )
        return reg, points

    def candidates(self, z, lam, theta):
        """Active sets to try at a QP solution: strongly active rows (independent), then with
        weakly active rows added one by one."""
        p = self.p
        slack = p.w + p.E @ theta - p.G @ z
        lam_tol = tl.MPQP_ACTIVE_LAM_REL * max(1.0, float(np.abs(lam).max(initial=0.0)))
        strong = np.flatnonzero(lam > lam_tol)
        weak = np.setdiff1d(np.flatnonzero(np.abs(slack) <= tl.MPQP_ACTIVE_SLACK_REL * max(1.0, p.scale)), strong)
        strong = self._independent(strong)
        tried = {tuple(strong)}
        yield tuple(strong)
        acc = list(strong)
        for j in weak:
            trial = self._independent(np.array(acc + [j]))
            if len(trial) > len(acc):
                acc = list(trial)
                tried.add(tuple(sorted(acc)))
                yield tuple(sorted(acc))
        # primal degeneracy (more active rows than LICQ allows, on an open set of θ): the
        # multipliers DAQP returns are one vertex of a set of them, and the bases above may
        # give lower-dimensional regions.  Try the other bases of the active rows whose KKT
        # multipliers at θ are non-negative (a cheap linear solve each, at most 3000)
        from itertools import combinations

        rows = np.concatenate([np.sort(strong), weak]) if weak.size else np.sort(strong)
        allrows = np.union1d(rows, np.flatnonzero(np.abs(slack) <= tl.MPQP_ACTIVE_SLACK_REL * max(1.0, p.scale)))
        if allrows.size > len(strong):
            r = len(self._independent(allrows))
            count = 0
            for k in range(r, 0, -1):
                for sub in combinations(allrows.tolist(), k):
                    count += 1
                    if count > 3000:
                        return
                    if sub in tried or len(self._independent(np.array(sub))) < k:
                        continue
                    law = self.kkt(sub)
                    if law is None:
                        continue
                    Kz, kz, Kl, kl = law
                    if (Kl @ theta + kl).min(initial=0.0) < -tl.MPQP_ACTIVE_LAM_REL * max(1.0, p.scale):
                        continue
                    if np.abs(Kz @ theta + kz - z).max() > tl.MPQP_LAW_MATCH_REL * max(1.0, np.abs(z).max()):
                        continue
                    tried.add(sub)
                    yield sub

    def _independent(self, rows):
        rows = np.asarray(rows, dtype=int)
        if rows.size == 0:
            return rows
        import scipy.linalg as sla

        M = self.p.G[rows]
        _q, r, piv = sla.qr(M.T, pivoting=True, mode="economic")
        diag = np.abs(np.diag(r)) if r.size else np.zeros(0)
        rank = int(np.sum(diag > tl.MPQP_RANK_REL * max(1.0, diag.max(initial=0.0))))
        if rank == rows.size:
            return np.sort(rows)
        return np.sort(rows[piv[:rank]])

    def region_at(self, theta):
        """``(region, points)`` of the full-dimensional region whose interior holds ``θ``,
        ``"infeasible"`` or ``None`` (degenerate)."""
        self.n_qp += 1
        z, lam, flag = self.p.solve_qp(theta)
        if flag == -1:
            return "infeasible"
        if z is None:
            return None
        for act in self.candidates(z, lam, theta):
            got = self.region(act)
            if got is not None and got[0].contains(theta, tl.MPQP_CONTAINS_REL * self.p.scale):
                return got
        return None


def solve_mpqp(
    problem: MPQP,
    *,
    max_regions: int = 10000,
    time_limit: float = 60.0,
    step: float = 1e-5,
    tol: float = 1e-8,
    seed: int = 0,
) -> MPQPSolution:
    """The critical regions of ``problem`` over Θ (module docstring: geometric facet stepping).

    Parameters
    ----------
    problem : MPQP
    max_regions : int
        Stop (status ``"region_limit"``) when this many regions are found.
    time_limit : float
        Stop (status ``"time_limit"``) after this many seconds.
    step : float
        The step across a facet, relative to the smallest extent of Θ (default ``1e-5``).
    tol : float
        Interior radius (relative to the smallest extent of Θ) below which a region or a facet
        counts as lower-dimensional.
    seed : int
        Seed of the perturbations of degenerate steps.

    Returns
    -------
    MPQPSolution
        Status ``"complete"`` when every facet was stepped over.  An empty feasible parameter
        set gives no region and status ``"complete"``.

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import Polytope
    >>> from invsets.parametric import MPQP, solve_mpqp
    >>> prob = MPQP([[1.0]], [[-1.0]], [0.0], [[1.0], [-1.0]], [1.0, 1.0], [[0.0], [0.0]],
    ...             Polytope.box([-3], [3]))
    >>> sol = solve_mpqp(prob)      # z* = clip(θ, -1, 1): three regions
    >>> len(sol), sol.status, sol.evaluate([2.5]).round(8).tolist()
    (3, 'complete', [1.0])
    """
    if not isinstance(problem, MPQP):
        raise DimensionError("problem must be an invsets.parametric.MPQP")
    if int(max_regions) < 1:
        raise ParameterError("max_regions must be >= 1")
    if not float(time_limit) > 0:
        raise ParameterError("time_limit must be > 0 seconds")
    t0 = time.perf_counter()
    ex = _Explorer(problem, tol)
    sol = MPQPSolution(problem, [], "complete", 0.0)
    rng = np.random.default_rng(seed)
    delta = step * problem.scale
    seed_theta = _seed(problem)
    queue = [] if seed_theta is None else [seed_theta]
    known = set()
    unresolved = 0
    status = "complete"
    while queue:
        if time.perf_counter() - t0 > time_limit:
            status = "time_limit"
            break
        if len(sol.regions) >= max_regions:
            status = "region_limit"
            break
        theta, normal = queue.pop()
        if sol.locate(theta, tl.MPQP_COVER_MARGIN) >= 0:
            continue
        got = None
        for attempt in range(6):
            th = theta
            if attempt:
                kick = rng.normal(size=problem.d)
                kick /= np.linalg.norm(kick)
                th = theta + (4.0**attempt) * delta * (kick + (normal if normal is not None else 0))
                if np.max(problem._TA @ th - problem._Tb) > 0:
                    continue
                if sol.locate(th, tl.MPQP_COVER_MARGIN) >= 0:
                    got = "covered"
                    break
            got = ex.region_at(th)
            if got is not None:
                break
        if got in ("infeasible", "covered"):
            continue
        if got is None:
            unresolved += 1
            continue
        reg, points = got
        if reg.active in known:
            continue
        known.add(reg.active)
        sol.regions.append(reg)
        for a, kind, pt in zip(reg.A, reg.facet_kind, points):
            if kind == "theta":
                continue
            out = pt + delta * a
            if np.max(problem._TA @ out - problem._Tb) > 0:
                continue
            queue.append((out, a))
    if status == "complete" and unresolved:
        status = "incomplete"
    sol.status = status
    sol.unresolved = unresolved
    sol.n_qp, sol.n_lp = ex.n_qp, ex.n_lp
    sol.solve_time = time.perf_counter() - t0
    return sol


def _seed(prob: MPQP):
    """A parameter deep inside the feasible parameter set (Chebyshev centre in (z, θ)), or
    ``None`` when no ``θ ∈ Θ`` makes the QP feasible."""
    from scipy.optimize import linprog

    nz, d = prob.nz, prob.d
    M = np.vstack(
        [np.hstack([prob.G, -prob.E]), np.hstack([np.zeros((len(prob._Tb), nz)), prob._TA])]
    )
    rhs = np.concatenate([prob.w, prob._Tb])
    nrm = np.linalg.norm(M, axis=1)
    nrm[nrm == 0] = 1.0
    c = np.zeros(nz + d + 1)
    c[-1] = -1.0
    res = linprog(
        c,
        A_ub=np.hstack([M, nrm[:, None]]),
        b_ub=rhs,
        bounds=[(None, None)] * (nz + d) + [(None, prob.scale)],
        method="highs",
    )
    if res.status != 0:
        if res.status == 2:
            return None
        raise SolverError(f"solve_mpqp: the LP of the starting point failed ({res.message})")
    if res.x[-1] < 0:
        return None
    return res.x[nz : nz + d], None
