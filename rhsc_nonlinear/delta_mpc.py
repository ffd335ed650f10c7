"""Delta-input nonlinear MPC (thesis section 2.4, eq. 2.33), the baseline of chapters 3 and 6.

    ``min ||y_{k+N} - r||_Q^2 + sum_{i=0}^{N-1} ||y_{k+i} - r||_Q^2 + ||u_{k+i} - u_{k+i-1}||_R^2``

subject to the model, ``x_i ∈ 𝒳``, ``u_i ∈ 𝒰``, ``x_{k+N} ∈ 𝒳_f`` and
``u_{k-1} = u(k-1)``.  It uses the same transcription and solver as
:class:`~rhsc_nonlinear.RHSC` (:class:`~rhsc_nonlinear.nlp.HorizonNLP`), so the
two can be timed side by side.  Its warm start is the previous plan shifted by
one with the last input held; unlike (3.33) this carries no feasibility
guarantee, so a fallback to it is verified like any other plan.
"""

from __future__ import annotations

import numpy as np

from invsets import Polytope
from invsets import _validate as check
from invsets.errors import DimensionError, EmptySetError, NonFiniteError

from rhsc_core import validate as V
from rhsc_core.fallback import FallbackPolicy
from rhsc_core.result import StepResult

from .controller import NLPSettings, _HorizonController
from .model import NonlinearModel
from .nlp import HorizonNLP

__all__ = ["DeltaInputMPC"]


def _weight(name: str, W, k: int) -> np.ndarray:
    Wm = np.eye(k) if W is None else np.asarray(W, dtype=float)
    if Wm.ndim <= 1:
        Wm = np.diag(np.broadcast_to(Wm.reshape(-1), (k,))) if Wm.size in (1, k) else Wm
    if Wm.shape != (k, k):
        raise DimensionError(
            f"{name} must be ({k}, {k}) or {k} diagonal entries, got shape {np.shape(W)}"
        )
    if not np.all(np.isfinite(Wm)):
        raise NonFiniteError(f"{name} contains NaN or inf")
    Wm = 0.5 * (Wm + Wm.T)  # same quadratic form; the gradients below assume symmetry
    if np.min(np.linalg.eigvalsh(Wm)) < 0:
        raise DimensionError(f"{name} must be positive semidefinite")
    return Wm


