"""Benchmark: redundancy removal and projection, toolkit vs naive baselines, in one run.

Run from the repository root::

    .venv/bin/python benchmarks/geometry.py

and the Markdown table is written to ``benchmarks/results/geometry.md``
(``--out`` to change it).  Everything is seeded; the seeds are printed.

Part 1 -- redundancy removal
    toolkit:  ``Polytope(A, b).minimal()`` on a fresh object per repetition
              (i.e. :func:`invsets.geometry.redundancy.minimal_hrep` with
              ``DEFAULT_TOL``);
    baseline: :func:`invsets.geometry.redundancy.naive_redundant_rows` with
              ``backend="highs"`` -- one scipy HiGHS LP per row on the whole
              current system.
    Families (unit normals drawn uniformly on the sphere):

    * ``facet``: ``m`` rows tangent to the unit sphere (``b = 1``, every one a
      facet) plus ``m/4`` rows with ``b`` uniform in ``[1.2, 2.2]``, shuffled;
    * ``random-offset``: ``m`` rows with ``b`` uniform in ``[1, 2]``.

    The two methods must keep exactly the same rows; the script raises
    ``SystemExit`` otherwise.

Part 2 -- projection onto two coordinates
    toolkit:  ``Polytope(A, b).project([0, 1], method).n_facets`` for
              ``method`` in ``"fourier"``, ``"vertex"``, ``"auto"`` (fresh
              object per repetition, so nothing is cached);
    baseline: the vertex route with scipy's qhull only -- a Chebyshev centre
              by one HiGHS LP, ``scipy.spatial.HalfspaceIntersection`` for the
              vertices, projection of the vertices, ``ConvexHull`` in 2-D.
    Sets: bounded ``random-offset`` polytopes in ``R^n``, ``n = 3..6``.  Facet
    counts of all methods must agree (``SystemExit`` otherwise).
"""

from __future__ import annotations

import sys
from pathlib import Path

# this folder holds benchmarks/invsets.py, which would shadow the package: drop it from sys.path
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
import importlib.util  # noqa: E402

# machine facts shared by the benchmark scripts, loaded by path (this folder is off sys.path)
_spec = importlib.util.spec_from_file_location("_bench_common", _HERE / "_common.py")
_common = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_common)

import argparse
import datetime
import os
import statistics
import sys
import time
from pathlib import Path

import daqp
import numpy as np

import invsets
from invsets import DEFAULT_TOL, Polytope
from invsets.geometry.lp import count_lps
from invsets.geometry.redundancy import naive_redundant_rows

ROOT = Path(__file__).resolve().parent.parent

DIMS = (2, 3, 4, 5, 6)
# m per family: the facet family has 1.25 m rows, so m = 320 and 1600 give the 400- and 2000-row
# rows of issue 14; the random-offset family has m rows
FACETS = {"facet": (20, 50, 100, 200, 320, 400, 1600), "random-offset": (20, 50, 100, 200, 400, 2000)}
TOOLKIT_REPS = 5
BASELINE_REPS = 3
# not run: 1600 random tangent lines in the plane leave several lines whose depth lies in the
# tolerance band (1e-9 .. 2e-9) on the seeds tried (five redraws at 103600 + 7 k, then a sixth
# seed with a band difference the other way; see _band_rows), so the rows cannot be compared
SKIP = {("facet", 2, 1600)}
BASELINE_REPS_LARGE = 1  # rows >= 200: one naive run takes 2-60 s on a loaded machine

PROJ_DIMS = (3, 4, 5, 6)
PROJ_ROWS = (20, 50, 100)
PROJ_REPS = 5
# stop repeating a slow projection once this many seconds were spent on it (at least one run)
PROJ_BUDGET_S = 3.0
# Fourier-Motzkin cases not run at all (measured separately at commit acf4ca2, see the note
# written with the table): n=6, m=50 takes ~2 minutes and ~16 GB per run; n=6, m=100 aborts
# with a MemoryError inside minimal_hrep.
FOURIER_SKIP = {(6, 50), (6, 100)}


