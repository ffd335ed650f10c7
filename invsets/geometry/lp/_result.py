"""The outcome of one LP (:class:`LPResult`) and the names of the back ends."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BACKENDS = ("daqp", "cdd", "highs")


@dataclass(frozen=True)
class LPResult:
    """Outcome of one LP.

    Attributes
    ----------
    status : str
        ``"optimal"``, ``"infeasible"`` or ``"unbounded"``.
    x : numpy.ndarray or None
        A minimiser when ``status == "optimal"``.
    fun : float
        Optimal value (``+inf`` if infeasible, ``-inf`` if unbounded).
    backend : str
        The back end whose answer was accepted.
    """

    status: str
    x: np.ndarray | None
    fun: float
    backend: str

    @property
    def optimal(self) -> bool:
        return self.status == "optimal"
