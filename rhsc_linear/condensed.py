"""The condensed (dense) form of a controller's QP and the DAQP back end.

A controller's QP (:class:`~rhsc_linear.qp.ParametricQP`) has the predicted states as
variables, tied to the inputs by the dynamics rows ``x_{i+1} = A x_i + B u_i``.  Eliminating
them (the *condensed* or *dense* formulation, e.g. Borrelli, Bemporad & Morari, *Predictive
Control*, section 11.3) leaves the decision vector ``v = [u; aux; t]`` (inputs, artificial
reference of (4.22)/(2.27), norm variables) and the problem::

    minimise    ½ vᵀ H v + (f0 + F p)ᵀ v
    subject to  G v <= w0 + E p                                   (the condensed QP)

    z = Z v + z0 + Zp p        (the full decision vector of the ParametricQP)

with the same parameter ``p`` (``[x(k); T r_k]`` for (4.22)/(4.23), ``[x(k); T θ]`` for
(2.27)).  ``H, G, Z`` are fixed; per step only the vectors ``f0 + F p`` and ``w0 + E p`` change
(one matrix-vector product with ``[F; E]`` stacked).  Rows of the original QP that do not
involve ``v`` (constraints on the data only, e.g. a state bound ``x_{k+1} ∈ 𝒳`` along a
direction the input cannot move) are kept apart as ``0 <= d0 + Dp p``; when one of them fails the
QP is infeasible whatever ``v``.  Every remaining row of ``G`` is scaled to unit ∞-norm (an
exact reformulation that makes DAQP's absolute primal tolerance a relative one).

The Hessian of (4.22)/(4.23) is only positive *semi*-definite: the 1-norm variables ``t`` enter
the cost linearly and, in (4.23), the ``N`` inputs meet only the ``N - 1`` sliding terms.
:class:`DaqpQP` then solves with DAQP's proximal-point iterations (``eps_prox > 0``): each
inner QP has the Hessian ``H + ε I`` and the linear term ``f - ε v_j`` around the previous
iterate ``v_j``; the fixed point of this iteration is a minimiser of the *original* QP (the
proximal term vanishes there), so the optimum is not perturbed, unlike a regularisation
``H + ε I`` alone.  When several minimisers exist the iteration returns one of them; the applied
input of the thesis examples is unique (measured against Clarabel in the tests).

DAQP's exit flags map to the statuses of :mod:`rhsc_core.status` with :func:`status_from_daqp`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from rhsc_core import status as ST

__all__ = [
    "CondensedQP",
    "CompiledStep",
    "DaqpQP",
    "DAQP_EXIT_FLAGS",
    "status_from_daqp",
    "status_from_raw",
]

#: DAQP's exit flags (``daqp.h``) and their meaning.
DAQP_EXIT_FLAGS = {
    1: "optimal",
    2: "soft optimal",
    4: "optimal (inexact)",
    -1: "infeasible",
    -2: "cycling",
    -3: "unbounded",
    -4: "iteration limit",
    -5: "nonconvex",
    -6: "overdetermined initial working set",
    -7: "time limit",
    -8: "unsupported",
}

_STATUS = {
    1: ST.OPTIMAL,
    2: ST.SUBOPTIMAL,  # a soft constraint violated: none is declared soft here
    4: ST.SUBOPTIMAL,
    -1: ST.INFEASIBLE,
    -4: ST.ITERATION_LIMIT,
    -7: ST.TIME_LIMIT,
}

# DAQP's "no lower bound"
_NO_LOWER = -1e30


def status_from_daqp(exitflag: int) -> str:
    """The :mod:`rhsc_core.status` word for a DAQP exit flag.

    ``1`` optimal; ``2`` (soft optimal) and ``4`` (inexact) suboptimal; ``-1`` infeasible;
    ``-4`` iteration limit; ``-7`` time limit; every other flag (cycling, unbounded, nonconvex,
    an overdetermined working set, unsupported) a solver failure.

    >>> status_from_daqp(1), status_from_daqp(-1), status_from_daqp(-4), status_from_daqp(-2)
    ('optimal', 'infeasible', 'iteration_limit', 'solver_failure')
    """
    return _STATUS.get(int(exitflag), ST.SOLVER_FAILURE)


def _raw(exitflag: int) -> str:
    return f"DAQP {int(exitflag)} ({DAQP_EXIT_FLAGS.get(int(exitflag), 'unknown')})"


def status_from_raw(raw: str) -> str:
    """The :mod:`rhsc_core.status` word for the raw status ``"DAQP <flag> (...)"`` of
    :meth:`DaqpQP.solve` (``StepResult.solver_status`` of the ``"daqp"`` back end).

    >>> status_from_raw("DAQP -4 (iteration limit)")
    'iteration_limit'
    """
    try:
        return status_from_daqp(int(str(raw).split()[1]))
    except (IndexError, ValueError):
        return ST.SOLVER_FAILURE


@dataclass(frozen=True)
class CondensedQP:
    """A :class:`~rhsc_linear.qp.ParametricQP` with its states eliminated (module docstring).

    Attributes
    ----------
    H : ndarray (nv, nv)
        Hessian of the condensed cost (symmetric, positive semi-definite).
    f0, F : ndarray (nv,), (nv, np)
        Linear cost term ``f0 + F p``.
    G, w0, E : ndarray (nc, nv), (nc,), (nc, np)
        Inequality rows ``G v <= w0 + E p``, each row of ``G`` of unit ∞-norm.
    d0, Dp : ndarray (nd,), (nd, np)
        Rows on the data only: the QP is feasible only if ``d0 + Dp p >= 0``.
    Z, z0, Zp : ndarray
        ``z = Z v + z0 + Zp p`` recovers the ParametricQP's variables.
    c0, c_p, C_pp : float, ndarray, ndarray
        The constant part of the cost, ``c0 + c_pᵀ p + ½ pᵀ C_pp p`` (the cost of the
        ParametricQP at ``z`` equals the condensed cost at ``v`` plus this term).
    singular : bool
        ``H`` is singular (smallest eigenvalue below ``1e-10`` times the largest).
    """

    H: np.ndarray
    f0: np.ndarray
    F: np.ndarray
    G: np.ndarray
    w0: np.ndarray
    E: np.ndarray
    d0: np.ndarray
    Dp: np.ndarray
    Z: np.ndarray
    z0: np.ndarray
    Zp: np.ndarray
    c0: float
    c_p: np.ndarray
    C_pp: np.ndarray
    singular: bool

    @property
    def nv(self) -> int:
        """Number of decision variables ``v``."""
        return self.H.shape[0]

    @property
    def n_param(self) -> int:
        """Length of the parameter ``p``."""
        return self.F.shape[1]

    @classmethod
    def from_qp(cls, qp, eliminate: str = "x", feedback=None) -> CondensedQP:
        """Condense ``qp`` by eliminating the variable block ``eliminate`` with its equality rows.

        The equality rows of ``qp`` must determine that block uniquely from the others and
        the parameter (the dynamics rows of the controllers: block lower-triangular with
        identity blocks).

        ``feedback`` (an ``(m, n)`` gain ``K``, optional) pre-stabilises the prediction: the
        inputs are written ``u_i = K x_i + c_i`` (``x_0`` the measured state, the first ``n``
        entries of ``p``) and ``v`` holds the ``c_i`` instead of the ``u_i``.  The QP is the
        same (an invertible change of variables); its condensed matrices then contain powers of
        ``A + B K`` instead of ``A``, which keeps them well conditioned for an unstable ``A``
        and long horizons (Rossiter, *Model-based predictive control*, 2003, section 2.9).
        The block ``"u"`` must hold ``u_0 .. u_{N-1}`` and ``eliminate`` ``x_1 .. x_N``.

        Raises
        ------
        ValueError
            If the equality rows do not match the block (count or rank).
        """
        P = qp.P.toarray()
        P = P + P.T - np.diag(np.diag(P))
        A = qp.A.toarray()
        ne, nz = qp.n_eq, P.shape[0]
        npar = qp.Bp.shape[1]
        blk = qp.blocks[eliminate]
        # z = Tf z' + Tfp p: the change of variables of the pre-stabilisation (identity without)
        Tf, Tfp = np.eye(nz), np.zeros((nz, npar))
        if feedback is not None:
            K = np.atleast_2d(np.asarray(feedback, dtype=float))
            m, n = K.shape
            ub = qp.blocks["u"]
            N = (ub.stop - ub.start) // m
            if (blk.stop - blk.start) != N * n or n > npar:
                raise ValueError("feedback: the blocks do not hold N inputs and N states")
            Tfp[ub.start : ub.start + m, :n] = K
            for i in range(1, N):
                Tf[ub.start + i * m : ub.start + (i + 1) * m, blk.start + (i - 1) * n :][:, :n] = K
        keep = np.ones(nz, dtype=bool)
        keep[blk] = False
        ix, iv = np.flatnonzero(~keep), np.flatnonzero(keep)
        if ne != ix.size:
            raise ValueError(
                f"cannot condense: {ne} equality rows for the {ix.size} variables of block "
                f"{eliminate!r}"
            )
        Aeq = A[:ne] @ Tf
        beq0, Beq = qp.b0[:ne], qp.Bp[:ne] - A[:ne] @ Tfp
        Ax, Av = Aeq[:, ix], Aeq[:, iv]
        if ne and np.linalg.matrix_rank(Ax) < ne:
            raise ValueError(f"cannot condense: the equality rows do not determine {eliminate!r}")
        Z = np.zeros((nz, iv.size))
        z0 = np.zeros(nz)
        Zp = np.zeros((nz, npar))
        Z[iv, np.arange(iv.size)] = 1.0
        if ne:
            Z[ix] = -np.linalg.solve(Ax, Av)
            z0[ix] = np.linalg.solve(Ax, beq0)
            Zp[ix] = np.linalg.solve(Ax, Beq)
        Z, z0, Zp = Tf @ Z, Tf @ z0, Tf @ Zp + Tfp
        H = Z.T @ P @ Z
        H = 0.5 * (H + H.T)
        f0 = Z.T @ (P @ z0 + qp.q0)
        F = Z.T @ (P @ Zp + qp.Qp)
        c0 = float(0.5 * z0 @ P @ z0 + qp.q0 @ z0)
        c_p = Zp.T @ (P @ z0 + qp.q0) + qp.Qp.T @ z0
        C_pp = Zp.T @ P @ Zp + Zp.T @ qp.Qp + qp.Qp.T @ Zp
        Ai = A[ne:]
        G = Ai @ Z
        w0 = qp.b0[ne:] - Ai @ z0
        E = qp.Bp[ne:] - Ai @ Zp
        rn = np.abs(G).max(axis=1) if G.size else np.zeros(G.shape[0])
        scale = np.maximum(np.abs(Ai).max(axis=1), 1.0) if Ai.size else np.ones(0)
        on_v = rn > 1e-12 * scale
        data = ~on_v
        rn_d = np.maximum(np.abs(np.hstack([E[data], w0[data, None]])).max(axis=1), 1e-300)
        rv = rn[on_v]
        G[np.abs(G) < 1e-15] = 0.0
        ev = np.linalg.eigvalsh(H) if H.size else np.zeros(0)
        singular = bool(ev.size and ev[0] <= 1e-10 * max(ev[-1], 1e-300))
        return cls(
            H=H,
            f0=f0,
            F=F,
            G=G[on_v] / rv[:, None],
            w0=w0[on_v] / rv,
            E=E[on_v] / rv[:, None],
            d0=w0[data] / rn_d,
            Dp=E[data] / rn_d[:, None],
            Z=Z,
            z0=z0,
            Zp=Zp,
            c0=c0,
            c_p=c_p,
            C_pp=C_pp,
            singular=singular,
        )

    def z(self, v, p) -> np.ndarray:
        """The ParametricQP's variables ``z = Z v + z0 + Zp p``."""
        return self.Z @ v + self.z0 + self.Zp @ p

    def cost(self, v, p) -> float:
        """The ParametricQP's cost at ``z(v, p)``: condensed cost plus the constant part."""
        v, p = np.asarray(v, dtype=float), np.asarray(p, dtype=float)
        return float(
            0.5 * v @ self.H @ v
            + (self.f0 + self.F @ p) @ v
            + self.c0
            + self.c_p @ p
            + 0.5 * p @ self.C_pp @ p
        )

    def data_feasible(self, p, tol: float = 1e-9) -> bool:
        """Whether the rows on the data only hold at ``p`` (``d0 + Dp p >= -tol``)."""
        return bool(np.all(self.d0 + self.Dp @ p >= -tol))


