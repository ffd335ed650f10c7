"""Progress of long set computations: the ``progress=`` option of the invariant-set iterations.

Every iterative set function of :mod:`invsets` (:func:`invsets.max_positive_invariant`,
:func:`invsets.n_step_controllable_set`, :func:`invsets.max_control_invariant`,
:func:`invsets.max_robust_positive_invariant`, :func:`invsets.min_robust_invariant_outer`, and
the sliding-domain functions that call them) takes ``progress=``:

``None`` or ``False`` (the default)
    silent;
``True``
    a progress line on standard error: a ``tqdm`` bar when tqdm is installed (the
    ``progress`` extra), else a plain text line rewritten in place;
a callable ``fn(info)``
    called once after every step with a :class:`ProgressInfo`, and once more at the end with
    ``info.done == True`` and the stopping reason.  Its return value is ignored; an exception it
    raises propagates (so ``KeyboardInterrupt``-style cancellation works).

:class:`ProgressBar` is the callable behind ``True``, with a label of your own
(``progress=ProgressBar("T (4.11)")``).  The style follows
:func:`rhsc_core.simulate`'s ``progress``: silent in library calls, shown by command lines.

>>> import numpy as np
>>> from invsets import Polytope, max_positive_invariant
>>> reports = []
>>> O = max_positive_invariant(np.array([[0.5, 1.0], [0.0, 0.5]]), Polytope.box([-1, -1], [1, 1]),
...                            progress=reports.append)
>>> [(r.iteration, r.rows, r.pending, r.done) for r in reports]
[(1, 6, 2, False), (2, 6, 0, False), (2, 6, 0, True)]
>>> reports[-1].reason
'finitely determined'
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

from .errors import ArgumentTypeError

__all__ = ["ProgressInfo", "ProgressBar"]


@dataclass(frozen=True)
class ProgressInfo:
    """One report of an iterative set computation (immutable).

    Attributes
    ----------
    task : str
        What is being computed: the function's name, e.g. ``"max_positive_invariant"``.
    iteration : int
        Steps completed so far (``1, 2, ...``; strictly increasing over the reports of one call,
        repeated unchanged in the final report).
    total : int or None
        The number of steps when it is known in advance (``N`` of the N-step set); ``None`` for
        the iterations that stop on a test (they stop long before their bound ``max_iter``).
    rows : int
        Inequalities of the current iterate (before the final irredundant form); what else it
        counts where there is no iterate is named by ``rows_name`` (the terms of the partial
        Minkowski sum of :func:`invsets.min_robust_invariant_outer`, the failed points of
        :func:`invsets.sweep.sweep`).
    pending : int or None
        Candidate rows still undecided (the pruned MPI iterations stop when none is left),
        ``None`` where the algorithm has no such count.
    elapsed : float
        Seconds since the call started (``time.perf_counter``).
    done : bool
        ``True`` in the final report only.
    reason : str or None
        The stopping reason in the final report (as in the function's info record:
        ``"finitely determined"``, ``"tolerance"``, ``"empty"``, ``"max_iter"``, ...).
    rows_name : str
        What ``rows`` counts: ``"rows"`` (default), ``"terms"``, ``"failed"``.
    """

    task: str
    iteration: int
    total: int | None
    rows: int
    pending: int | None
    elapsed: float
    done: bool = False
    reason: str | None = None
    rows_name: str = "rows"


def _have_tqdm() -> bool:
    try:
        import tqdm  # noqa: F401
    except ImportError:
        return False
    return True


class ProgressBar:
    """A progress display on a stream (standard error by default), usable as ``progress=``.

    Parameters
    ----------
    label : str, optional
        Shown in front of the bar; default: the task (the function's name).
    file : file-like, optional
        Where to write; default ``sys.stderr`` (looked up at each call, so pytest's capture
        and redirections work).
    use_tqdm : bool, optional
        ``None`` (default): a ``tqdm`` bar when tqdm is installed, else a plain text line;
        ``False``: always the text line.
    min_interval : float
        Seconds between two redraws of the text line (the final line is always written).

    One object may serve several calls in turn: the final report of a call closes the
    display, and the next report opens a new one.
    """

    def __init__(self, label: str | None = None, file=None, *, use_tqdm: bool | None = None,
                 min_interval: float = 0.1):
        self.label = label
        self.file = file
        self.use_tqdm = _have_tqdm() if use_tqdm is None else bool(use_tqdm)
        self.min_interval = float(min_interval)
        self._bar = None
        self._last = -float("inf")
        self._width = 0

    def _stream(self):
        return sys.stderr if self.file is None else self.file

    def _text(self, info: ProgressInfo) -> str:
        bound = "" if info.total is None else f"/{info.total}"
        pend = "" if info.pending is None else f", {info.pending} pending"
        tail = f" -- {info.reason}" if info.done and info.reason else ""
        done = (f"{info.iteration}{bound} points" if info.task == "sweep"
                else f"step {info.iteration}{bound}")
        return (f"{self.label or info.task}: {done}, {info.rows} {info.rows_name}{pend}, "
                f"{info.elapsed:.1f} s{tail}")

    def __call__(self, info: ProgressInfo) -> None:
        if self.use_tqdm:
            self._tqdm(info)
        else:
            now = time.perf_counter()
            if info.done or now - self._last >= self.min_interval:
                self._last = now
                f = self._stream()
                text = self._text(info)
                pad = " " * max(0, self._width - len(text))  # blank the rest of a longer previous line
                self._width = 0 if info.done else len(text)
                f.write("\r" + text + pad + ("\n" if info.done else ""))
                f.flush()
        if info.done:
            self._close()

    def _tqdm(self, info: ProgressInfo) -> None:
        from tqdm.auto import tqdm

        if self._bar is None:
            unit = " points" if info.task == "sweep" else " steps"
            self._bar = tqdm(total=info.total, desc=self.label or info.task, unit=unit, file=self._stream(),
                             leave=True, dynamic_ncols=True)
        post = f"{info.rows_name}={info.rows}" + ("" if info.pending is None else f", pending={info.pending}")
        if info.done and info.reason:
            post += f", {info.reason}"
        self._bar.set_postfix_str(post, refresh=False)
        self._bar.update(info.iteration - self._bar.n)

    def _close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        self._bar = None
        self._last = -float("inf")


class _Reporter:
    """Internal: turns ``progress=`` into calls of one callable for one function call."""

    __slots__ = ("fn", "task", "total", "t0", "last", "rows_name")
    active = True

    def __init__(self, fn, task, total, rows_name="rows"):
        self.fn, self.task, self.total, self.rows_name = fn, task, total, rows_name
        self.t0 = time.perf_counter()
        self.last = (0, 0, None)

    def step(self, iteration: int, rows: int, pending: int | None = None) -> None:
        self.last = (int(iteration), int(rows), None if pending is None else int(pending))
        self.fn(ProgressInfo(self.task, self.last[0], self.total, self.last[1], self.last[2],
                             time.perf_counter() - self.t0, rows_name=self.rows_name))

    def finish(self, reason: str, iteration: int | None = None, rows: int | None = None) -> None:
        it, r, pend = self.last
        self.fn(ProgressInfo(self.task, it if iteration is None else int(iteration), self.total,
                             r if rows is None else int(rows), pend, time.perf_counter() - self.t0,
                             True, reason, self.rows_name))

    def abort(self) -> None:
        """Close a bar left open by an exception inside the iteration."""
        if isinstance(self.fn, ProgressBar):
            self.fn._close()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            self.abort()
        return False


class _Silent:
    """Internal: the reporter of ``progress=None``: every method does nothing."""

    __slots__ = ()
    active = False

    def step(self, iteration, rows, pending=None):
        pass

    def finish(self, reason, iteration=None, rows=None):
        pass

    def abort(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        return False


_SILENT = _Silent()


def reporter(progress, task: str, total: int | None, rows_name: str = "rows"):
    """The reporter for ``progress=`` of the function ``task`` (internal; see the module docstring).

    It has ``step(iteration, rows, pending=None)``, ``finish(reason, iteration, rows)``,
    ``abort()`` and ``active`` (False for the silent one); as a context manager it aborts
    (closes an open bar) when the block raises.

    Raises
    ------
    ArgumentTypeError
        ``progress`` is neither ``None``, a bool nor a callable.
    """
    if progress is None or progress is False:
        return _SILENT
    if progress is True:
        return _Reporter(ProgressBar(), task, total, rows_name)
    if callable(progress):
        return _Reporter(progress, task, total, rows_name)
    raise ArgumentTypeError(
        f"{task}: progress must be None/False (silent), True (a bar on stderr) or a callable "
        f"fn(info: invsets.progress.ProgressInfo); got {type(progress).__name__}"
    )
