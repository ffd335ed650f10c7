"""LP counters: :func:`count_lps` and the tick every back end gives per solve."""

from __future__ import annotations

import contextlib

from ._result import BACKENDS


class _Counter:
    def __init__(self) -> None:
        self.total = 0
        # highspy: HiGHS via its own bindings
        self.by_backend = {b: 0 for b in (*BACKENDS, "highspy")}


_COUNTERS: list[_Counter] = []


@contextlib.contextmanager
def count_lps():
    """Context manager counting the LPs solved inside it.

    >>> from invsets.geometry.lp import count_lps, solve_lp
    >>> import numpy as np
    >>> with count_lps() as c:
    ...     r = solve_lp(np.array([1.0]), np.array([[-1.0]]), np.array([2.0]))
    >>> c.total, r.status, float(r.fun)
    (1, 'optimal', -2.0)
    """
    counter = _Counter()
    _COUNTERS.append(counter)
    try:
        yield counter
    finally:
        _COUNTERS.remove(counter)


def _tick(backend: str) -> None:
    for c in _COUNTERS:
        c.total += 1
        c.by_backend[backend] += 1