class DaqpQP:
    """A persistent ``daqp.Model`` for a :class:`CondensedQP`; :meth:`solve` updates ``f``, ``b``.

    Parameters
    ----------
    cqp : CondensedQP
    settings : rhsc_linear.SolverSettings
        ``max_iter`` becomes DAQP's ``iter_limit`` (active-set iterations, summed over the
        proximal outer iterations), ``time_limit`` its ``time_limit``, ``tol_feas`` its
        ``primal_tol`` (on the unit-normalised rows).
    eps_prox : float, optional
        DAQP's proximal weight: default ``1e-6`` when ``cqp.H`` is singular (proximal-point
        iterations, module docstring), ``0`` otherwise.

    The model warm-starts from the previous solve's working set (faster; the optimum does not
    depend on it).  :meth:`solve` is not thread-safe by itself: the controllers serialise it.
    Pickling and ``copy.deepcopy`` rebuild the model.
    """

    def __init__(self, cqp: CondensedQP, settings, eps_prox: float | None = None, extra=None):
        self.cqp = cqp
        self.settings = settings
        self.eps_prox = (1e-6 if cqp.singular else 0.0) if eps_prox is None else float(eps_prox)
        nv, nc, nd = cqp.nv, cqp.G.shape[0], cqp.d0.size
        # one matrix-vector product per step: [f; b; d; extra] = off + M p
        Mx, ox = (np.zeros((0, cqp.n_param)), np.zeros(0)) if extra is None else extra
        self._M = np.ascontiguousarray(np.vstack([cqp.F, cqp.E, cqp.Dp, Mx]))
        self._off = np.concatenate([cqp.f0, cqp.w0, cqp.d0, ox])
        self._nv = nv
        self._nc = nc
        self._nfb = nv + nc
        self._nd_end = nv + nc + nd
        self._has_data_rows = nd > 0
        self._build()

    def _daqp_settings(self) -> dict:
        s = self.settings
        out = {
            "iter_limit": int(s.max_iter) if s.max_iter > 1 else 1,
            "primal_tol": float(s.tol_feas),
            "eps_prox": self.eps_prox,
            # stopping tolerance of the proximal iterations; DAQP's automatic choice stops
            # about 1e-6 from the optimum on the thesis examples, 1e-10 at 1e-9 (same speed)
            "eta_prox": 1e-10,
        }
        if np.isfinite(s.time_limit):
            out["time_limit"] = float(s.time_limit)
        return out

    def _build(self):
        import daqp

        from invsets.errors import SolverError

        cqp = self.cqp
        self._model = daqp.Model()
        self._model.settings = self._daqp_settings()  # read by setup (the factorisation)
        flag, _ = self._model.setup(
            np.ascontiguousarray(cqp.H),
            cqp.f0.copy(),
            np.ascontiguousarray(cqp.G),
            cqp.w0.copy(),
            np.full(self._nc, _NO_LOWER),
            np.zeros(self._nc, dtype=np.int32),
        )
        if flag < 0 and self.eps_prox == 0.0:  # H numerically singular after all: proximal
            self.eps_prox = 1e-6
            return self._build()
        if flag < 0:
            raise SolverError(
                f"DAQP could not set up the condensed QP: {_raw(flag)}; use another back end"
            )

    def __getstate__(self):
        state = self.__dict__.copy()
        del state["_model"]
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._build()

    def solve_v(self, p):
        """``(v, exitflag, info)`` for the parameter ``p`` (no argument checks; the fast path).

        When a row on the data only fails (by more than ``1e-9``) DAQP is not called and the
        flag is ``-1`` (infeasible), ``v`` and ``info`` are ``None``.
        """
        v, flag, info, _ = self.solve_v_extra(p)
        return v, flag, info

    def solve_v_extra(self, p):
        """``(v, exitflag, info, e)``: :meth:`solve_v` and the extra rows ``e = e0 + Me p``."""
        fb = self._off + self._M @ p
        nv, nfb, nde = self._nv, self._nfb, self._nd_end
        if self._has_data_rows and fb[nfb:nde].min() < -1e-9:
            return None, -1, None, fb[nde:]
        self._model.update(f=fb[:nv], bupper=fb[nv:nfb])
        v, _fval, flag, info = self._model.solve()
        return v, flag, info, fb[nde:]

    def solve(self, p):
        """Solve for ``p``; return ``(z or None, raw status, iterations, solver_time, wall_time)``.

        ``z`` (the ParametricQP's variables) is returned for the statuses whose point is worth
        verifying (optimal, suboptimal, iteration or time limit), ``None`` otherwise; the raw
        status is ``"DAQP <flag> (<meaning>)"``.  The rows on the data only are checked first:
        when one fails, the QP is infeasible and DAQP is not called.
        """
        t0 = time.perf_counter()
        p = np.asarray(p, dtype=float)
        v, flag, info = self.solve_v(p)
        if info is None:
            return None, _raw(-1) + ": a row on the data only fails", 0, 0.0, time.perf_counter() - t0
        status = status_from_daqp(flag)
        z = None
        if status in (ST.OPTIMAL, ST.SUBOPTIMAL, ST.ITERATION_LIMIT, ST.TIME_LIMIT):
            v = np.asarray(v, dtype=float)
            if v.shape == (self._nv,) and np.all(np.isfinite(v)):
                z = self.cqp.z(v, p)
        return (
            z,
            _raw(flag),
            int(info.get("iterations", -1)),
            float(info.get("solve_time", float("nan"))),
            time.perf_counter() - t0,
        )