# -- polytope families ---------------------------------------------------------------------
def _unit_rows(rng, k, n):
    X = rng.standard_normal((k, n))
    return X / np.linalg.norm(X, axis=1)[:, None]


def facet_family(m, n, seed):
    rng = np.random.default_rng(seed)
    k = m // 4
    A = np.vstack([_unit_rows(rng, m, n), _unit_rows(rng, k, n)])
    b = np.concatenate([np.ones(m), rng.uniform(1.2, 2.2, k)])
    p = rng.permutation(m + k)
    return A[p], b[p]


def random_offset_family(m, n, seed):
    rng = np.random.default_rng(seed)
    return _unit_rows(rng, m, n), rng.uniform(1.0, 2.0, m)


FAMILIES = {"facet": (facet_family, 1), "random-offset": (random_offset_family, 2)}


def seed_of(family_id, n, m):
    return 100_000 * family_id + 1000 * n + m


# -- timing helpers ------------------------------------------------------------------------
def timed(fn, reps, budget=None):
    """Run ``fn`` ``reps`` times (stopping early once ``budget`` seconds were used);
    return (median seconds, runs, last result, LPs of the last run, HiGHS LPs of the last run)."""
    times, spent = [], 0.0
    for _ in range(reps):
        with count_lps() as c:
            t0 = time.perf_counter()
            out = fn()
            dt = time.perf_counter() - t0
        times.append(dt)
        spent += dt
        if budget is not None and spent > budget:
            break
    return statistics.median(times), len(times), out, c.total, c.by_backend["highs"]


BUMPED: list = []  # (family, n, m, seed) of the seeds skipped by _band_rows


def _band_rows(A, b, keep_naive):
    """Rows whose verdict the tolerance policy leaves to the route: rows the other rows imply
    only to within the tolerance band (``max a_j x`` over the naive baseline's rows without ``j``
    between ``b_j - atol`` and ``b_j + tol.bound(b_j)``).  The toolkit keeps DAQP's verdict there;
    the naive baseline's depends on the order of its LPs."""
    from invsets.geometry.lp import max_linear

    nr = np.linalg.norm(A, axis=1)
    Au, bu = A / nr[:, None], b / nr
    out = []
    for j in range(A.shape[0]):
        rest = keep_naive[keep_naive != j]
        v = max_linear(Au[j], Au[rest], bu[rest])[0]
        if bu[j] - DEFAULT_TOL.atol < v <= bu[j] + DEFAULT_TOL.bound(bu[j]):
            out.append(j)
    return out


def timed_pair(fn, ref, reps, middle=None):
    """``fn`` and ``ref`` run alternately ``reps`` times each; returns ``timed``'s tuple for ``fn``
    followed by the median seconds and the last result of ``ref``.  ``middle``: a callable run
    once after the first half of the repetitions (the naive baseline), so that ``fn``'s times
    come from before and after it, as the load of the machine was around it; its result is
    appended to the tuple."""
    times, rtimes, mid = [], [], None
    for k in range(reps):
        if middle is not None and k == (reps + 1) // 2:
            mid = middle()
        with count_lps() as c:
            t0 = time.perf_counter()
            out = fn()
            times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        rout = ref()
        rtimes.append(time.perf_counter() - t0)
    res = (statistics.median(times), reps, out, c.total, c.by_backend["highs"],
           statistics.median(rtimes), rout)
    return res if middle is None else res + (mid,)


def _match_rows(A, b, Ak, bk):
    """Indices of the rows of (A, b) (unit normals) equal to the rows of (Ak, bk)."""
    from scipy.spatial import cKDTree

    d, idx = cKDTree(np.hstack([A, b[:, None]])).query(np.hstack([Ak, bk[:, None]]))
    if np.any(d > 1e-9):
        raise SystemExit("FAIL: a row returned by minimal() is not a row of the input")
    return np.sort(idx)