class DeltaInputMPC(_HorizonController):
    """Delta-input MPC (2.33) for ``x+ = f(x, u)``, ``y = h(x)``.

    Parameters
    ----------
    model : NonlinearModel
    X, U : Polytope
        State and input constraints (2.31)-(2.32).
    N : int
        Horizon.
    Q, R : array_like, optional
        Output and input-change weights (``(p, p)``/``(m, m)`` or diagonals);
        identity by default.
    terminal_set : Polytope, optional
        𝒳_f of (2.33); 𝒳 when omitted.
    du_max : array_like, optional
        Rate bounds (6.25).
    reference : array_like, optional
        Default constant reference.
    settings : NLPSettings
    fallback_policy : rhsc_core.FallbackPolicy, optional
        See :class:`~rhsc_nonlinear.RHSC`.

    Notes
    -----
    Without ``u(k-1)`` (first step, no ``u_prev``) the term ``||u_k - u_{k-1}||_R^2``
    is left out.
    """

    def __init__(
        self,
        model: NonlinearModel,
        X: Polytope,
        U: Polytope,
        N: int,
        *,
        Q=None,
        R=None,
        terminal_set: Polytope | None = None,
        du_max=None,
        reference=None,
        settings: NLPSettings | None = None,
        fallback_policy: FallbackPolicy | None = None,
    ) -> None:
        N = check.positive_int(N, "N", func="DeltaInputMPC")
        self._setup_common(
            model, X, U, du_max, reference, settings, terminal_set, fallback_policy
        )
        settings = self.settings
        d = self.__dict__
        d["_init_args"] = dict(
            model=model,
            X=X,
            U=U,
            N=int(N),
            Q=Q,
            R=R,
            terminal_set=terminal_set,
            du_max=du_max,
            reference=reference,
        )
        d.update(
            N=int(N),
            horizon=int(N),
            l=0,
            Q=V.readonly(_weight("Q", Q, model.p)),
            R=V.readonly(_weight("R", R, model.m)),
        )
        term = X if terminal_set is None else (terminal_set & X).minimal()
        if term.is_empty:
            raise EmptySetError("terminal_set ∩ X is empty")
        sets = [X] * (self.N - 1) + [term]
        d["nlp"] = HorizonNLP(
            model,
            self.N,
            sets,
            U,
            self.du_max,
            settings.transcription,
            settings.solver,
            settings.tol,
            settings.max_iterations,
            settings.hessian,
        )

    def _cost(self, Rref, u_prev):
        mdl, N, Qw, Rw = self.model, self.N, np.asarray(self.Q), np.asarray(self.R)
        up = None if u_prev is None else np.asarray(u_prev, dtype=float).reshape(mdl.m)

        def cost(X, U, grad):
            E = np.array([mdl.output(X[i]) for i in range(N + 1)]) - Rref[: N + 1]
            D = np.diff(U, axis=0) if up is None else np.diff(np.vstack([up, U]), axis=0)
            J = float(np.einsum("ij,jk,ik->", E, Qw, E) + np.einsum("ij,jk,ik->", D, Rw, D))
            if not grad:
                return J
            gX = np.zeros_like(X)
            for i in range(1, N + 1):
                gX[i] = 2.0 * mdl.output_jacobian(X[i]).T @ (Qw @ E[i])
            RD = 2.0 * D @ Rw  # dJ/dD rows (Rw symmetric)
            gU = np.zeros_like(U)
            off = 0 if up is not None else 1  # D[t] = u_{t+off} - u_{t+off-1}
            for t in range(D.shape[0]):
                gU[t + off] += RD[t]
                if t + off - 1 >= 0:
                    gU[t + off - 1] -= RD[t]
            return J, gX, gU

        return cost

    @staticmethod
    def _root(W) -> np.ndarray:
        """``L`` with ``L' L = W`` (``W`` symmetric positive semidefinite)."""
        w, V = np.linalg.eigh(W)
        return np.sqrt(np.clip(w, 0.0, None))[:, None] * V.T

    def _residual(self, Rref, u_prev):
        """The cost of :meth:`_cost` as ``||r||^2``, ``r = (Q^1/2 e_k, .., Q^1/2 e_{k+N},
        R^1/2 Δu_k, ..)``: ``residual(X, U, jac)`` -> ``r`` or ``(r, dr/dX, dr/dU)``
        (:meth:`rhsc_nonlinear.nlp.HorizonNLP.solve`); the Gauss-Newton model of the SQP."""
        mdl, N = self.model, self.N
        n, m, p = mdl.n, mdl.m, mdl.p
        LQ, LR = self._root(np.asarray(self.Q)), self._root(np.asarray(self.R))
        up = None if u_prev is None else np.asarray(u_prev, dtype=float).reshape(m)
        off = 0 if up is not None else 1  # D[t] = u_{t+off} - u_{t+off-1}
        nD = N - off

        def residual(X, U, jac):
            E = np.array([mdl.output(X[i]) for i in range(N + 1)]) - Rref[: N + 1]
            D = np.diff(U, axis=0) if up is None else np.diff(np.vstack([up, U]), axis=0)
            r = np.concatenate([(E @ LQ.T).ravel(), (D @ LR.T).ravel()])
            if not jac:
                return r
            nr = r.size
            rX = np.zeros((nr, N + 1, n))
            for i in range(1, N + 1):
                rX[i * p : (i + 1) * p, i] = LQ @ mdl.output_jacobian(X[i])
            rU = np.zeros((nr, N, m))
            base = (N + 1) * p
            for t in range(nD):
                rows = slice(base + t * m, base + (t + 1) * m)
                rU[rows, t + off] = LR
                if t + off - 1 >= 0:
                    rU[rows, t + off - 1] = -LR
            return r, rX, rU

        return residual

    def cost_of(self, x, U, r=None, u_prev=None) -> float:
        """The objective of (2.33) for an input sequence ``U`` (``N`` rows)."""
        x = self._x(x)
        U = self._plan(U)
        Rref = self._window(r, self.N + 1)
        up = self._u_prev(u_prev, None)
        return float(self._cost(Rref, up)(self.model.rollout(x, U), U, False))

    def _cold(self, x, Rref, u_prev=None):
        u0 = self._u_center if u_prev is None else np.asarray(u_prev, dtype=float)
        if not self.U.contains(u0):
            u0 = self._u_center
        U = np.tile(u0, (self.N, 1))
        try:
            return self.model.rollout(x, U), U
        except NonFiniteError:  # the model fails along the guess: let the solver report it
            return np.tile(x, (self.N + 1, 1)), U

    def _shifted(self, x, Rref, Uprev):
        U = np.vstack([Uprev[1:], Uprev[-1:]])
        return (self.model.rollout(x, U), U), False

    def step(self, x, r=None, *, u_prev=None, previous: StepResult | None = None) -> StepResult:
        """Solve (2.33) at ``x(k)``; arguments as :meth:`rhsc_nonlinear.RHSC.step`."""
        x = self._x(x)
        previous = self._previous(previous, self.N)
        Rref, note = self._clip(self._window(r, self.N + 1))
        up = self._u_prev(u_prev, previous)
        p = self.model.p
        residual = self._residual(Rref, up) if self.settings.solver == "sqp" else None
        return self._run(
            x, Rref, up, previous, self._cost(Rref, up), lambda X, R: np.zeros((0, p)), note,
            residual,
        )
