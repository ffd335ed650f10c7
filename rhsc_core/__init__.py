"""rhsc_core: the controller platform shared by :mod:`rhsc_linear` and :mod:`rhsc_nonlinear`.

One vocabulary, written once (the layer between the set library :mod:`invsets` and the two
controller packages; both import it, it imports neither):

* :class:`StepResult` -- what every controller step returns; :data:`STATUSES` and
  :mod:`rhsc_core.status` -- the one status vocabulary;
* :class:`ClosedLoopResult` and :func:`simulate` -- the one closed loop (algorithms 2-4), with
  plant callables, ``measure`` and reference hooks, ``progress``, and the steps run so far kept
  on any exception (``partial``); :func:`linear_plant`;
* :class:`FallbackPolicy` and :mod:`rhsc_core.fallback` -- the one fallback engine;
* :mod:`rhsc_core.validate` -- the one set of argument checks;
* :mod:`rhsc_core.terminal` -- checks of a user's terminal set;
* errors and warnings: :class:`ConfigurationError`, :class:`FallbackStreakError`,
  :class:`FallbackStreakWarning`, :class:`TerminalSetWarning`.

It is a package of its own because the two controller packages are peers: neither may import
the other, and the set library below them knows nothing of controllers.
"""

from .controller import Controller
from .errors import (
    ConfigurationError,
    FallbackStreakError,
    FallbackStreakWarning,
    TerminalSetWarning,
)
from .fallback import FallbackPolicy
from .result import ClosedLoopResult, StepResult
from .simulate import linear_plant, simulate
from .status import STATUSES
from .terminal import TerminalCheck

__all__ = [
    "ClosedLoopResult",
    "ConfigurationError",
    "Controller",
    "FallbackPolicy",
    "FallbackStreakError",
    "FallbackStreakWarning",
    "STATUSES",
    "StepResult",
    "TerminalCheck",
    "TerminalSetWarning",
    "linear_plant",
    "simulate",
]