# -- part 1 --------------------------------------------------------------------------------
def bench_redundancy():
    rows = []
    for fam, (make, fid) in FAMILIES.items():
        for n in DIMS:
            for m in FACETS[fam]:
                if (fam, n, m) in SKIP:
                    continue
                seed = seed_of(fid, n, m)
                A, b = make(m, n, seed)
                while True:
                    # toolkit and daqp.minrep alternate, repetition by repetition, so that both
                    # see the same load (their ratio is the bar of issue 14); the naive baseline
                    # runs between the toolkit's first and last repetitions (a slow stretch of the
                    # machine during one block of runs shows in both)
                    Ac, bc = np.ascontiguousarray(A), np.ascontiguousarray(b)
                    t_tk, r_tk, P, lp_tk, hi_tk, t_dq, red_mask, naive = timed_pair(
                        lambda: Polytope(A, b).minimal(), lambda: daqp.minrep(Ac, bc), TOOLKIT_REPS,
                        middle=lambda: timed(
                            lambda: naive_redundant_rows(A, b, DEFAULT_TOL, backend="highs"),
                            BASELINE_REPS if A.shape[0] < 200 else BASELINE_REPS_LARGE))
                    t_bl, r_bl, keep, lp_bl, _ = naive
                    diff = set(_match_rows(A, b, P.A, P.b).tolist()) ^ set(keep.tolist())
                    if not diff or not diff <= set(_band_rows(A, b, keep)):
                        break  # same rows, or a difference outside the band: checked below
                    # every differing row's verdict lies in the tolerance band, where the policy
                    # leaves it to the route (see invsets/geometry/minrep.py): the rows cannot be
                    # compared, and the next seed is drawn (and reported)
                    BUMPED.append((fam, n, m, seed))
                    seed += 7
                    A, b = make(m, n, seed)
                if P.is_empty or P.Ae.shape[0]:
                    raise SystemExit(f"FAIL: {fam} n={n} m={m}: expected a full-dimensional set")
                tk_rows = _match_rows(A, b, P.A, P.b)
                if tk_rows.size != keep.size:
                    raise SystemExit(
                        f"FAIL: {fam} n={n} m={m} seed={seed}: minimal() keeps {tk_rows.size} rows, "
                        f"the naive baseline {keep.size}"
                    )
                if not np.array_equal(tk_rows, keep):
                    raise SystemExit(
                        f"FAIL: {fam} n={n} m={m} seed={seed}: same count {keep.size} but different rows "
                        f"(toolkit only {sorted(set(tk_rows) - set(keep))}, baseline only "
                        f"{sorted(set(keep) - set(tk_rows))})"
                    )
                # DAQP's own redundancy removal (C, one call): its rows are compared with the
                # toolkit's, not required to agree
                dq_rows = np.flatnonzero(np.asarray(red_mask) == 0)
                row = dict(family=fam, n=n, m=m, seed=seed, m_rows=A.shape[0], irr=keep.size,
                           t_tk=t_tk, r_tk=r_tk, t_bl=t_bl, r_bl=r_bl, ratio=t_bl / t_tk,
                           lp_tk=lp_tk, hi_tk=hi_tk, lp_bl=lp_bl, t_dq=t_dq,
                           dq_same=bool(np.array_equal(dq_rows, keep)))
                rows.append(row)
                print(f"redundancy {fam:13s} n={n} m={m:3d} seed={seed:6d} rows={A.shape[0]:3d} "
                      f"irr={keep.size:3d} toolkit={t_tk * 1e3:8.2f} ms ({lp_tk:4d} LPs) "
                      f"naive={t_bl * 1e3:8.1f} ms ({lp_bl:3d} LPs) ratio={t_bl / t_tk:6.1f}",
                      flush=True)
    return rows


BREAKDOWN: list = []
BREAKDOWN_REPS = 300
BREAKDOWN_CASES = (("facet", 2, 20), ("facet", 6, 20), ("random-offset", 4, 20), ("facet", 4, 50),
                   ("random-offset", 6, 50), ("facet", 6, 100), ("random-offset", 6, 100))


def _best_us(fn, reps):
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best * 1e6


