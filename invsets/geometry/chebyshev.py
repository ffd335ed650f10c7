"""The Chebyshev ball of ``{y : Ar y <= br}``: one LP.

Used by redundancy removal (the interior point of its rays and certificates) and by the Qhull
routes (the interior point of a halfspace intersection).  The LP ``max r  s.t.  Ar y + r <= br,
0 <= r <= cap`` goes to DAQP directly (the radius as a bounded variable, no stacked matrices;
about a third of the cost of the general :func:`invsets.geometry.lp.solve_lp` path at 25 rows),
and its answer is certified from both sides with DAQP's multipliers (:func:`_certified_ball`);
anything unproved goes through :func:`~invsets.geometry.lp.solve_lp`'s chain of back ends.
"""

from __future__ import annotations

import numpy as np

from ..tolerance import LP_CERT_REL
from .lp import _tick, solve_lp
from .lp._daqp_backend import _DAQP_INF, _DAQP_LP_SETTINGS, _DAQP_MAX_ROWS

try:
    import daqp as _daqp
except ImportError:  # pragma: no cover - DAQP is a dependency
    _daqp = None

__all__ = ["chebyshev_ball"]


def chebyshev_ball(Ar, br):
    """Max-radius ball in ``{y : Ar y <= br}`` (rows unit norm); radius capped."""
    m, d = Ar.shape
    cap = 1e3 * (1.0 + np.abs(br).max(initial=0.0))
    out = _daqp_ball(Ar, br, cap)
    if out is None:
        c = np.zeros(d + 1)
        c[-1] = -1.0
        A_ub = np.vstack([np.hstack([Ar, np.ones((m, 1))]), np.eye(1, d + 1, d), -np.eye(1, d + 1, d)])
        b_ub = np.concatenate([br, [cap, 0.0]])
        res = solve_lp(c, A_ub, b_ub)
        if res.status != "optimal":
            return None, -np.inf
        out = res.x[:d], float(res.x[-1])
    y, r = out
    return y, (np.inf if r >= cap * (1 - 1e-9) else float(r))


def _daqp_ball(Ar, br, cap):
    """``(y, r)`` of the Chebyshev LP by DAQP, certified, or None (then the LP chain decides)."""
    m, d = Ar.shape
    if _daqp is None or m == 0 or m > _DAQP_MAX_ROWS:
        return None
    G = np.empty((m, d + 1))
    G[:, :d] = Ar
    G[:, d] = 1.0
    # simple bounds first (y free, 0 <= r <= cap), then the rows
    bu = np.empty(m + d + 1)
    bl = np.empty(m + d + 1)
    bu[:d] = _DAQP_INF
    bl[:d] = -_DAQP_INF
    bu[d], bl[d] = cap, 0.0
    bu[d + 1:] = br
    bl[d + 1:] = -_DAQP_INF
    f = np.zeros(d + 1)
    f[d] = -1.0
    try:
        z, _, flag, info = _daqp.solve(None, f, G, bu, bl, np.zeros(m + d + 1, dtype=np.int32),
                                       **_DAQP_LP_SETTINGS)
    except Exception:  # noqa: BLE001 - any failure: the LP chain decides
        return None
    _tick("daqp")
    if flag != 1:
        return None
    z = np.asarray(z, dtype=float)
    lam = np.asarray(info["lam"], dtype=float)
    if z.shape != (d + 1,) or lam.shape != (m + d + 1,):
        return None
    if not _certified_ball(G, br, cap, z, lam[d], lam[d + 1:]):
        return None
    return z[:d], float(z[d])


def _certified_ball(G, br, cap, z, lr, u) -> bool:
    """``r = z[-1]`` is the maximum of ``r`` over ``{G z <= br, 0 <= r <= cap}``, proved from both
    sides to ``LP_CERT_REL``: ``z`` is feasible, and ``u >= 0`` (the rows' multipliers) with ``lr``
    (the radius bound's: positive at ``cap``, negative at ``0``) satisfy ``G^T u + lr e_r = e_r``
    and ``br . u + cap max(lr, 0) = r`` (LP duality).  Every comparison fails on a NaN."""
    tol = LP_CERT_REL
    r = float(z[-1])
    tv = tol * (1.0 + abs(r))
    if not (-tol <= r <= cap * (1.0 + tol)):
        return False
    if not float((G @ z - br).max()) <= tol * (1.0 + float(np.abs(br).max())):
        return False
    if not float(u.min()) >= -tol:
        return False
    res = u @ G
    res[-1] += lr - 1.0
    if not float(np.abs(res).max()) <= 2.0 * tol:
        return False
    return abs(float(br @ np.maximum(u, 0.0)) + cap * max(float(lr), 0.0) - r) <= tv
