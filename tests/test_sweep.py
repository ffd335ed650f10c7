"""invsets.sweeps.sweep: the same sweep serially, on loky and on a dask LocalCluster.

The task is the thesis' SISO example (section 4.4.1) with the sliding polynomial
``s = -ρ e_k + e_{k+1}`` for several ρ: 𝒮̄ (4.16) and a Monte-Carlo check of its invariance
under the equivalent dynamics (4.13) from random initial states.  References from outside the
code under test: the thesis' count (𝒮̄ has 6 inequalities at ρ = 0.6), the Schur condition
(ρ = 1.2 is refused by the design, so that point must fail with AssumptionError), numpy's
SeedSequence (point ``i`` gets child ``i`` of ``SeedSequence(seed).spawn(n)``), and the
serial run (the process and cluster runs must give bit-identical values).
"""

from __future__ import annotations

import os
import threading

import numpy as np
import pytest

from invsets.errors import ArgumentTypeError, ParameterError
from invsets.sweeps import SweepResult, grid_points, sweep

RHOS = [0.3, 0.6, 1.2, 0.9]  # 1.2: not a Schur polynomial -> AssumptionError in that point only
SEED = 20171


def sbar_point(rho, rng):
    """𝒮̄ of the SISO example for ρ, and the worst constraint value along 20 random closed loops."""
    from invsets import SlidingDesign
    from invsets.examples import siso
    from invsets.sliding.domains import reduced_invariant_sliding_domain

    ex = siso()
    design = SlidingDesign(ex.A, ex.B, ex.C, [[-rho, 1.0]])
    S = reduced_invariant_sliding_domain(design, ex.X, ex.U, warn=False)
    x = rng.uniform(-1, 1, size=(400, 2))
    x = x[S.contains(x)][:20]
    worst = -np.inf
    for _ in range(30):  # x+ = Abar_eq x stays in 𝒮̄ (up to the tolerance 1e-6 of its stop)
        x = x @ design.Abar_eq.T
        worst = max(worst, float(np.max(x @ S.A.T - S.b)))
    return {"facets": S.n_facets, "volume": S.volume(), "worst": worst, "x_first": x[0].tolist(),
            "blas_env": os.environ.get("OPENBLAS_NUM_THREADS")}


def _values(res):
    """Everything but the environment, which differs between in-process and worker runs."""
    return [None if v is None else {k: w for k, w in v.items() if k != "blas_env"} for v in res.values]


@pytest.fixture(scope="module")
def serial():
    return sweep(sbar_point, {"rho": RHOS}, seed=SEED)


@pytest.fixture(scope="module")
def loky():
    pytest.importorskip("joblib")
    from invsets.sweeps import loky_executor

    ex = loky_executor(2)
    yield ex
    ex.shutdown(wait=True)


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_serial_values_failure_and_seeds(serial):
    assert isinstance(serial, SweepResult) and len(serial) == 4 and serial.executor == "serial"
    assert [p.params["rho"] for p in serial] == RHOS  # grid order
    assert not serial.ok and [p.index for p in serial.failed] == [2]
    bad = serial[2]
    assert bad.value is None and bad.error.type == "invsets.errors.AssumptionError"
    assert "not a Schur polynomial" in bad.error.message
    assert "Traceback" in bad.error.traceback and "sbar_point" in bad.error.traceback
    good = {p.params["rho"]: p.value for p in serial.succeeded}
    assert good[0.6]["facets"] == 6  # thesis 4.4.1
    assert all(v["worst"] <= 1e-5 for v in good.values())  # invariant up to about tol
    # per-point streams: child i of SeedSequence(SEED).spawn(4), whatever ran before it
    children = np.random.SeedSequence(SEED).spawn(4)
    alone = sbar_point(0.9, np.random.default_rng(children[3]))
    assert alone == serial[3].value and serial[3].seed == (SEED, (3,))
    other = sbar_point(0.9, np.random.default_rng(children[0]))
    assert other["x_first"] != alone["x_first"]  # a different stream gives other samples


def test_chunking_and_order_do_not_change_values(serial):
    res = sweep(sbar_point, [{"rho": r} for r in RHOS], seed=SEED, chunksize=3)
    assert _values(res) == _values(serial)


def test_loky_two_workers_identical(serial, loky):
    res = sweep(sbar_point, {"rho": RHOS}, seed=SEED, executor=loky)
    assert _values(res) == _values(serial)
    assert [p.index for p in res.failed] == [2] and res.failed[0].error.type.endswith("AssumptionError")
    assert {p.value["blas_env"] for p in res.succeeded} == {"1"}  # one BLAS thread per worker
    assert all(p.worker.split(":")[1] != str(os.getpid()) for p in res)  # ran in other processes


def test_any_executor_and_a_task_that_does_not_pickle(serial, loky):
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(2) as pool:  # the generic path: anything with submit()
        res = sweep(sbar_point, {"rho": RHOS}, seed=SEED, executor=pool)
    assert res.executor == "ThreadPoolExecutor" and _values(res) == _values(serial)
    lock = threading.Lock()
    res = sweep(lambda x: (lock, x)[1], {"x": [1, 2]}, executor=loky)  # the closure holds a lock
    assert [p.ok for p in res] == [False, False] and res.failed[0].error.type.endswith("PicklingError")


