"""Parameter sweeps on any :mod:`concurrent.futures` executor: one machine or a dask cluster.

:func:`sweep` runs a picklable task ``fn(**point)`` for every point of a grid and returns a
:class:`SweepResult` in grid order.  The same call runs

* in-process, one point after the other (``executor=None``, the default);
* on the cores of this machine with joblib's loky process pool (``executor="loky"``, the
  ``sweep`` extra);
* on a dask.distributed cluster, local or remote (``executor=client`` for a
  ``distributed.Client``, or ``executor="dask"`` for the current client);
* on any other :class:`concurrent.futures.Executor` (a ``ProcessPoolExecutor``, an MPI pool).

What does not depend on the executor: the points and their order, the per-point random
streams (``seed=``: one :class:`numpy.random.SeedSequence` spawned into one child per point, in
grid order, so point ``i`` gets the same stream wherever and whenever it runs), and so the
results.  A point whose task raises is recorded (exception type, message and traceback text)
and the other points are kept.  Each worker runs with one BLAS thread (``blas_threads=1``:
``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``, ``MKL_NUM_THREADS`` set for the loky workers at
their start -- dask's nanny sets the same variables by default -- and, when ``threadpoolctl``
is installed, a limit around every task, also in-process), so that two workers on two cores
do not start four BLAS threads.

This module is generic: it knows nothing of controllers or applications (the worked examples
with ``rhsc_linear`` closed loops are in ``docs/sweeps.md`` and ``benchmarks/sweep.py``).
"""

from __future__ import annotations

import contextlib
import itertools
import os
import socket
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from ._validate import positive_int
from .errors import ArgumentTypeError, InvsetsError, ParameterError
from .progress import reporter

__all__ = ["sweep", "grid_points", "SweepResult", "PointResult", "TaskError", "SweepError",
           "loky_executor", "BLAS_ENV"]

#: Environment of a worker process with one BLAS/OpenMP thread.
BLAS_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


class SweepError(InvsetsError, RuntimeError):
    """Points of a sweep failed (raised by :meth:`SweepResult.raise_failures`)."""


@dataclass(frozen=True)
class TaskError:
    """Why one point failed: the exception as text (it may not unpickle where it is read).

    Attributes
    ----------
    type : str
        Qualified name of the exception class, e.g. ``"invsets.errors.AssumptionError"``.
    message : str
        ``str(exception)``.
    traceback : str
        The formatted traceback, from the worker where it was raised (or from this process
        when the executor itself failed, e.g. a task or result that does not pickle, or a worker
        that died).
    """

    type: str
    message: str
    traceback: str

    @classmethod
    def from_exception(cls, exc: BaseException) -> TaskError:
        t = type(exc)
        name = t.__qualname__ if t.__module__ in ("builtins", "__main__") else f"{t.__module__}.{t.__qualname__}"
        tb = "".join(traceback.format_exception(t, exc, exc.__traceback__))
        return cls(name, str(exc), tb)

    def __str__(self) -> str:
        return f"{self.type}: {self.message}"


@dataclass(frozen=True)
class PointResult:
    """The outcome of one grid point.

    Attributes
    ----------
    index : int
        Position in the grid (the order of :func:`grid_points`).
    params : Mapping[str, Any]
        The point's keyword arguments of the task (read-only).
    value : Any
        What the task returned; ``None`` when it failed.
    error : TaskError or None
        ``None`` when the task returned.
    seed : tuple or None
        ``(entropy, spawn_key)`` of the point's :class:`numpy.random.SeedSequence`
        (``SeedSequence(entropy, spawn_key=spawn_key)`` rebuilds its stream), ``None`` without
        ``seed=``.
    seconds : float
        Wall time of the task in the worker (``nan`` when the executor failed before it ran).
    worker : str
        ``"host:pid"`` of the process that ran it (``""`` if unknown).
    """

    index: int
    params: Mapping[str, Any]
    value: Any = None
    error: TaskError | None = None
    seed: tuple | None = None
    seconds: float = float("nan")
    worker: str = ""

    @property
    def ok(self) -> bool:
        """True when the task returned a value."""
        return self.error is None


