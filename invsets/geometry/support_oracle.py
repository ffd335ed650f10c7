"""Support function of a growing polyhedron, with warm-started LPs.

The invariant-set iterations ask, step after step, for
``h_P(a) = max {a . x : G x <= g}`` where ``P`` only ever gains rows, and for
directions ``a`` that come in families (the successors ``F_j A^k`` of one
constraint row ``j``) which change little from one step to the next.
:class:`SupportOracle` keeps one HiGHS model per family, in the *dual* form

    ``min g . y  s.t.  G^T y = a,  y >= 0``  (value ``h_P(a)``, LP duality),

whose basis is only ``d x d`` (``d`` = dimension of the set, small), whose
previous optimal basis stays dual feasible when ``a`` changes (only the
right-hand side moves), and to which new rows of ``P`` are new columns.  The
maximiser ``x`` is the dual of the equality rows.  Every answer is certified
from both sides (``x`` feasible, the model's ``y`` a dual certificate, both
giving the value, to 1e-9: ``invsets.geometry.lp._certified``; HiGHS runs at 1e-10 tolerances) and any failed
check or solver failure is re-solved by
:func:`invsets.geometry.lp.max_linear` (cddlib, then scipy's HiGHS).

HiGHS is the solver scipy's ``linprog`` wraps; its Python bindings
(``highspy``) come with cvxpy, a dependency of this project.  Where
``highspy`` cannot be imported the oracle answers every query with
:func:`~invsets.geometry.lp.max_linear`.
"""

from __future__ import annotations

import numpy as np

from .lp import _highspy_add_cols, _highspy_dual_model, _highspy_solve, _hs, max_linear

__all__ = ["SupportOracle"]


class SupportOracle:
    """``h_P(a)`` for ``P = {x : G x <= g}``, a polyhedron that gains rows.

    Parameters
    ----------
    G, g : ndarray, shapes (m, d), (m,)
        Initial rows (ideally unit norm).

    Examples
    --------
    >>> import numpy as np
    >>> P = SupportOracle(np.vstack([np.eye(2), -np.eye(2)]), np.ones(4))
    >>> float(P.max(np.array([1.0, 1.0]))[0])
    2.0
    >>> P.add_rows(np.array([[1.0, 1.0]]) / np.sqrt(2), np.array([1.0 / np.sqrt(2)]))
    >>> round(float(P.max(np.array([1.0, 1.0]))[0]), 12)
    1.0
    """

    def __init__(self, G, g):
        G = np.asarray(G, dtype=float)
        self.d = G.shape[1]
        self.G = G.copy()
        self.g = np.asarray(g, dtype=float).copy()
        self._models: dict = {}  # key -> [Highs model, number of rows of G it holds]
        self.n_fallbacks = 0

    def add_rows(self, Gn, gn) -> None:
        """Intersect ``P`` with ``{Gn x <= gn}``."""
        Gn = np.asarray(Gn, dtype=float).reshape(-1, self.d)
        if Gn.shape[0]:
            self.G = np.vstack([self.G, Gn])
            self.g = np.concatenate([self.g, np.asarray(gn, dtype=float).ravel()])

    def drop(self, key) -> None:
        """Forget the warm-start model of a family of directions."""
        self._models.pop(key, None)

    def max(self, a, key=None):
        """``(h_P(a), x)``: the value and a maximiser; ``(inf, None)`` if unbounded, ``(-inf, None)`` if empty.

        ``key`` names the family ``a`` belongs to: queries with the same key
        warm-start from each other's basis.
        """
        a = np.asarray(a, dtype=float)
        m = self.G.shape[0]
        if _hs is None or m == 0:
            return max_linear(a, self.G, self.g)
        entry = self._models.get(key)
        if entry is None:
            entry = self._models[key] = [_highspy_dual_model(self.G, self.g), m]
        elif entry[1] < m:
            _highspy_add_cols(entry[0], self.G[entry[1]:], self.g[entry[1]:])
            entry[1] = m
        out = _highspy_solve(entry[0], a, self.G, self.g)
        if out is not None:
            return out[:2]
        # an unproved status (also "unbounded"/"infeasible", rare here), a failed check or a
        # solver error: the facade decides, and the model starts afresh next time
        self.n_fallbacks += 1
        self.drop(key)
        return max_linear(a, self.G, self.g)
