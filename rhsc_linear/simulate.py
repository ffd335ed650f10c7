"""The closed loop of algorithm 4: :func:`rhsc_core.simulate`, re-exported.

``simulate(controller, plant, x0, r, ...)`` with ``plant = (A, B)`` (or any callable
``x_next = plant(x, u)``) runs any controller of this package; the former form
``simulate(controller, A, B, x0, r, C=...)`` still works and emits a :class:`DeprecationWarning`.

>>> import numpy as np
>>> from invsets import examples
>>> from rhsc_linear import TrackingRHSC, simulate
>>> ex = examples.siso()
>>> cl = simulate(TrackingRHSC(ex.design, ex.X, ex.U, 5), (ex.A, ex.B), [0, 0], np.full(30, 0.5))
>>> cl.x.shape, cl.u.shape, cl.y.shape, cl.all_optimal, round(float(cl.y[-1, 0]), 6)
((31, 2), (30, 1), (30, 1), True, 0.5)
"""

from __future__ import annotations

from rhsc_core.result import ClosedLoopResult
from rhsc_core.simulate import linear_plant, simulate

__all__ = ["simulate", "ClosedLoopResult", "linear_plant"]