def bench_breakdown(reps=BREAKDOWN_REPS):
    """The steps of ``minimal()`` timed one by one on small systems (see the report)."""
    from invsets.geometry import minrep as M
    from invsets.geometry.chebyshev import chebyshev_ball
    from invsets.geometry.redundancy import MinimalHRep

    for fam, n, m in BREAKDOWN_CASES:
        make, fid = FAMILIES[fam]
        A, b = make(m, n, seed_of(fid, n, m))
        st = {}
        st["`Polytope(A, b)` (validation, copies)"] = _best_us(lambda: Polytope(A, b), reps)

        def pre():
            norms = np.sqrt((A * A).sum(axis=1))
            Ar, br = A / norms[:, None], b / norms
            key = np.round(Ar, 10)
            order = np.lexsort(np.vstack([br, key.T[::-1]]))
            key = key[order]
            first = np.ones(order.size, dtype=bool)
            first[1:] = np.any(key[1:] != key[:-1], axis=1)
            return Ar[order], br[order]

        st["unit rows, duplicate merge"] = _best_us(pre, reps)
        Ar, br = pre()
        st["Chebyshev ball (one DAQP LP, certified)"] = _best_us(lambda: chebyshev_ball(Ar, br), reps)
        y0, rad = chebyshev_ball(Ar, br)
        st["daqp.minrep"] = _best_us(lambda: daqp.minrep(Ar, br), reps)
        kept = np.asarray(daqp.minrep(Ar, br)) == 0
        K, R = kept.nonzero()[0], (~kept).nonzero()[0]
        AK, bK = Ar[K], br[K]
        sK = (br - Ar @ y0)[K]
        tK = np.full(K.size, DEFAULT_TOL.atol)
        st["witness rays from the centre"] = _best_us(lambda: M._kept_witnessed(AK, sK, tK, blocks=True), reps)
        wit, hb, tb = M._kept_witnessed(AK, sK, tK, blocks=True)
        todo = (~wit).nonzero()[0]
        walk = todo.size > 0 and M._walk_pays(todo.size, K.size)
        st["walked rays"] = (_best_us(lambda: M._walked_witnesses(AK, bK, y0, tK, todo, hb[todo], tb[todo]), reps)
                             if walk else 0.0)
        if walk:
            wit = wit | M._walked_witnesses(AK, bK, y0, tK, todo, hb[todo], tb[todo])
        left = (~wit).nonzero()[0]

        def kept_lps():
            X, _, ok = M._row_lps(AK, bK, AK[left], own=left)
            jo = left[ok]
            M._witness_ok(AK, bK, jo, X[ok], tK[jo])

        st["LPs of the kept rows left, witness check"] = _best_us(kept_lps, reps) if left.size else 0.0
        bR = br[R] + DEFAULT_TOL.bound(br[R])
        st["LPs of the removed rows, Farkas check"] = (_best_us(lambda: M._removed_by_lps(AK, bK, Ar[R], bR), reps)
                                                       if R.size else 0.0)
        def result():
            can = MinimalHRep(AK, bK, np.zeros((0, n)), np.zeros(0), False, y0, rad)
            return Polytope._from_h(can.A, can.b, can.Ae, can.be, minimal=True)

        st["result (`MinimalHRep`, `Polytope`)"] = _best_us(result, reps)
        whole = _best_us(lambda: Polytope(A, b).minimal(), reps)
        label = f"{fam} n={n}, {A.shape[0]} rows ({K.size} kept, {left.size} kept-row LPs, {R.size} removed)"
        BREAKDOWN.append(dict(label=label, steps=st, whole=whole))
        print(f"breakdown {label}: whole {whole:.0f} us, minrep {st['daqp.minrep']:.0f} us", flush=True)


# -- part 2 --------------------------------------------------------------------------------
def qhull_projection(A, b, dims):
    """Baseline: vertices by scipy's qhull, projected, 2-D hull.  Returns the facet count."""
    from scipy.optimize import linprog
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    m, n = A.shape
    c = np.zeros(n + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=np.hstack([A, np.linalg.norm(A, axis=1)[:, None]]), b_ub=b,
                  bounds=[(None, None)] * n + [(0, None)], method="highs")
    hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), res.x[:n])
    hull = ConvexHull(hs.intersections[:, dims])
    return len(hull.vertices)  # a polygon has as many edges as vertices