class SweepResult(Sequence):
    """The points of a sweep in grid order (a sequence of :class:`PointResult`).

    ``result[i]`` is the ``i``-th point, ``len(result)`` their number.  ``ok`` says whether
    every point succeeded, ``failed`` lists those that did not, ``values`` holds the task values
    (``None`` at failed points); :meth:`records` and :meth:`table` export a table.
    """

    def __init__(self, points: Iterable[PointResult], names: Sequence[str], executor: str,
                 seconds: float):
        self._points = tuple(points)
        self.names = tuple(names)
        #: a short description of the executor that ran the sweep
        self.executor = executor
        #: wall time of the whole sweep in seconds (submission to the last result)
        self.seconds = float(seconds)

    def __getitem__(self, i):
        return self._points[i]

    def __len__(self) -> int:
        return len(self._points)

    def __repr__(self) -> str:
        return (f"SweepResult({len(self)} points, {len(self.failed)} failed, executor={self.executor!r}, "
                f"{self.seconds:.3g} s)")

    @property
    def ok(self) -> bool:
        """True when every point succeeded."""
        return all(p.ok for p in self._points)

    @property
    def failed(self) -> tuple[PointResult, ...]:
        """The points whose task raised (or that the executor could not run), in grid order."""
        return tuple(p for p in self._points if not p.ok)

    @property
    def succeeded(self) -> tuple[PointResult, ...]:
        """The points whose task returned, in grid order."""
        return tuple(p for p in self._points if p.ok)

    @property
    def values(self) -> list:
        """The task values in grid order, ``None`` at the failed points (see :attr:`failed`)."""
        return [p.value for p in self._points]

    @property
    def params(self) -> list[dict]:
        """The points' parameters in grid order."""
        return [dict(p.params) for p in self._points]

    def raise_failures(self) -> SweepResult:
        """Return ``self`` when every point succeeded, else raise :class:`SweepError` naming them.

        Raises
        ------
        SweepError
            With the number of failed points, the first one's parameters and its traceback.
        """
        bad = self.failed
        if bad:
            first = bad[0]
            raise SweepError(
                f"sweep: {len(bad)} of {len(self)} points failed; the first, #{first.index} "
                f"{dict(first.params)}, with {first.error}\n{first.error.traceback}"
            )
        return self

    def records(self, flatten: bool = True) -> list[dict]:
        """One dict per point: its parameters, then ``value`` (or, with ``flatten`` and a task
        that returns a mapping, its keys as columns), ``ok``, ``error`` (``"Type: message"`` or
        ``""``), ``seconds`` and ``worker``.  Feed it to ``pandas.DataFrame`` or ``csv.DictWriter``.
        """
        out = []
        for p in self._points:
            rec = {"index": p.index, **p.params}
            if flatten and isinstance(p.value, Mapping):
                rec.update(p.value)
            elif flatten and p.value is None and not p.ok:
                keys = next((q.value.keys() for q in self._points if isinstance(q.value, Mapping)), None)
                rec.update(dict.fromkeys(keys, None) if keys is not None else {"value": None})
            else:
                rec["value"] = p.value
            rec.update(ok=p.ok, error="" if p.ok else str(p.error), seconds=p.seconds, worker=p.worker)
            out.append(rec)
        return out

    def table(self, columns: Sequence[str] | None = None, floatfmt: str = ".4g") -> str:
        """The records as a Markdown table (``columns``: a subset and order; default: all but
        ``worker``)."""
        recs = self.records()
        if not recs:
            return ""
        if columns is None:
            columns = [k for k in recs[0] if k != "worker"]
            for r in recs[1:]:
                columns += [k for k in r if k not in columns and k != "worker"]

        def fmt(v):
            if isinstance(v, (float, np.floating)):
                return format(float(v), floatfmt)
            return "" if v is None else str(v).replace("|", "\\|").replace("\n", " ")

        lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
        lines += ["| " + " | ".join(fmt(r.get(c)) for c in columns) + " |" for r in recs]
        return "\n".join(lines)


