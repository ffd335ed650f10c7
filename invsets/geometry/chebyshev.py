"""The Chebyshev ball of ``{y : Ar y <= br}``: one LP (:func:`invsets.geometry.lp.solve_lp`).

Used by redundancy removal (the interior point of its rays and certificates) and by the Qhull
routes (the interior point of a halfspace intersection).
"""

from __future__ import annotations

import numpy as np

from .lp import solve_lp

__all__ = ["chebyshev_ball"]


def chebyshev_ball(Ar, br):
    """Max-radius ball in ``{y : Ar y <= br}`` (rows unit norm); radius capped."""
    m, d = Ar.shape
    cap = 1e3 * (1.0 + np.abs(br).max(initial=0.0))
    c = np.zeros(d + 1)
    c[-1] = -1.0
    A_ub = np.vstack([np.hstack([Ar, np.ones((m, 1))]), np.eye(1, d + 1, d), -np.eye(1, d + 1, d)])
    b_ub = np.concatenate([br, [cap, 0.0]])
    res = solve_lp(c, A_ub, b_ub)
    if res.status != "optimal":
        return None, -np.inf
    r = res.x[-1]
    return res.x[:d], (np.inf if r >= cap * (1 - 1e-9) else float(r))