def _bounded_case(m, n, seed):
    """A bounded random-offset polytope; bumps the seed until the set is bounded."""
    while True:
        A, b = random_offset_family(m, n, seed)
        if Polytope(A, b).is_bounded:
            return A, b, seed
        seed += 1


def bench_projection():
    rows = []
    dims = [0, 1]
    for n in PROJ_DIMS:
        for m in PROJ_ROWS:
            A, b, seed = _bounded_case(m, n, seed_of(3, n, m))
            row = dict(n=n, m=m, seed=seed)
            counts = {}
            results = {}
            for method in ("fourier", "vertex", "auto"):
                resolved = method
                if method == "auto":
                    # the rule of invsets.geometry.projection.project: bounded sets use the vertex route
                    resolved = "vertex"
                if resolved == "fourier" and (n, m) in FOURIER_SKIP:
                    row[method] = None
                    continue
                t, runs, Q, lps, _ = timed(lambda: _proj(A, b, dims, method), PROJ_REPS, PROJ_BUDGET_S)
                row[method] = dict(t=t, runs=runs, lps=lps, facets=Q.n_facets, resolved=resolved)
                counts[method] = Q.n_facets
                results[method] = Q
            t_q, runs_q, k_q, _, _ = timed(lambda: qhull_projection(A, b, dims), PROJ_REPS, PROJ_BUDGET_S)
            row["qhull"] = dict(t=t_q, runs=runs_q, facets=k_q)
            counts["qhull"] = k_q
            if len(set(counts.values())) != 1:
                raise SystemExit(f"FAIL: projection n={n} m={m} seed={seed}: facet counts differ {counts}")
            names = list(results)
            for other in names[1:]:
                if not results[names[0]].equals(results[other], tol=1e-7):
                    raise SystemExit(f"FAIL: projection n={n} m={m} seed={seed}: "
                                     f"{names[0]} and {other} give different sets")
            row["facets"] = k_q
            rows.append(row)
            parts = []
            for method in ("fourier", "vertex", "auto"):
                r = row[method]
                parts.append(f"{method}=" + ("skipped" if r is None else f"{r['t'] * 1e3:.1f} ms/{r['lps']} LPs"))
            print(f"projection n={n} m={m:3d} seed={seed:6d} facets={k_q:3d} " + " ".join(parts)
                  + f" qhull={t_q * 1e3:.1f} ms", flush=True)
    return rows


def _proj(A, b, dims, method):
    Q = Polytope(A, b).project(dims, method=method)
    Q.n_facets  # force the irredundant H-representation of the result
    return Q


# -- report --------------------------------------------------------------------------------
def _ratio(x):
    return f"{x:.1f}x" if x >= 1 else f"{x:.2g}x"


def _ms(t):
    return f"{t * 1e3:.2f}" if t < 0.1 else f"{t * 1e3:.1f}" if t < 10 else f"{t * 1e3:.0f}"


