"""Closed-loop simulation (algorithm 2 / algorithm 3 of the thesis): :func:`rhsc_core.simulate`.

``simulate(controller, f, x0, r=None, steps=...)`` with ``f`` a callable plant
``x(k+1) = f(x(k), u(k))`` or a :class:`~rhsc_nonlinear.NonlinearModel`, and the hooks of
:func:`rhsc_core.simulate` (``measure``, callable references, ``u_prev``, ``progress``).  The
plant may differ from the controller's prediction model (robustness studies); the thesis'
analysis assumes it does not.  :class:`SimulationResult` is the former name of
:class:`rhsc_core.ClosedLoopResult`.
"""

from __future__ import annotations

from rhsc_core.result import ClosedLoopResult
from rhsc_core.simulate import simulate

__all__ = ["simulate", "SimulationResult", "ClosedLoopResult"]

#: The former name of :class:`rhsc_core.ClosedLoopResult` (one closed-loop type for both packages).
SimulationResult = ClosedLoopResult
