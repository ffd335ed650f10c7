"""A dense SQP method for the small horizon NLPs, with quadratic subproblems solved by DAQP.

The problems of :mod:`rhsc_nonlinear.nlp` have a few dozen variables, simple bounds, linear rows
(input polytope, rate bounds (6.16)) and a few nonlinear rows (state constraints of the
sequential transcription, model equalities of the simultaneous one).  scipy's SLSQP solves them
well, but on them its per-iteration overhead (the least-squares subproblem in its own code, the
callbacks through scipy's wrappers) is most of the step time: measured in
``benchmarks/results/rhsc_nonlinear.md``.  This module is the same kind of method -- a
line-search SQP with an L1 exact penalty merit function, as in Kraft's SLSQP and in NPSOL, the
solver of the thesis' chapter 6 -- written for these problems:

* each iteration solves the dense QP (the linearised problem)

      ``min_d  1/2 d' H d + g' d``  s.t.  ``lo - z <= d <= hi - z``,  ``G d <= b - G z``,
      ``Ge d = be - Ge z``,  ``c_in + J_in d >= 0``,  ``c_eq + J_eq d = 0``

  with DAQP (a dual active-set solver for dense QPs); linear rows are thus met exactly
  (to DAQP's tolerance) by every full step, and the bounds at every trial point;
* the start is first moved to the closest point satisfying the bounds and linear rows (one QP),
  so that every iterate satisfies them and the merit function weighs the nonlinear rows only
  (a cold start of the engine problem violates the rate bounds (6.16), and SLSQP, which starts
  from it, often stops there with "Inequality constraints incompatible");
* ``H`` is the Gauss-Newton matrix ``2 J_r' J_r`` when the cost is a sum of squares
  ``||r(z)||^2`` and its residual Jacobian is supplied (the costs (3.22), (3.25), (6.23) and
  (2.33) all are), otherwise a damped BFGS approximation (Powell's update, as SLSQP).  With
  Gauss-Newton a BFGS matrix (started from the first Gauss-Newton matrix) is updated alongside
  and takes over after a step on which the Gauss-Newton model failed -- a shortened step, or
  less than a quarter of the predicted decrease (large residuals, where Gauss-Newton is slow:
  the first engine steps); a successful step returns to Gauss-Newton.  Tracking problems with
  small residuals thus converge in a few Gauss-Newton steps, and the others no worse than BFGS;
* a QP whose linearised nonlinear rows are incompatible is re-solved with those rows soft
  (DAQP's elastic mode) before the step is given up;
* the step length is found by backtracking on ``phi(z) = f(z) + sum_i mu_i |viol_i(z)|`` with
  Powell's penalty update ``mu_i = max(|lambda_i|, (mu_i + |lambda_i|) / 2)``.

Termination mirrors SLSQP's test with ``acc = tol``: the sum of the constraint violations is below
``tol`` and the cost changed by less than ``tol`` (or the step is shorter than ``tol``), or the QP
predicts a decrease below ``tol`` at a feasible point.  The result codes are SLSQP's
(0 converged, 4 incompatible linearisation, 8 no descent for the line search, 9 iteration
limit), so :func:`rhsc_core.status.from_scipy` maps them (``method="slsqp"``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import daqp
import numpy as np

__all__ = ["SQPResult", "sqp", "HESSIANS"]

#: ``NLPSettings.hessian`` for the ``"sqp"`` solver
HESSIANS = ("auto", "gauss-newton", "bfgs")

_MESSAGES = {
    0: "Optimization terminated successfully",
    4: "Inequality constraints incompatible",
    8: "Positive directional derivative for linesearch",
    9: "Iteration limit reached",
}
_EQ, _SOFT = 5, 8  # DAQP constraint senses
_QP_SETTINGS = {"primal_tol": 1e-12, "iter_limit": 2000}


@dataclass(frozen=True)
class SQPResult:
    """Outcome of :func:`sqp`: the last iterate, an SLSQP-style status code, the effort.

    ``status``: 0 converged, 4 the linearised constraints were incompatible (even in elastic
    mode), 8 no decrease of the merit function along the QP step, 9 iteration limit.
    ``nit`` counts the QP subproblems solved (major iterations), ``nfev`` the points evaluated.
    """

    x: np.ndarray
    success: bool
    status: int
    message: str
    nit: int
    nfev: int
    qp_iterations: int


def _violation(c_in, c_eq, Gz_minus_b, Gez_minus_be):
    """Per-row violations of ``c_in >= 0``, ``c_eq = 0``, ``G z <= b``, ``Ge z = be``."""
    return np.concatenate(
        [np.maximum(-c_in, 0.0), np.abs(c_eq), np.maximum(Gz_minus_b, 0.0), np.abs(Gez_minus_be)]
    )


def sqp(
    evaluate: Callable,
    z0,
    lo,
    hi,
    G,
    b,
    Ge,
    be,
    *,
    tol: float = 1e-10,
    max_iterations: int = 100,
    hessian: str = "auto",
    max_backtracks: int = 12,
) -> SQPResult:
    """Minimise ``f(z)`` s.t. ``lo <= z <= hi``, ``G z <= b``, ``Ge z = be``, ``c_in(z) >= 0``,
    ``c_eq(z) = 0`` by SQP with DAQP subproblems (module docstring).

    Parameters
    ----------
    evaluate : callable
        ``evaluate(z, order)``: ``order=0`` returns ``(f, c_in, c_eq)``; ``order=1`` returns
        ``(f, g, c_in, J_in, c_eq, J_eq, Jr)`` with ``g = ∇f``, the constraint Jacobians and
        ``Jr`` the residual Jacobian when ``f = ||r||^2`` (``None`` otherwise).  A point is
        evaluated once per order (the caller caches by ``z``).
    z0 : array_like
        Start; clipped into the bounds.
    lo, hi : array_like
        Bounds (``±inf`` allowed).
    G, b, Ge, be : arrays
        Linear rows (``(0, n)`` arrays when there are none).
    tol : float
        ``acc`` of the termination test (absolute, on the cost and on the violations).
    max_iterations : int
        Largest number of QP subproblems.
    hessian : {"auto", "gauss-newton", "bfgs"}
        ``"auto"``: Gauss-Newton when ``evaluate`` returns ``Jr``, BFGS otherwise.
    max_backtracks : int
        Step halvings per line search before it is given up.

    Returns
    -------
    SQPResult

    Examples
    --------
    The closest point to ``(2, 1)`` in the unit disc with ``z_0 <= 0.9``, as a sum of squares:

    >>> import numpy as np
    >>> def ev(z, order):
    ...     r = z - np.array([2.0, 1.0]); c = np.array([1.0 - z @ z])
    ...     if order == 0:
    ...         return r @ r, c, np.zeros(0)
    ...     return r @ r, 2 * r, c, -2 * z[None, :], np.zeros(0), np.zeros((0, 2)), np.eye(2)
    >>> res = sqp(ev, [0.0, 0.0], [-np.inf] * 2, [0.9, np.inf], np.zeros((0, 2)), np.zeros(0),
    ...           np.zeros((0, 2)), np.zeros(0))
    >>> res.status, np.round(res.x, 6).tolist()
    (0, [0.894427, 0.447214])
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    z = np.clip(np.asarray(z0, dtype=float).ravel(), lo, hi)
    n = z.size
    G = np.asarray(G, dtype=float).reshape(-1, n)
    Ge = np.asarray(Ge, dtype=float).reshape(-1, n)
    b = np.asarray(b, dtype=float).ravel()
    be = np.asarray(be, dtype=float).ravel()
    nG, nGe = G.shape[0], Ge.shape[0]

    qp_its = 0
    if (nG and np.max(G @ z - b) > 0.0) or (nGe and np.max(np.abs(Ge @ z - be)) > 0.0):
        # start on the linear rows: the closest point of {bounds, G z <= b, Ge z = be}; every
        # later iterate then satisfies them (full QP steps meet them, and the set is convex),
        # so the merit function only weighs the nonlinear rows
        Alin = np.vstack([G, Ge])
        sl = np.zeros(n + nG + nGe, dtype=np.int32)
        sl[n + nG :] = _EQ
        zp, _, flag, info = daqp.solve(
            np.eye(n), -z, Alin, np.concatenate([hi, b, be]),
            np.concatenate([lo, np.full(nG, -np.inf), be]), sl, **_QP_SETTINGS,
        )
        qp_its += int(info["iterations"])
        if flag < 0:  # the linear rows alone are incompatible: no feasible point exists
            return SQPResult(z, False, 4, _MESSAGES[4] + " (linear constraints)", 0, 0, qp_its)
        z = np.clip(zp, lo, hi)

    f, g, c_in, J_in, c_eq, J_eq, Jr = evaluate(z, 1)
    nfev = 1
    n_in, n_eq = c_in.size, c_eq.size
    use_gn = hessian == "gauss-newton" or (hessian == "auto" and Jr is not None)
    if use_gn and Jr is None:
        raise ValueError("hessian='gauss-newton' needs the residual Jacobian from evaluate")
    A = np.empty((nG + nGe + n_in + n_eq, n))
    A[:nG], A[nG : nG + nGe] = G, Ge
    sense = np.zeros(n + A.shape[0], dtype=np.int32)
    sense[n + nG : n + nG + nGe] = _EQ
    sense[n + nG + nGe + n_in :] = _EQ
    soft = sense.copy()
    soft[n + nG + nGe :] = np.where(sense[n + nG + nGe :] == _EQ, _EQ + _SOFT, _SOFT)
    mu = np.zeros(n_in + n_eq + nG + nGe)  # penalties, in the row order of _violation
    eye = np.eye(n)

    def gauss_newton(Jr):
        H = 2.0 * (Jr.T @ Jr)
        H += (1e-10 * max(1.0, float(np.max(np.diag(H))))) * eye
        return H

    B = gauss_newton(Jr) if use_gn else eye.copy()  # the BFGS matrix, updated at every step
    gn_ok = use_gn  # the hybrid rule (module docstring): Gauss-Newton while it reduces f well
    viol = _violation(c_in, c_eq, G @ z - b, Ge @ z - be)
    status = 9
    nit = 0
    while nit < max_iterations:
        nit += 1
        H = gauss_newton(Jr) if gn_ok else B
        A[nG + nGe : nG + nGe + n_in] = J_in
        A[nG + nGe + n_in :] = J_eq
        rG, rGe = b - G @ z, be - Ge @ z
        bu = np.concatenate([hi - z, rG, rGe, np.full(n_in, np.inf), -c_eq])
        bl = np.concatenate([lo - z, np.full(nG, -np.inf), rGe, -c_in, -c_eq])
        d, _, flag, info = daqp.solve(H, g, A, bu, bl, sense, **_QP_SETTINGS)
        qp_its += int(info["iterations"])
        if flag < 0 and n_in + n_eq:  # incompatible linearisation: elastic mode
            d, _, flag, info = daqp.solve(H, g, A, bu, bl, soft, **_QP_SETTINGS)
            qp_its += int(info["iterations"])
        if flag < 0 or not np.all(np.isfinite(d)):
            status = 4
            break
        d = np.clip(d, lo - z, hi - z)
        lam = np.asarray(info["lam"], dtype=float)
        lam_rows = lam[n:]
        # penalty per row of _violation: (c_in, c_eq, G, Ge)
        lam_v = np.abs(
            np.concatenate(
                [
                    lam_rows[nG + nGe : nG + nGe + n_in],
                    lam_rows[nG + nGe + n_in :],
                    lam_rows[:nG],
                    lam_rows[nG : nG + nGe],
                ]
            )
        )
        mu = np.maximum(lam_v, 0.5 * (mu + lam_v))
        vsum = float(viol.sum())
        predicted = float(g @ d + 0.5 * d @ (H @ d))
        if vsum > 0.0 and predicted > 0.0:
            # a step that restores feasibility at a (second-order) cost increase: the penalty must
            # outweigh it, or the merit function rejects the step that removes the violation
            # (Nocedal & Wright (18.36) with rho = 1/2); with multipliers near zero (costs near
            # zero) Powell's rule alone leaves it too small and the iterates stall
            mu = np.maximum(mu, 2.0 * predicted / vsum)
        dphi = float(g @ d) - float(mu @ viol)
        if vsum < tol and (abs(predicted) < tol or float(np.linalg.norm(d)) < tol):
            status = 0
            break
        if dphi >= 0.0:
            if vsum < tol and abs(dphi) < 10.0 * tol:
                status = 0
            else:
                status = 8
            break
        phi = f + float(mu @ viol)
        alpha = 1.0
        accepted = False
        for _ in range(max_backtracks):
            zt = np.clip(z + alpha * d, lo, hi)
            ft, cin_t, ceq_t = evaluate(zt, 0)
            nfev += 1
            vt = _violation(cin_t, ceq_t, G @ zt - b, Ge @ zt - be)
            phit = ft + float(mu @ vt)
            if phit <= phi + 0.1 * alpha * dphi:
                accepted = True
                break
            # safeguarded quadratic interpolation of the merit along d (as SLSQP, at least 0.1)
            denom = phit - phi - alpha * dphi
            a_new = -0.5 * dphi * alpha * alpha / denom if denom > 0 else 0.5 * alpha
            alpha = min(0.5 * alpha, max(0.1 * alpha, a_new))
        if not accepted:
            status = 8
            break
        f_old, g_old, Jin_old, Jeq_old = f, g, J_in, J_eq
        z_old = z
        z = zt
        step = z - z_old
        # the termination test needs only the values of the line search's last point: the
        # derivatives are evaluated when the method goes on
        if float(vt.sum()) < tol and (abs(ft - f_old) < tol or float(np.linalg.norm(step)) < tol):
            status = 0
            break
        f, g, c_in, J_in, c_eq, J_eq, Jr = evaluate(z, 1)
        viol = _violation(c_in, c_eq, G @ z - b, Ge @ z - be)
        # keep Gauss-Newton while its model predicts the decrease (a full step that achieves at
        # least a quarter of the predicted one); otherwise the BFGS matrix takes over
        gn_ok = use_gn and alpha == 1.0 and (f_old - f) >= -0.25 * predicted
        # damped BFGS on the Lagrangian's gradient (Powell; linear rows carry no curvature)
        lin = lam_rows[nG + nGe : nG + nGe + n_in]
        leq = lam_rows[nG + nGe + n_in :]
        y = g - g_old
        if n_in:
            y = y + (J_in - Jin_old).T @ lin  # DAQP's multipliers carry their sign
        if n_eq:
            y = y + (J_eq - Jeq_old).T @ leq
        Bs = B @ step
        sBs = float(step @ Bs)
        sy = float(step @ y)
        if sBs > 0:
            if sy < 0.2 * sBs:
                theta = 0.8 * sBs / (sBs - sy)
                y = theta * y + (1.0 - theta) * Bs
                sy = float(step @ y)
            if sy > 0:
                B = B - np.outer(Bs, Bs) / sBs + np.outer(y, y) / sy
    return SQPResult(
        x=z,
        success=status == 0,
        status=status,
        message=_MESSAGES[status],
        nit=nit,
        nfev=nfev,
        qp_iterations=qp_its,
    )