# -- the grid -----------------------------------------------------------------------------------
def grid_points(grid) -> list[dict]:
    """The points of ``grid`` in sweep order.

    Parameters
    ----------
    grid : mapping of str to iterable, or iterable of mappings
        ``{"rho": [0.3, 0.6], "N": [5, 10]}``: the Cartesian product, the first name varying
        slowest (``itertools.product`` order: (0.3, 5), (0.3, 10), (0.6, 5), (0.6, 10)); or a
        list of keyword dicts, taken as they are.

    Returns
    -------
    list of dict

    Raises
    ------
    ArgumentTypeError
        A grid of another kind, a name that is not a string, values given as a string or a
        scalar instead of a list.
    """
    if isinstance(grid, Mapping):
        names = list(grid)
        values = []
        for k in names:
            if not isinstance(k, str):
                raise ArgumentTypeError(f"sweep: grid names must be strings (keyword arguments), got {k!r}")
            v = grid[k]
            if isinstance(v, (str, bytes)) or not isinstance(v, Iterable):
                raise ArgumentTypeError(
                    f"sweep: grid[{k!r}] must be a list of values, got {type(v).__name__} {v!r} "
                    f"(write [{v!r}] for a single value)")
            values.append(list(v))
        return [dict(zip(names, combo)) for combo in itertools.product(*values)]
    if isinstance(grid, (str, bytes)) or not isinstance(grid, Iterable):
        raise ArgumentTypeError(
            f"sweep: grid must be a dict of name -> values or a list of dicts, got {type(grid).__name__}")
    points = []
    for i, p in enumerate(grid):
        if not isinstance(p, Mapping) or not all(isinstance(k, str) for k in p):
            raise ArgumentTypeError(f"sweep: grid point {i} must be a dict of keyword arguments, got {p!r}")
        points.append(dict(p))
    return points


# -- what runs in the worker ------------------------------------------------------------------
def _blas_limit(n):
    """A context that limits the BLAS/OpenMP thread pools to ``n`` (threadpoolctl), or nothing."""
    if n is None:
        return contextlib.nullcontext()
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # the worker's environment (BLAS_ENV) has to do
        return contextlib.nullcontext()
    return threadpool_limits(limits=n)


def _run_chunk(fn, items, seed_arg, blas_threads):
    """Run ``fn`` on ``items = [(index, params, seedseq), ...]`` in a worker; never raises for a
    task's exception.  Returns ``[(index, ok, value_or_TaskError, seconds, worker), ...]``."""
    worker = f"{socket.gethostname()}:{os.getpid()}"
    out = []
    with _blas_limit(blas_threads):
        for index, params, ss in items:
            kw = dict(params)
            if ss is not None:
                kw[seed_arg] = np.random.default_rng(ss)
            t0 = time.perf_counter()
            try:
                value = fn(**kw)
            except Exception as exc:  # noqa: BLE001 - reported per point, the sweep goes on
                out.append((index, False, TaskError.from_exception(exc), time.perf_counter() - t0, worker))
            else:
                out.append((index, True, value, time.perf_counter() - t0, worker))
    return out


# -- executors -----------------------------------------------------------------------------------
def loky_executor(n_workers: int | None = None, *, timeout: float = 300.0):
    """joblib's reusable loky process pool with one BLAS thread per worker (:data:`BLAS_ENV`).

    Parameters
    ----------
    n_workers : int, optional
        Worker processes; default: the number of cores (``os.cpu_count()``).
    timeout : float
        Seconds an idle worker lives before loky shuts it down.

    Raises
    ------
    ImportError
        joblib is not installed (``pip install invsets[sweep]``).
    """
    try:
        from joblib.externals.loky import get_reusable_executor
    except ImportError as exc:
        raise ImportError("executor='loky' needs joblib: pip install 'invsets[sweep]' (or joblib)") from exc
    n = (os.cpu_count() or 1) if n_workers is None else positive_int(n_workers, "n_workers",
                                                                      func="loky_executor")
    return get_reusable_executor(max_workers=n, timeout=timeout, env=dict(BLAS_ENV))


def _is_dask_client(obj) -> bool:
    return type(obj).__name__ == "Client" and type(obj).__module__.startswith("distributed")


def _resolve_executor(executor, n_workers):
    """``(executor or None for in-process, description)``."""
    if executor is None or executor == "serial":
        return None, "serial"
    if executor == "loky":
        n = (os.cpu_count() or 1) if n_workers is None else n_workers
        return loky_executor(n), f"loky ({n} workers)"
    if executor == "dask":
        try:
            from distributed import get_client
        except ImportError as exc:
            raise ImportError("executor='dask' needs dask.distributed: pip install 'invsets[sweep]' "
                              "(or 'dask[distributed]')") from exc
        try:
            client = get_client()
        except ValueError as exc:
            raise ParameterError(
                "sweep: executor='dask' uses the current dask client, and there is none; start one "
                "(distributed.Client('tcp://scheduler:8786'), or Client(LocalCluster())) or pass it "
                "as executor=client") from exc
        executor = client
    if _is_dask_client(executor):
        return executor.get_executor(), f"dask ({executor.scheduler.address})"
    if isinstance(executor, str):
        raise ParameterError(f"sweep: executor must be None, 'serial', 'loky', 'dask', a dask Client or a "
                             f"concurrent.futures.Executor, got {executor!r}")
    if isinstance(executor, Executor) or callable(getattr(executor, "submit", None)):
        return executor, type(executor).__name__
    raise ArgumentTypeError(
        f"sweep: executor must be None, 'serial', 'loky', 'dask', a dask Client or a "
        f"concurrent.futures.Executor (anything with submit(fn, *args)), got {type(executor).__name__}")


