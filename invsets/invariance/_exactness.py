"""The exactness check at the stop of an MPI iteration (nominal :mod:`._mpi_float` and robust
:mod:`.robust`): the candidate rows dropped without a clear margin, proved to hold on the final
iterate by LP duals (``docs/theory.md``, section 2).

Every row of the final iterate is a row of ``X`` or a candidate that was added, so its successor
(tightened by ``h_W`` in the robust iteration) was a candidate of the next step: added (a row of
the iterate), dropped with a clear margin (its certified LP value against a larger iterate bounds
it), or dropped near its offset -- those are recorded here and proved at the end, one LP each."""

from __future__ import annotations

import numpy as np

from ..geometry.lp import max_linear_dual
from ..tolerance import CLEAR_MARGIN_MIN, EXACT_INVARIANCE_SLACK, LP_CERT_REL, TIGHT_DUAL_REL

#: a dropped row counts as dropped "with a clear margin" only beyond the certificate's accuracy
#: (LP_CERT_REL, relative) on top of the margin
_FAR_REL = 2 * LP_CERT_REL
#: the near rows are checked one LP each; beyond this many the vertex check is cheaper
_NEAR_MAX = 64


def clear_margin(tol: float) -> float:
    """How far a dropped row must miss the iterate to count as dropped with a clear margin."""
    return max(tol, CLEAR_MARGIN_MIN)


class NearRows:
    """The rows an iteration dropped without a clear margin (``cut >= -clear_margin(tol)``), each with
    its offset and the slack it may exceed it by; :attr:`usable` is False once the record can no
    longer prove anything (the caller's vertex check, if any, decides then)."""

    def __init__(self, tol: float, usable: bool = True):
        self.margin = clear_margin(tol)
        self.rows = [] if usable else None

    @property
    def usable(self) -> bool:
        return self.rows is not None

    def give_up(self) -> None:
        """A row of the iterate that is no candidate's (a contraction row, an equality of a
        reduced form), or a nearly constant candidate near ``0 <= 0``: no proof from here."""
        self.rows = None

    def constant_rows(self, off) -> None:
        """Candidates that vanished (``0 <= off``): near ones end the record."""
        if self.rows is not None and np.any(off <= self.margin):
            self.rows = None

    def dropped(self, row, off: float, cut: float, norm: float) -> None:
        """A unit candidate ``row . x <= off`` (``norm``: its norm before scaling) dropped with
        ``cut``; recorded when the cut is within the margin and the certificate's accuracy."""
        if self.rows is None or cut < -self.margin - _FAR_REL * (1.0 + abs(off)):
            return
        self.rows.append((np.array(row), float(off), EXACT_INVARIANCE_SLACK / float(norm)))
        if len(self.rows) > _NEAR_MAX:
            self.rows = None

    def hold(self, G, g) -> bool:
        """Whether every recorded row ``r x <= off`` holds on ``{G x <= g}`` up to its slack, each
        proved by the dual of one LP: ``y >= 0`` with ``y^T G = r`` (to
        :data:`~invsets.tolerance.TIGHT_DUAL_REL`) and ``y^T g <= off + slack`` bound ``r x`` on
        the whole set (LP duality).  So this proves the final iterate invariant to the slack, where
        a vertex check proves it on the vertices; ``False`` means "not proved"."""
        if self.rows is None:
            return False
        for r, off, slack in self.rows:
            val, x, y = max_linear_dual(r, G, g)
            if y is None or not val <= off + slack:
                return False
            y = np.maximum(y, 0.0)
            if not (float(y @ g) <= off + slack
                    and float(np.abs(y @ G - r).max()) <= TIGHT_DUAL_REL * (1.0 + float(np.abs(r).max()))):
                return False
        return True