def test_dask_without_a_client_is_a_clear_error():
    distributed = pytest.importorskip("distributed")
    try:
        distributed.get_client()
    except ValueError:
        pass
    else:  # pragma: no cover - another module left a default client behind
        pytest.skip("a dask client is already running in this process")
    with pytest.raises(ParameterError, match="there is none; start one"):
        sweep(_neg, {"x": [1]}, executor="dask")


def test_dask_local_cluster_identical(serial, dask_client):
    res = sweep(sbar_point, {"rho": RHOS}, seed=SEED, executor=dask_client)
    assert res.executor.startswith("dask (tcp://")
    assert _values(res) == _values(serial)
    assert [p.index for p in res.failed] == [2]
    assert {p.value["blas_env"] for p in res.succeeded} == {"1"}
    again = sweep(sbar_point, {"rho": RHOS}, seed=SEED, executor="dask", chunksize=2)  # current client
    assert _values(again) == _values(serial)


def _maybe_unpicklable(x):
    return threading.Lock() if x == 1 else x * 10


def test_a_result_that_does_not_pickle_fails_its_point_only(loky):
    # executor="loky" reuses the pool of the fixture (same size and settings)
    res = sweep(_maybe_unpicklable, {"x": [0, 1, 2]}, executor="loky", n_workers=2)
    assert res.executor == "loky (2 workers)" and res.values == [0, None, 20]
    (bad,) = res.failed
    assert bad.index == 1 and "lock" in (bad.error.type + bad.error.message).lower()


def _neg(x):
    return -x


def test_grid_forms_records_table_and_bad_input():
    assert grid_points({"a": [1, 2], "b": ["x", "y"]}) == [
        {"a": 1, "b": "x"}, {"a": 1, "b": "y"}, {"a": 2, "b": "x"}, {"a": 2, "b": "y"}]
    res = sweep(lambda a, b: {"prod": a * b} if a else 1 / a, {"a": [0, 2], "b": [3]})
    recs = res.records()
    assert recs[0]["ok"] is False and recs[0]["error"].startswith("ZeroDivisionError")
    assert recs[1] == {"index": 1, "a": 2, "b": 3, "prod": 6, "ok": True, "error": "",
                       "seconds": res[1].seconds, "worker": res[1].worker}
    table = res.table(["a", "b", "prod", "ok"])
    assert table.splitlines()[0] == "| a | b | prod | ok |" and "| 2 | 3 | 6 | True |" in table
    with pytest.raises(Exception, match="1 of 2 points failed"):
        res.raise_failures()
    assert sweep(_neg, []).values == [] and sweep(_neg, {"x": [-1]}).raise_failures().values == [1]
    with pytest.raises(ArgumentTypeError, match="list of values"):
        sweep(_neg, {"x": 3})
    with pytest.raises(ArgumentTypeError, match="dict of name"):
        sweep(_neg, 5)
    with pytest.raises(ArgumentTypeError, match="executor must be"):
        sweep(_neg, {"x": [1]}, executor=object())
    with pytest.raises(ParameterError, match="executor must be"):
        sweep(_neg, {"x": [1]}, executor="spark")
    with pytest.raises(ParameterError, match="already has a parameter 'rng'"):
        sweep(lambda rng: rng, {"rng": [1]}, seed=1)
    with pytest.raises(ParameterError, match="chunksize"):
        sweep(_neg, {"x": [1]}, chunksize=0)


def test_progress_reports_points():
    recs = []
    res = sweep(_neg, {"x": [-1, -2, -3]}, progress=recs.append)
    assert res.values == [1, 2, 3]
    assert [r.iteration for r in recs] == [1, 2, 3, 3] and recs[-1].done and recs[-1].total == 3
    assert recs[-1].rows_name == "failed" and recs[-1].rows == 0 and recs[-1].pending == 0


def test_missing_extras_name_the_install(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "joblib.externals.loky", None)  # import fails as if absent
    with pytest.raises(ImportError, match=r"invsets\[sweep\]"):
        sweep(_neg, {"x": [1]}, executor="loky")
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(ImportError, match=r"dask\[distributed\]"):
        sweep(_neg, {"x": [1]}, executor="dask")


def _sleep_for(t):
    import time

    time.sleep(t)
    return t


def test_timeout_fails_the_late_points_and_keeps_the_others():
    """A task that hangs must not hang the sweep: with timeout= the unfinished points fail with
    a TimeoutError and the finished ones keep their values; in process the limit is refused."""
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(2) as pool:
        res = sweep(_sleep_for, {"t": [0.0, 3.0, 0.01]}, executor=pool, timeout=1.0)
        assert [p.ok for p in res] == [True, False, True]
        assert res.values == [0.0, None, 0.01] and res.failed[0].error.type == "TimeoutError"
        assert res.seconds < 2.9  # returned at the limit, not after the slow task
    with pytest.raises(ParameterError, match="needs an executor"):
        sweep(_sleep_for, {"t": [0.0]}, timeout=1.0)
    with pytest.raises(ParameterError, match="timeout"):
        sweep(_sleep_for, {"t": [0.0]}, executor="loky", timeout=0)