def write_report(path, red, proj, info, total_s):
    L = []
    w = L.append
    w("# Geometry benchmarks: toolkit vs naive baselines")
    w("")
    w(f"- date: {info['date']}")
    w(f"- machine: {info['nproc']} CPUs (`nproc`), CPU model `{info['cpu']}`, {info['platform']}")
    w(f"- versions: Python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}, "
      f"pycddlib {info['pycddlib']}")
    w(f"- code measured: {info['code']}")
    w("- reproduce: `.venv/bin/python benchmarks/geometry.py` (from the repository root)")
    w(f"- total runtime of this run: {total_s:.0f} s; load average (1 min) {info['load_start']:.2f} "
      f"at the start and {os.getloadavg()[0]:.2f} at the end (other jobs share the machine when it "
      "exceeds ~0.5)")
    w("")
    w("Timings are medians of several repetitions on a noisy 2-core virtual machine; treat "
      "differences below ~20 % as noise.  Times in milliseconds.  Every random polytope is drawn "
      "from the seed printed in its row (`numpy.random.default_rng(seed)`, see "
      "`benchmarks/geometry.py`).")
    w("")
    w("## 1. Redundancy removal: `Polytope.minimal()` vs one HiGHS LP per row")
    w("")
    w("- toolkit: `Polytope(A, b).minimal()` on a fresh object per repetition "
      f"(`minimal_hrep` with `DEFAULT_TOL`), {TOOLKIT_REPS} repetitions, {(TOOLKIT_REPS + 1) // 2} before the baseline's runs and the rest after them;")
    w("- baseline: `naive_redundant_rows(A, b, DEFAULT_TOL, backend=\"highs\")`: one scipy HiGHS LP "
      f"per row on the whole current system, {BASELINE_REPS} repetitions ({BASELINE_REPS_LARGE} from 200 rows on);")
    w("- `daqp.minrep` (DAQP's redundancy removal in C, one call on the same rows, 5 repetitions, alternating with the toolkit's so that both see the same load): the speed bar of issue 14 (`minimal()` within 2x of it); `minrep same rows` says whether it keeps exactly the rows of the baseline (not required);")
    w("- both must keep exactly the same rows (checked row by row, the script aborts otherwise): "
      "the `irredundant` column is the common count;")
    w("- LPs: LPs solved in one run, counted with `invsets.geometry.lp.count_lps` (toolkit: total, "
      "in brackets the ones answered by the HiGHS fallback).  The toolkit "
      "classifies the rows with `daqp.minrep` and certifies the result (`invsets.geometry.minrep`): "
      "witness rays for kept rows (from the Chebyshev centre, then walked along the rows that "
      "block them), Farkas certificates for removed rows (DAQP's multipliers, one LP per row "
      "with bases passed on to nearby rows, or a batched dual simplex method from a box when a "
      "cost model says it is cheaper); the counted LPs are the Chebyshev centre, the box LPs, "
      "and one per row that the rays or the batch leave open.")
    w("")
    w("Families (unit normals uniform on the sphere): **facet**: `m` rows tangent to the unit sphere "
      "(`b = 1`, each a facet) plus `m/4` rows with `b` uniform in `[1.2, 2.2]` (redundant unless "
      "the tangent rows leave the set wide open), shuffled, so `rows = 1.25 m`; "
      "**random-offset**: `m` rows with `b` uniform in `[1, 2]` (many redundant).")
    for fam in FAMILIES:
        w("")
        w(f"### Family `{fam}`")
        w("")
        w("| n | m | seed | rows | irredundant | toolkit ms | naive ms | ratio naive/toolkit "
          "| toolkit LPs (HiGHS) | naive LPs | daqp.minrep ms | toolkit/minrep | minrep same rows |")
        w("|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|:-:|")
        for r in red:
            if r["family"] != fam:
                continue
            w(f"| {r['n']} | {r['m']} | {r['seed']} | {r['m_rows']} | {r['irr']} | {_ms(r['t_tk'])} | "
              f"{_ms(r['t_bl'])} | {r['ratio']:.1f} | {r['lp_tk']} ({r['hi_tk']}) | {r['lp_bl']} | "
              f"{_ms(r['t_dq'])} | {r['t_tk'] / r['t_dq']:.1f} | {'yes' if r['dq_same'] else 'no'} |")
    w("")
    if SKIP:
        w("Not run: " + ", ".join(f"{f} n={n} m={m}" for f, n, m in sorted(SKIP)) + " (1600 random "
          "tangent lines in the plane: every seed tried left lines whose depth lies in the "
          "tolerance band, 1e-9 .. 2e-9, where the verdict is the route's; see `SKIP` in the script).")
        w("")
    if BUMPED:
        w("Seeds skipped because a row's verdict fell in the tolerance band, where the policy "
          "leaves it to the route (a kept row implied to within the tolerance, or a removed row "
          "reaching within atol of the set: the toolkit keeps DAQP's verdict, the naive baseline's "
          "depends on the order of its LPs; the next seed, +7, is used): "
          + ", ".join(f"{f} n={n} m={m} seed {sd}" for f, n, m, sd in BUMPED) + ".")
        w("")
    if BREAKDOWN:
        w("### Where the time of `minimal()` goes (small systems)")
        w("")
        w("Each step of `Polytope(A, b).minimal()` timed alone on the same system (microseconds, "
          f"minimum of {BREAKDOWN_REPS} runs, so that the load of the machine matters less than in "
          "the medians above; the steps follow the decisions of `invsets.geometry.minrep`: rays "
          "walked only where its cost model says so, one DAQP LP per row left).  `daqp.minrep` is "
          "one C call for all rows; each DAQP LP called from Python costs about as much as that "
          "whole call at 25 rows, and each numpy call a few microseconds.")
        w("")
        names = list(BREAKDOWN[0]["steps"])
        w("| step | " + " | ".join(f"{r['label']}" for r in BREAKDOWN) + " |")
        w("|:--|" + "--:|" * len(BREAKDOWN))
        for k in names:
            w(f"| {k} | " + " | ".join(f"{r['steps'][k]:.0f}" for r in BREAKDOWN) + " |")
        w("| sum of the steps | " + " | ".join(f"{sum(r['steps'].values()):.0f}" for r in BREAKDOWN) + " |")
        w("| rest (the calls between the steps: flatness test, thresholds, index sets, result checks) | "
          + " | ".join(f"{max(r['whole'] - sum(r['steps'].values()), 0.0):.0f}" for r in BREAKDOWN) + " |")
        w("| `Polytope(A, b).minimal()`, whole | " + " | ".join(f"{r['whole']:.0f}" for r in BREAKDOWN) + " |")
        w("| whole / `daqp.minrep` | " + " | ".join(f"{r['whole'] / r['steps']['daqp.minrep']:.1f}x" for r in BREAKDOWN) + " |")
        w("")
    w("### Summary against issue 14")
    w("")
    w("Bars: `minimal()` within 2x of `daqp.minrep` on every row, and at least 100x faster than "
      "the one-LP-per-row baseline on the 400- and 2000-row rows.")
    w("")
    for fam in FAMILIES:
        rr = [r for r in red if r["family"] == fam]
        q = [r["t_tk"] / r["t_dq"] for r in rr]
        within = [r for r in rr if r["t_tk"] / r["t_dq"] <= 2.0]
        big = [r for r in rr if r["m_rows"] in (400, 2000)]
        w(f"- `{fam}`: toolkit/minrep min {min(q):.2f}x, median {statistics.median(q):.2f}x, "
          f"max {max(q):.2f}x; within 2x on {len(within)} of {len(rr)} rows"
          + (f" (rows >= {min(r['m_rows'] for r in within)} rows: "
             f"{sum(1 for r in rr if r['m_rows'] >= min(x['m_rows'] for x in within) and r in within)}"
             f" of {sum(1 for r in rr if r['m_rows'] >= min(x['m_rows'] for x in within))})" if within else "")
          + "; naive/toolkit on the 400/2000-row rows: "
          + ", ".join(f"n={r['n']} {r['m_rows']} rows {r['ratio']:.0f}x" for r in big) + ".")
    w("")
    if proj is None:
        # --redundancy-only: part 2 is carried over from the previous table, marked as such
        prev = path.read_text(encoding="utf-8") if path.exists() else ""
        k = prev.find("## 2. Projection")
        old = prev[k:].split("\n") if k >= 0 else ["## 2. Projection", "", "(not run)"]
        w(old[0])
        w("")
        w("*Not rerun with this table (`--redundancy-only`): the section below is carried over "
          "unchanged from the previous run, whose header it belonged to.*")
        L.extend(old[1:])
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("\n".join(L), encoding="utf-8")
        return
    w("## 2. Projection onto `[x0, x1]`: `project()` vs scipy qhull vertex route")
    w("")
    w("- toolkit: `Polytope(A, b).project([0, 1], method).n_facets` on a fresh object per "
      f"repetition (up to {PROJ_REPS} repetitions, fewer once a case has used {PROJ_BUDGET_S:.0f} s); "
      "`auto` resolves to `fourier` where one variable is eliminated (n = 3 here) and to `vertex` "
      "otherwise (its extra LPs decide boundedness through the minimal form); the toolkit's vertices come from "
      "cddlib, cross-checked against Qhull's halfspace intersection (two codes, where the baseline "
      "trusts one);")
    w("- baseline (qhull): Chebyshev centre by one HiGHS LP, vertices by "
      "`scipy.spatial.HalfspaceIntersection`, the vertices projected, `scipy.spatial.ConvexHull` "
      "in 2-D; it is the obvious way to project a bounded polytope with scipy alone.  "
      "(Fourier-Motzkin without intermediate redundancy removal is not usable as a baseline here: "
      "the row count squares at every eliminated variable.)")
    w("- sets: `random-offset` polytopes (`m` unit normals, `b` uniform in `[1, 2]`) in `R^n`, "
      "bounded (the seed is bumped until the set is bounded); all methods must give the same facet "
      "count (and, for the toolkit methods, the same set), the script aborts otherwise;")
    w("- each cell: median ms / LPs of one run / ratio qhull/toolkit; runs in brackets when fewer "
      f"than {PROJ_REPS}.")
    w("")
    w("| n | m | seed | facets of projection | fourier | vertex | auto | qhull baseline ms |")
    w("|--:|--:|--:|--:|--:|--:|--:|--:|")

    def cell(r, base):
        if r is None:
            return "skipped"
        runs = f" [{r['runs']} runs]" if r["runs"] < PROJ_REPS else ""
        return f"{_ms(r['t'])} / {r['lps']} LPs / {_ratio(base / r['t'])}{runs}"

    for r in proj:
        q = r["qhull"]
        qruns = f" [{q['runs']} runs]" if q["runs"] < PROJ_REPS else ""
        w(f"| {r['n']} | {r['m']} | {r['seed']} | {r['facets']} | {cell(r['fourier'], q['t'])} | "
          f"{cell(r['vertex'], q['t'])} | {cell(r['auto'], q['t'])} | {_ms(q['t'])}{qruns} |")
    w("")
    skipped = ", ".join(f"n={n}, m={m}" for n, m in sorted(FOURIER_SKIP))
    w(f"`skipped`: Fourier-Motzkin is not run for {skipped}.  "
      "Measured separately at commit `acf4ca2` on the same seeds (not part of this run): "
      "n=6, m=50 took 114 s and 15.9 GB peak memory for one run, and returned a wrong projection "
      "(33 facets instead of 34; it sticks out of the true projection by 0.57); n=6, m=100 aborts "
      "with `MemoryError` (a 75.7 GiB array of shape (58212, 174636) in the ray-shooting step of "
      "`minimal_hrep` on an intermediate Fourier-Motzkin system of 58 212 rows).")
    w("")
    vt = [r["qhull"]["t"] / r["vertex"]["t"] for r in proj]
    ft = [r["qhull"]["t"] / r["fourier"]["t"] for r in proj if r["fourier"] is not None]
    w(f"Summary: ratio qhull/toolkit for `vertex` between {_ratio(min(vt))} and {_ratio(max(vt))} "
      f"(median {_ratio(statistics.median(vt))}), for `fourier` between {_ratio(min(ft))} and "
      f"{_ratio(max(ft))}; a ratio below 1 means the toolkit is slower than the qhull baseline.")
    w("")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(L), encoding="utf-8")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "geometry.md"))
    ap.add_argument("--redundancy-only", action="store_true",
                    help="run part 1 only; part 2 of the existing table at --out is carried over")
    args = ap.parse_args(argv)
    info = _common.machine("numpy", "scipy", "pycddlib")
    info["code"] = _common.code_state(ROOT, Path(invsets.__file__).parent)
    info["load_start"] = os.getloadavg()[0]
    info["date"] = datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    print(f"machine: {info}", flush=True)
    t0 = time.perf_counter()
    # warm-up: imports and first-call costs of both back ends
    A, b = Polytope.box([-1, -1, -1], [1, 1, 1]).A, Polytope.box([-1, -1, -1], [1, 1, 1]).b
    Polytope(A, b).minimal()
    naive_redundant_rows(A, b, DEFAULT_TOL, backend="highs")
    qhull_projection(A, b, [0, 1])
    red = bench_redundancy()
    bench_breakdown()
    proj = None if args.redundancy_only else bench_projection()
    total = time.perf_counter() - t0
    write_report(Path(args.out), red, proj, info, total)
    print(f"total {total:.0f} s; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