def sweep(fn: Callable[..., Any], grid, *, executor=None, seed=None, seed_arg: str = "rng",
          chunksize: int = 1, n_workers: int | None = None, blas_threads: int | None = 1,
          progress=None, timeout: float | None = None) -> SweepResult:
    """Run ``fn(**point)`` for every point of ``grid`` on an executor; results in grid order.

    Parameters
    ----------
    fn : callable
        The task, called with a point's entries as keyword arguments (plus ``seed_arg`` with
        ``seed=``).  It and its return value must pickle for a process or cluster executor
        (loky and dask use cloudpickle, so lambdas and closures work there; a plain
        ``ProcessPoolExecutor`` needs a module-level function).  Arguments common to every
        point: ``functools.partial(fn, runs=20)``.
    grid : dict of name -> values, or list of dicts
        See :func:`grid_points`: the Cartesian product of the values (first name slowest) or the
        given points.
    executor : None, "serial", "loky", "dask", distributed.Client or concurrent.futures.Executor
        ``None``/``"serial"`` (default): in this process, one point after the other.
        ``"loky"``: :func:`loky_executor` (``n_workers`` processes).  ``"dask"``: the current
        ``distributed`` client; or pass a ``Client`` (its ``get_executor()`` is used) or any
        executor.  The executor is not shut down.
    seed : int, sequence of int or numpy.random.SeedSequence, optional
        With a seed, the task gets ``seed_arg=numpy.random.Generator`` built from child ``i``
        of ``SeedSequence(seed).spawn(len(points))`` for point ``i``: independent streams that do
        not depend on the executor, the chunking or the order of completion.  ``None``
        (default): no random stream is passed.
    seed_arg : str
        The keyword that receives the Generator (default ``"rng"``).
    chunksize : int
        Points per submitted task (an integer ``>= 1``): more than one saves the per-task
        overhead of a process pool or cluster (milliseconds) for short tasks.  When an executor
        fails a whole chunk (a result that does not pickle, a worker that died), every point of
        the chunk is reported failed.
    n_workers : int, optional
        Worker processes of ``executor="loky"`` (default: the number of cores).
    blas_threads : int or None
        BLAS/OpenMP threads per task, ``1`` by default (see the module docstring); ``None``
        leaves them alone.
    progress : None, bool or callable
        As in :mod:`invsets.progress`: ``True`` shows a line on stderr, a callable gets a
        :class:`~invsets.progress.ProgressInfo` per finished chunk (``iteration`` = points done,
        ``total`` = points, ``rows`` = failed points so far, ``pending`` = points not done).
    timeout : float, optional
        Wall-clock limit in seconds for the whole sweep on an executor (default: none).  When
        it runs out, the points not finished are cancelled where the executor allows it and
        reported failed with a ``TimeoutError``; the finished ones keep their values.  In
        process (``executor=None``) a task cannot be interrupted, so ``timeout`` is refused
        there.

    Returns
    -------
    SweepResult
        One :class:`PointResult` per point, in grid order.

    Raises
    ------
    ArgumentTypeError
        ``fn`` not callable, a grid of the wrong kind, an executor of the wrong kind.
    ParameterError
        ``chunksize`` or ``seed_arg`` invalid, a point that already holds ``seed_arg``,
        ``executor="dask"`` without a client.
    ImportError
        ``"loky"`` or ``"dask"`` without joblib / dask.distributed installed.

    Examples
    --------
    >>> from invsets.sweeps import sweep
    >>> def area(a, b):
    ...     return a * b
    >>> res = sweep(area, {"a": [1, 2], "b": [10, 20]})
    >>> res.values, res.ok
    ([10, 20, 20, 40], True)
    >>> def noisy(x, rng):
    ...     return x + rng.standard_normal()
    >>> sweep(noisy, {"x": [0.0, 1.0]}, seed=7).values == sweep(noisy, {"x": [0.0, 1.0]}, seed=7).values
    True
    >>> bad = sweep(lambda x: 1 / x, {"x": [1, 0, 2]})
    >>> bad.values, [str(p.error) for p in bad.failed]
    ([1.0, None, 0.5], ['ZeroDivisionError: division by zero'])
    """
    if not callable(fn):
        raise ArgumentTypeError(f"sweep: fn must be callable, got {type(fn).__name__}")
    points = grid_points(grid)
    if not isinstance(chunksize, (int, np.integer)) or isinstance(chunksize, bool) or chunksize < 1:
        raise ParameterError(f"sweep: chunksize must be an integer >= 1, got {chunksize!r}")
    if blas_threads is not None and (not isinstance(blas_threads, (int, np.integer)) or blas_threads < 1):
        raise ParameterError(f"sweep: blas_threads must be an integer >= 1 or None, got {blas_threads!r}")
    names = list(dict.fromkeys(k for p in points for k in p))
    if seed is not None:
        if not isinstance(seed_arg, str) or not seed_arg.isidentifier():
            raise ParameterError(f"sweep: seed_arg must be a keyword name, got {seed_arg!r}")
        if seed_arg in names:
            raise ParameterError(f"sweep: the grid already has a parameter {seed_arg!r}; choose another "
                                 "seed_arg= for the random stream")
        root = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
        seeds = root.spawn(len(points))
    else:
        seeds = [None] * len(points)
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(
            timeout, (int, float, np.integer, np.floating)) or not timeout > 0):
        raise ParameterError(f"sweep: timeout must be a number of seconds > 0, got {timeout!r}")
    ex, desc = _resolve_executor(executor, n_workers)
    if timeout is not None:
        if ex is None:
            raise ParameterError("sweep: timeout needs an executor (a task running in this process "
                                 "cannot be interrupted); use executor='loky' or a dask client")
    items = [(i, p, s) for i, (p, s) in enumerate(zip(points, seeds))]
    chunks = [items[j:j + chunksize] for j in range(0, len(items), chunksize)]
    slots: list = [None] * len(points)
    done = failed = 0
    t0 = time.perf_counter()
    with reporter(progress, "sweep", len(points), "failed") as prog:

        def record(rows):
            nonlocal done, failed
            for index, ok, val, secs, worker in rows:
                slots[index] = (ok, val, secs, worker)
                done += 1
                failed += not ok
            prog.step(done, failed, len(points) - done)

        if ex is None:
            for chunk in chunks:
                record(_run_chunk(fn, chunk, seed_arg, blas_threads))
        else:
            from concurrent.futures import as_completed

            futures = {}
            try:
                for chunk in chunks:
                    try:
                        fut = ex.submit(_run_chunk, fn, chunk, seed_arg, blas_threads)
                    except Exception as exc:  # noqa: BLE001 - e.g. a task that does not pickle (dask)
                        record(_executor_failure(chunk, exc))
                    else:
                        futures[fut] = chunk
                pending = dict(futures)
                try:
                    for fut in as_completed(futures, timeout=timeout):
                        try:
                            rows = fut.result()
                        except Exception as exc:  # noqa: BLE001 - pickling, a dead worker, a lost cluster
                            rows = _executor_failure(futures[fut], exc)
                        del pending[fut]
                        record(rows)
                except TimeoutError:
                    late = TimeoutError(f"sweep: not finished within timeout={timeout:g} s")
                    for fut, chunk in pending.items():
                        fut.cancel()
                        record(_executor_failure(chunk, late))
            except BaseException:
                for fut in futures:
                    fut.cancel()
                raise
        if prog.active:
            prog.finish("done")
    seconds = time.perf_counter() - t0
    results = []
    for (i, p, s), (ok, val, secs, worker) in zip(items, slots):
        sd = None if s is None else (s.entropy, tuple(s.spawn_key))
        results.append(PointResult(i, MappingProxyType(dict(p)), val if ok else None, None if ok else val,
                                   sd, float(secs), worker))
    return SweepResult(results, names, desc, seconds)


def _executor_failure(chunk, exc):
    err = TaskError.from_exception(exc)
    return [(index, False, err, float("nan"), "") for index, _, _ in chunk]