class CompiledStep:
    """``u = f(x, r)``: a controller's first input by the condensed QP and DAQP, lean.

    Built by ``controller.compile()`` (:class:`~rhsc_linear.TrackingRHSC`,
    :class:`~rhsc_linear.TrackingMPC`).  A call does only: the parameter ``p = [x; c]``, one
    matrix-vector product for DAQP's vectors, one warm-started DAQP solve, and the first
    input read off the solution.  Skipped, compared with ``controller.step``: the argument
    checks (``x`` must be a float array of shape ``(n,)``, ``r`` of shape ``(p,)``), the
    predicted trajectory, cost and residual, and the :class:`~rhsc_core.StepResult`.  The QP
    and its solution are those of the ``"daqp"`` back end.  When DAQP does not return an
    optimal solution the call returns ``controller.step(x, r).u`` instead (the controller's
    own back end and fallback, without a previous plan: the terminal law from ``x`` if it
    fails too); :attr:`n_fallbacks` counts those calls.

    The evaluator has its own ``daqp.Model`` (its working set is the only state kept between
    calls, a warm start that does not change the optimum); it is not thread-safe: use one per
    thread.

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import examples
    >>> from rhsc_linear import TrackingRHSC
    >>> ex = examples.siso()
    >>> ctrl = TrackingRHSC(ex.design, ex.X, ex.U, 5)
    >>> f = ctrl.compile()
    >>> u = f(np.array([0.0, 0.0]), np.array([0.5]))
    >>> u.round(4).tolist(), bool(abs(u - ctrl.step([0, 0], 0.5).u).max() < 1e-6)
    ([0.5714], True)
    """

    def __init__(self, controller):
        self.controller = controller
        cqp = controller.condensed_qp
        # u_0 = Zu v + (zu + Zup p): rows of the map z(v, p); the p-part rides along the matvec
        rows = controller._qp.blocks["u"]
        rows = slice(rows.start, rows.start + controller.m)
        self._Zu = np.ascontiguousarray(cqp.Z[rows])
        self._solver = DaqpQP(cqp, controller.settings, extra=(cqp.Zp[rows], cqp.z0[rows]))
        # p = [x; clip(Tc r)] (the controllers' _param), computed into one buffer
        self._Tc, self._bounds = controller._param_map()
        self._scalar = _scalar_map(self._Tc, self._bounds)
        self.n_fallbacks = 0
        self._bind()

    def _bind(self):
        """The call's buffers: ``p = [x; c]``, and ``[f; b; d; e] = off + M p`` in one array
        whose views are DAQP's vectors, the data-only rows and the extra rows of ``u_0``
        (rebuilt after unpickling and copying, which would turn the views into copies)."""
        n = self.controller.n
        self._p = np.zeros(self.controller.condensed_qp.n_param)
        self._px, self._pc = self._p[:n], self._p[n:]
        s = self._solver
        self._buf = np.empty(s._off.size)
        self._fv, self._bv = self._buf[: s._nv], self._buf[s._nv : s._nfb]
        self._dv, self._ev = self._buf[s._nfb : s._nd_end], self._buf[s._nd_end :]
        self._data_rows = s._has_data_rows

    def __getstate__(self):
        state = self.__dict__.copy()
        for k in ("_p", "_px", "_pc", "_buf", "_fv", "_bv", "_dv", "_ev"):
            del state[k]
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._bind()

    def parameter(self, x, r) -> np.ndarray:
        """The QP's parameter (a view of an internal buffer, overwritten by the next call)."""
        self._px[:] = x
        if self._scalar is not None:  # one reference: Python floats beat three ufunc calls
            t, lo, hi = self._scalar
            v = t * float(r[0])
            self._p[-1] = lo if v < lo else hi if v > hi else v
            return self._p
        pc = self._pc
        np.dot(self._Tc, r, out=pc)
        if self._bounds is not None:  # np.clip's Python wrapper costs more than two ufuncs
            np.minimum(np.maximum(pc, self._bounds[0], out=pc), self._bounds[1], out=pc)
        return self._p

    def __call__(self, x, r):
        """The first input for the state ``x`` (shape ``(n,)``) and reference ``r`` (``(p,)``)."""
        s, buf = self._solver, self._buf
        np.dot(s._M, self.parameter(x, r), out=buf)
        np.add(buf, s._off, out=buf)
        if not (self._data_rows and self._dv.min() < -1e-9):  # else infeasible: no DAQP call
            model = s._model
            model.update(f=self._fv, bupper=self._bv)
            v, _fval, flag, _info = model.solve()
            if flag == 1:
                return self._Zu @ v + self._ev
        self.n_fallbacks += 1
        return self.controller.step(x, r).u


def _scalar_map(Tc, bounds):
    """``(t, lo, hi)`` when ``c = clip(t r, lo, hi)`` is one number of one reference, else None."""
    if Tc.shape != (1, 1) or bounds is None:
        return None
    return float(Tc[0, 0]), float(bounds[0][0]), float(bounds[1][0])
