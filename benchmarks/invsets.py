"""Benchmark: the sliding-domain sets 𝒯 (4.11) and 𝒮̄ (4.16), toolkit vs a plain Gilbert–Tan, in one run.

Run from the repository root::

    .venv/bin/python benchmarks/invsets.py

and the Markdown table is written to ``benchmarks/results/invsets.md``
(``--out`` to change it; ``--quick`` for a smoke run with fewer repetitions
and n <= 4).  Everything is seeded; the seeds are in the table.

Cases
    * the thesis examples :func:`invsets.examples.siso` (section 4.4.1) and
      :func:`invsets.examples.mimo` (section 4.4.2);
    * random square systems with ``n = 2..8`` states, SISO and two-input
      two-output (``m = 2``), that satisfy assumption 4.1 by construction
      (:func:`random_siso`, :func:`random_mimo`): controllable canonical
      chains whose output row is a numerator polynomial with its roots (the
      transmission zeros) inside ``|z| <= 0.6``, relative degree 1..3, random
      Schur polynomials (roots inside ``|z| <= 0.6``) for the sliding
      variable, and a random orthogonal change of coordinates.  ``X`` is the
      box ``[-1, 1]^n`` in the new coordinates, ``U`` the box
      ``|u_i| <= 0.5 ||K̄_i||_1`` (half the largest equivalent control
      (4.13) over ``X``, so that the input constraint cuts).  For ``n`` in
      ``ASYM_DIMS`` the same draws are also run with ``X = [-0.6, 1]^n``, which
      is not symmetric about the equilibrium (no mirror-pair saving).  A draw is
      rejected and redrawn with the next seed when :class:`invsets.SlidingDesign`
      raises :class:`invsets.AssumptionError`, the toolkit's iteration does
      not converge within ``max_iter``, or the toolkit fails on it (raises one
      of its errors, or crashes the interpreter in native code -- screened in
      a forked process).  The table lists the seed used and every skipped draw
      with the reason.

Methods (same tolerance ``tol = 1e-6``, same unit row normalisation)
    toolkit: :func:`invsets.invariant_sliding_domain` /
             :func:`invsets.reduced_invariant_sliding_domain` with
             ``tol=1e-6, warn=False, info=True`` (rows whose successors stopped
             cutting are dropped for good, cuts are proved by witness points
             where possible, mirror rows of centrally symmetric iterates share
             one LP, the remaining LPs go to cddlib when small and to
             warm-started HiGHS models through highspy when large);
    plain:   :func:`plain_mpi` below -- Gilbert & Tan (1991): start from the
             constraint rows, at step ``k`` test every row of ``F A^k`` by one
             scipy ``linprog(method="highs")`` LP against the current set
             (all rows kept so far), add it if it cuts by more than ``tol``,
             stop when a step adds no row; then one more HiGHS LP per row to
             drop redundant rows.  No pre-filter, no cddlib.

Both results must be the same set, ``Polytope.equals(..., tol=1e-6)`` (the
plain rows after ``Polytope.minimal()``); the script exits with an error
otherwise.  Facet counts and step counts of both are reported; they may differ
slightly, because a candidate row that cuts the set by almost exactly ``tol``
can be kept by one method and dropped by the other (HiGHS' optimality and
feasibility tolerances are 1e-7, cddlib's answers are checked to 1e-7), and
tiny facets of nearly parallel rows then count in one set and not in the other.
The column *gap* is the largest one-sided inclusion violation between the two
results (an upper bound for how far apart they are in the rows' directions).
"""

from __future__ import annotations

import argparse
import datetime
import multiprocessing as mp
import os
import statistics
import sys
import time
from pathlib import Path

# This file is called invsets.py: drop its own directory from the import path, or
# ``import invsets`` would import the script instead of the package.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
import importlib.util  # noqa: E402

# machine facts shared by the benchmark scripts, loaded by path (this folder is off sys.path)
_spec = importlib.util.spec_from_file_location("_bench_common", _HERE / "_common.py")
_common = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_common)

import numpy as np  # noqa: E402
from scipy.optimize import linprog  # noqa: E402

import invsets  # noqa: E402
from invsets import (  # noqa: E402
    AssumptionError,
    InvsetsError,
    Polytope,
    SlidingDesign,
    invariant_sliding_domain,
    reduced_invariant_sliding_domain,
)
from invsets.examples import mimo, siso  # noqa: E402
from invsets.geometry.lp import count_lps  # noqa: E402
from invsets.geometry.predicates import inclusion_margin  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent

TOL = 1e-6
MAX_ITER = 500
DIMS = (2, 3, 4, 5, 6, 7, 8)
ASYM_DIMS = (4, 6, 8)  # random systems also run with an asymmetric X
TOOLKIT_REPS = 11  # cheap (milliseconds), so enough runs for a stable median on a noisy machine
PLAIN_REPS = 3
# stop repeating a plain run once this many seconds were spent on the case (at least one run)
PLAIN_BUDGET_S = 6.0
MAX_DRAWS = 50


# -- the plain implementation ---------------------------------------------------------------
class PlainStats:
    def __init__(self):
        self.lps = 0
        self.iterations = 0
        self.reason = ""


def _lp_max(a, G, g, stats):
    """``max a @ x`` s.t. ``G x <= g`` by scipy HiGHS; (value, status) with +inf unbounded, -inf infeasible."""
    res = linprog(-a, A_ub=G, b_ub=g, bounds=(None, None), method="highs")
    stats.lps += 1
    if res.status == 0:
        return -res.fun
    if res.status == 3:
        return np.inf
    if res.status == 2:
        return -np.inf
    raise RuntimeError(f"HiGHS failed: {res.message}")


def plain_mpi(A, F, f, tol=TOL, max_iter=MAX_ITER, redundancy_tol=1e-9):
    """Plain Gilbert–Tan MPI set of ``x+ = A x`` under ``F x <= f`` with one scipy LP per candidate row.

    Returns ``(G, g, stats)`` with ``G x <= g`` irredundant (``G`` empty rows and
    ``stats.reason == "empty"`` for an empty set).
    """
    stats = PlainStats()
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    nrm = np.linalg.norm(F, axis=1)
    F, f = F / nrm[:, None], f / nrm
    G, g = F.copy(), f.copy()
    Mk = np.eye(n)
    stats.reason = "max_iter"
    for k in range(1, max_iter + 1):
        stats.iterations = k
        Mk = A @ Mk
        cand = F @ Mk
        added = 0
        for a, b in zip(cand, f):
            c = np.linalg.norm(a)
            if c <= 1e-14:  # the row vanished: 0 <= b must hold
                if b < -tol:
                    stats.reason = "empty"
                    return np.zeros((0, n)), np.zeros(0), stats
                continue
            a, b = a / c, b / c
            val = _lp_max(a, G, g, stats)
            if val == -np.inf:
                stats.reason = "empty"
                return np.zeros((0, n)), np.zeros(0), stats
            if val - b > tol:
                G = np.vstack([G, a])
                g = np.append(g, b)
                added += 1
        if not added:
            stats.reason = "converged"
            break
    # final redundancy removal: row i is redundant if max a_i x over the other live rows
    # (and a_i x <= b_i + 1, to keep the LP bounded) does not exceed b_i
    alive = np.ones(G.shape[0], dtype=bool)
    for i in range(G.shape[0]):
        gg = g.copy()
        gg[i] += 1.0
        val = _lp_max(G[i], G[alive], gg[alive], stats)
        if val <= g[i] + redundancy_tol * (1.0 + abs(g[i])):
            alive[i] = False
    return G[alive], g[alive], stats


def _box_rows(P: Polytope):
    """Rows of a box as ``F x <= f`` (from its H-representation; no cddlib call)."""
    return np.asarray(P.A, dtype=float), np.asarray(P.b, dtype=float)


def plain_T(design: SlidingDesign, X: Polytope, U: Polytope, **kw):
    """𝒯 (4.11) by :func:`plain_mpi`: rows of 𝒲ᵉᵠ (4.10), dynamics (4.9)."""
    m = design.m
    Fx, fx = _box_rows(X)
    Fu, fu = _box_rows(U)
    F = np.vstack([np.hstack([Fx, np.zeros((Fx.shape[0], m))]), Fu @ np.hstack([design.K, design.L])])
    f = np.concatenate([fx, fu])
    return plain_mpi(design.A_eq, F, f, **kw)


def plain_Sbar(design: SlidingDesign, X: Polytope, U: Polytope, **kw):
    """𝒮̄ (4.16) by :func:`plain_mpi`: rows of 𝒳̄ᵉᵠ (4.15), dynamics (4.14)."""
    Fx, fx = _box_rows(X)
    Fu, fu = _box_rows(U)
    F = np.vstack([Fx, Fu @ design.Kbar])
    f = np.concatenate([fx, fu])
    return plain_mpi(design.Abar_eq, F, f, **kw)


SETS = {"T": (invariant_sliding_domain, plain_T), "Sbar": (reduced_invariant_sliding_domain, plain_Sbar)}
SET_LABEL = {"T": "𝒯", "Sbar": "𝒮̄"}


# -- random systems satisfying assumption 4.1 ------------------------------------------------
def _random_roots(rng, k, rmin, rmax):
    """``k`` roots (complex pairs allowed) with moduli in [rmin, rmax], closed under conjugation."""
    roots = []
    while len(roots) < k:
        r = rng.uniform(rmin, rmax)
        if k - len(roots) >= 2 and rng.random() < 0.5:
            phi = rng.uniform(0.2, np.pi - 0.2)
            roots += [r * np.exp(1j * phi), r * np.exp(-1j * phi)]
        else:
            roots.append(r * rng.choice([-1.0, 1.0]))
    return roots


def _poly(roots):
    """Monic polynomial with these roots, coefficients in ascending powers."""
    return np.real(np.poly(np.asarray(roots, dtype=complex)))[::-1] if len(roots) else np.array([1.0])


def _chain(rng, n, d):
    """Controllable canonical form of order ``n`` with relative degree ``d``, zeros in |z| <= 0.6."""
    den = _poly(_random_roots(rng, n, 0.3, 1.3))  # open loop: may be unstable
    num = _poly(_random_roots(rng, n - d, 0.1, 0.6)) * rng.uniform(0.5, 2.0) * rng.choice([-1.0, 1.0])
    A = np.diag(np.ones(n - 1), 1)
    A[-1, :] = -den[:-1]
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    C = np.zeros((1, n))
    C[0, : num.size] = num
    return A, B, C


def _rotate(rng, A, B, C):
    Qm, R = np.linalg.qr(rng.standard_normal((A.shape[0], A.shape[0])))
    Qm = Qm * np.sign(np.diag(R))
    return Qm @ A @ Qm.T, Qm @ B, C @ Qm.T


def _alphas(rng, degs):
    return [_poly(_random_roots(rng, d - 1, 0.1, 0.6)).tolist() for d in degs]


def random_siso(n, seed):
    rng = np.random.default_rng(seed)
    d = int(rng.integers(1, min(n, 3) + 1))
    A, B, C = _rotate(rng, *_chain(rng, n, d))
    return A, B, C, _alphas(rng, [d])


def random_mimo(n, seed):
    """Two coupled chains of orders ceil(n/2), floor(n/2); the coupling enters the actuated rows only,
    which leaves the relative degrees and the zeros of the chains unchanged."""
    rng = np.random.default_rng(seed)
    n1, n2 = (n + 1) // 2, n // 2
    d1 = int(rng.integers(1, min(n1, 3) + 1))
    d2 = int(rng.integers(1, min(n2, 3) + 1))
    A1, B1, C1 = _chain(rng, n1, d1)
    A2, B2, C2 = _chain(rng, n2, d2)
    A = np.block([[A1, np.zeros((n1, n2))], [np.zeros((n2, n1)), A2]])
    A[n1 - 1, n1:] += rng.uniform(-0.5, 0.5, n2)
    A[n - 1, :n1] += rng.uniform(-0.5, 0.5, n1)
    B = np.block([[B1, np.zeros((n1, 1))], [np.zeros((n2, 1)), B2]])
    C = np.block([[C1, np.zeros((1, n2))], [np.zeros((1, n1)), C2]])
    A, B, C = _rotate(rng, A, B, C)
    return A, B, C, _alphas(rng, [d1, d2])


def _constraints(design, asym=False):
    """``X = [-1, 1]^n`` (or ``[-0.6, 1]^n`` with ``asym``, which has no centre of symmetry at the
    equilibrium, so the toolkit's mirror-pair saving does not apply) and ``U``, a symmetric box."""
    lo = -0.6 if asym else -1.0
    X = Polytope.box(np.full(design.n, lo), np.ones(design.n))
    umax = 0.5 * np.abs(design.Kbar).sum(axis=1)
    return X, Polytope.box(-umax, umax)


def _screen(design, X, U, conn):
    """Child process: compute both sets with the toolkit, send ``None`` (fine) or the reason to skip."""
    why = None
    for key, (fn, _) in SETS.items():
        try:
            P, inf = fn(design, X, U, tol=TOL, max_iter=MAX_ITER, warn=False, info=True)
        except InvsetsError as e:
            why = f"toolkit raised {type(e).__name__} computing {SET_LABEL[key]}: {e}"
            break
        if not inf.converged or inf.reason == "empty" or P.is_empty:
            why = f"{SET_LABEL[key]}: {inf.reason}"
            break
    conn.send(why)
    conn.close()


def screen(design, X, U):
    """Run :func:`_screen` in a forked process, so that a crash in native code (cddlib) is seen as such."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    p = ctx.Process(target=_screen, args=(design, X, U, child))
    p.start()
    child.close()
    try:
        why = parent.recv() if parent.poll(600) else "no answer from the screening process"
    except EOFError:  # the child died before sending
        why = "the screening process died"
    p.join(60)
    if p.exitcode != 0:
        sig = f"signal {-p.exitcode}" if p.exitcode < 0 else f"exit code {p.exitcode}"
        return f"the toolkit crashed the Python process ({sig}) in native code"
    return why


def draw_case(kind, n, base_seed, asym=False):
    """First seed from ``base_seed`` on whose system passes SlidingDesign and converges for both sets.

    Returns ``(design, X, U, seed, rejected)`` with ``rejected`` a list of ``(seed, reason)`` of the
    draws skipped on the way.  A draw on which the toolkit raises one of its own errors (e.g.
    :class:`invsets.SolverError`) or crashes the interpreter is skipped too, and listed in the
    report -- that is a toolkit failure, not a property of the system.  The screening runs in a
    forked process for this reason.
    """
    make = random_siso if kind == "SISO" else random_mimo
    rejected = []
    for attempt in range(MAX_DRAWS):
        seed = base_seed + attempt
        A, B, C, alphas = make(n, seed)
        try:
            design = SlidingDesign(A, B, C, alphas)
        except AssumptionError as e:
            rejected.append((seed, f"AssumptionError: {e}"))
            continue
        X, U = _constraints(design, asym)
        why = screen(design, X, U)
        if why is None:
            return design, X, U, seed, rejected
        rejected.append((seed, why))
        print(f"  random {kind} n={n}: seed {seed} rejected: {why}", flush=True)
    raise SystemExit(f"FAIL: no admissible random {kind} system with n={n} in {MAX_DRAWS} draws from {base_seed}")


# -- timing -----------------------------------------------------------------------------------
class SolverClock:
    """Time spent inside the LP solvers' own calls: ``daqp.solve``, cddlib's ``linprog_solve``,
    HiGHS's ``run`` (highspy) and scipy's ``linprog``, while active (not ``daqp.minrep``, which
    is a whole redundancy removal whose LPs ``count_lps`` does not count).

    Used for one extra, untimed call per case (the wrappers cost a little themselves): the
    *solver time per LP* of the table is this time over the LPs counted in that call; the rest
    of the call (certificates, witness points, vertex enumeration, redundancy bookkeeping,
    Python) is the difference to the whole call."""

    def __init__(self):
        self.seconds = 0.0
        self._saved = []

    def _wrap(self, owner, name):
        fn = getattr(owner, name)
        own = name in vars(owner)  # False for a method a class inherits (highspy.Highs.run)

        def timed(*a, **k):
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                self.seconds += time.perf_counter() - t0

        self._saved.append((owner, name, fn, own))
        setattr(owner, name, timed)

    def __enter__(self):
        import cdd

        import invsets.geometry.lp._highs_backend as hb

        try:
            import daqp
        except ImportError:  # pragma: no cover
            daqp = None
        if daqp is not None:  # not daqp.minrep: a whole redundancy removal whose LPs count_lps does not see
            self._wrap(daqp, "solve")
        self._wrap(cdd, "linprog_solve")
        self._wrap(hb, "_scipy_linprog")
        if hb._hs is not None:
            self._wrap(hb._hs.Highs, "run")
        return self

    def __exit__(self, *exc):
        for owner, name, fn, own in reversed(self._saved):
            if own:
                setattr(owner, name, fn)
            else:
                delattr(owner, name)
        self._saved.clear()
        return False


def time_both(tk_fn, pl_fn, design, X, U, tk_reps, pl_reps, budget):
    """Toolkit and plain runs interleaved: a block of toolkit runs before each plain run and after
    the last one, so that a change of the machine's speed during the case hits both methods
    alike (the load of a shared 2-core machine drifts within seconds).  Plain runs stop once
    ``budget`` seconds were spent on them (at least one); the toolkit always gets ``tk_reps``."""
    tk_times, pl_times, spent = [], [], 0.0
    blocks = pl_reps + 1
    per_block = [tk_reps // blocks + (1 if b < tk_reps % blocks else 0) for b in range(blocks)]
    P = inf = G = g = st = c = None

    def toolkit(k):
        nonlocal P, inf, c
        for _ in range(k):
            with count_lps() as c:
                t0 = time.perf_counter()
                P, inf = tk_fn(design, X, U, tol=TOL, max_iter=MAX_ITER, warn=False, info=True)
                tk_times.append(time.perf_counter() - t0)

    for b in range(pl_reps):
        toolkit(per_block[b])
        if b == 0 or spent <= budget:
            t0 = time.perf_counter()
            G, g, st = pl_fn(design, X, U)
            dt = time.perf_counter() - t0
            pl_times.append(dt)
            spent += dt
    toolkit(per_block[-1])
    # one more toolkit call, untimed, with the solver calls clocked (SolverClock)
    with count_lps() as c2, SolverClock() as clock:
        tk_fn(design, X, U, tol=TOL, max_iter=MAX_ITER, warn=False, info=True)
    solver_per_lp = clock.seconds / c2.total if c2.total else float("nan")
    tk = (statistics.median(tk_times), len(tk_times), P, inf, c.total,
          (c.by_backend["highs"], c.by_backend["highspy"]), solver_per_lp)
    return tk, (statistics.median(pl_times), len(pl_times), G, g, st)


def _invariance_violation(P, A_cl):
    """``max_i h_P(a_i A) - b_i`` over the rows of ``P``: how far ``A P`` leaves ``P`` (HiGHS LPs)."""
    from invsets.geometry.lp import solve_lp

    can = P._canonical
    worst = -np.inf
    for a, bi in zip(can.A, can.b):
        r = solve_lp(-(a @ A_cl), can.A, can.b, backend="highs")
        worst = max(worst, -r.fun - bi)
    return float(worst)


def run_case(label, n, m, design, X, U, seed, tk_reps, pl_reps):
    rows = []
    for key, (tk_fn, pl_fn) in SETS.items():
        tk, pl = time_both(tk_fn, pl_fn, design, X, U, tk_reps, pl_reps, PLAIN_BUDGET_S)
        t_tk, r_tk, P, inf, lps_tk, highs_tk, solver_lp = tk
        t_pl, r_pl, G, g, st = pl
        Qp = Polytope(G, g).minimal()
        where = f"{label} {SET_LABEL[key]} (n={n}, seed={seed})"
        if st.reason != "converged" or not inf.converged:
            raise SystemExit(f"FAIL: {where}: toolkit {inf.reason}, plain {st.reason}")
        note = ""
        if not P.equals(Qp, tol=TOL):
            # decide which answer is wrong: an MPI set must be invariant up to about the tolerance
            A_cl = design.A_eq if key == "T" else design.Abar_eq
            v_tk, v_pl = _invariance_violation(P, A_cl), _invariance_violation(Qp, A_cl)
            if v_tk > 2 * TOL:
                raise SystemExit(f"FAIL: {where}: toolkit and plain results are different sets and the "
                                 f"toolkit's is not invariant (violation {v_tk:.2g}; plain {v_pl:.2g})")
            note = f"plain set not invariant (violation {v_pl:.1e}; toolkit {v_tk:.1e})"
        gap = max(-inclusion_margin(P, Qp), -inclusion_margin(Qp, P), 0.0) + 0.0
        row = dict(case=label, set=SET_LABEL[key], n=n, m=m, dim=P.n, seed=seed, facets=P.n_facets,
                   facets_pl=Qp.n_facets, gap=gap, iterations=inf.iterations, iterations_pl=st.iterations, t_tk=t_tk, r_tk=r_tk, t_pl=t_pl, r_pl=r_pl,
                   ratio=t_pl / t_tk, lps_iter=inf.n_lps, lps_tk=lps_tk, highs_tk=highs_tk, lps_pl=st.lps,
                   solver_lp=solver_lp,
                   note=note)
        rows.append(row)
        print(f"{label:>12} {SET_LABEL[key]:>3} n={n} dim={P.n} facets={P.n_facets:4d}/{Qp.n_facets:<4d} "
              f"it={inf.iterations:3d}/{st.iterations:<3d} gap={gap:.1e} "
              f"toolkit {1e3 * t_tk:8.1f} ms ({lps_tk} LPs)  plain {1e3 * t_pl:9.1f} ms ({st.lps} LPs)  "
              f"ratio {t_pl / t_tk:6.1f}  solver {1e6 * solver_lp:.0f} us/LP" + (f"  [{note}]" if note else ""), flush=True)
    return rows


# -- report -----------------------------------------------------------------------------------
def _ms(t):
    return f"{1e3 * t:.1f}"


def _ratios(rows, pred):
    return [f"{r['case']} {r['set']} {r['ratio']:.1f}x" for r in rows if pred(r)]


def write_report(path, rows, rejected, info, total_s, quick):
    out = []
    w = out.append
    w("# Benchmark: invariant sliding domains 𝒯 and 𝒮̄, toolkit vs plain Gilbert–Tan")
    w("")
    w(f"- date: {datetime.date.today().isoformat()}; code: {info['code']}")
    w(f"- machine: {info['nproc']} CPUs (`nproc`), CPU model `{info['cpu']}`, {info['platform']}")
    w(f"- versions: Python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}, "
      f"pycddlib {info['pycddlib']}, highspy {info['highspy']}, invsets {info['invsets']}")
    w("- reproduce: `.venv/bin/python benchmarks/invsets.py`" + (" (this table: `--quick`)" if quick else ""))
    w(f"- total run time of the script: {total_s:.0f} s")
    w("")
    w(f"Timings are medians of {TOOLKIT_REPS} (toolkit) and up to {PLAIN_REPS} (plain; fewer once "
      f"{PLAIN_BUDGET_S:.0f} s were spent on a case) runs, interleaved (a block of toolkit runs before "
      "each plain run and after the last), on a noisy 2-core machine: read ratios to "
      "about ±20 % "
      f"(the load average was {info['load']} when the run started).  Both methods use "
      "`tol = 1e-6` and unit-normalised rows; the script checks that they return the same set "
      "(`Polytope.equals(tol=1e-6)`) and exits with an error otherwise.")
    w("")
    w("- **toolkit**: `invariant_sliding_domain` / `reduced_invariant_sliding_domain` with "
      "`tol=1e-6, warn=False, info=True`: a constraint row whose successor stopped cutting is dropped "
      "for good, cuts are proved by witness points where possible, centrally symmetric iterates (X and U "
      "are symmetric boxes here) need one LP per mirror pair of rows, and the remaining LPs go to DAQP "
      "(every answer certified from both sides), and what DAQP does not settle to cddlib (small LPs) or "
      "to HiGHS through highspy (large LPs); see `docs/theory.md`, section 2 and `invsets/geometry/lp/`.  *LPs*: all LPs counted by `invsets.geometry.lp.count_lps` during "
      "the call, including the final redundancy removal (in brackets: `InvariantSetInfo.n_lps`, the "
      "LPs of the iteration itself; then how many of all went to highspy, and scipy-HiGHS fallbacks "
      "when there were any).  *ms/LP*: the whole call over all its LPs; *solver µs/LP*: the time "
      "inside the solvers' own calls (`daqp.solve`, cddlib's `linprog_solve`, HiGHS's `run`, scipy's "
      "`linprog`; not `daqp.minrep`, whose LPs are not counted) over the LPs, from one extra call with those calls clocked (`SolverClock` "
      "in the script); the difference is the toolkit's own work (certificates, witness points, vertex "
      "enumeration, redundancy bookkeeping, Python).")
    w("- **plain**: Gilbert & Tan with one scipy `linprog(method=\"highs\")` LP per candidate row against "
      "all rows kept so far, stop when a step adds no row, then one HiGHS LP per row to drop redundant "
      "rows (`plain_mpi` in the script).  *LPs*: its own counter.")
    w("- *dim*: dimension of the set (𝒯 lives in ℝⁿ⁺ᵐ, 𝒮̄ in ℝⁿ); *facets*, *it*: facets of the result and "
      "Gilbert–Tan steps, one number when both methods agree, else `toolkit / plain` (plain facets after "
      "`Polytope.minimal()`); *gap*: largest one-sided inclusion violation between the two results "
      "(`-inclusion_margin`, 0 when identical up to rounding), ≤ 1e-6·(1 + |b|) by the equality check "
      "(`Tolerance(1e-6)` is absolute plus relative to the row's offset b) unless the "
      "row's *note* says which result failed an invariance check (the script stops if it is the toolkit's).")
    w("- random systems: square SISO / two-input (m = 2) systems satisfying assumption 4.1 by "
      "construction (canonical chains, zeros and sliding-polynomial roots in |z| ≤ 0.6, random "
      "orthogonal coordinates), X = [-1, 1]ⁿ, U = {|uᵢ| ≤ ½‖K̄ᵢ‖₁}; see the script's docstring.  "
      "Rows marked *X asym.* use X = [-0.6, 1]ⁿ instead: the sets have no centre of symmetry, so they "
      "show the speed-up without the mirror-pair saving.")
    w("")
    w("| case | set | n | m | dim | seed | facets | it | gap | toolkit [ms] | plain [ms] | ratio "
      "| LPs toolkit | LPs plain | ms/LP | solver µs/LP | note |")
    w("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for r in rows:
        fb, hp = r["highs_tk"]
        lps = f"{r['lps_tk']} ({r['lps_iter']})" + (f", {hp} highspy" if hp else "") + \
            (f", {fb} scipy-HiGHS" if fb else "")
        fac = str(r["facets"]) if r["facets"] == r["facets_pl"] else f"{r['facets']} / {r['facets_pl']}"
        it = str(r["iterations"]) if r["iterations"] == r["iterations_pl"] else \
            f"{r['iterations']} / {r['iterations_pl']}"
        seed = r["seed"] if r["seed"] is not None else "–"
        w(f"| {r['case']} | {r['set']} | {r['n']} | {r['m']} | {r['dim']} | {seed} | {fac} | {it} "
          f"| {r['gap']:.0e} | {_ms(r['t_tk'])} | {_ms(r['t_pl'])} | {r['ratio']:.1f}x | {lps} | {r['lps_pl']} "
          f"| {1e3 * r['t_tk'] / r['lps_tk']:.2f} | {1e6 * r['solver_lp']:.0f} | {r.get('note', '')} |")
    w("")
    if rejected:
        w("Random draws skipped (the next seed was used):")
        w("")
        for case, sd, why in rejected:
            w(f"- {case}, seed {sd}: {why}")
    else:
        w("No random draw was skipped.")
    w("")
    thesis = [r for r in rows if r["case"].startswith("thesis")]
    n6 = [r for r in rows if r["n"] == 6 and r["case"] in ("random SISO", "random MIMO")]
    asym = [r for r in rows if "asym" in r["case"]]
    allr = [r["ratio"] for r in rows]
    bar = 20.0
    met = [r for r in thesis + n6 if r["ratio"] >= bar]
    w("## Summary")
    w("")
    w(f"- thesis examples: {', '.join(_ratios(rows, lambda r: r['case'].startswith('thesis')))}.")
    if n6:
        w(f"- n = 6: {', '.join(_ratios(n6, lambda r: True))}.")
    if asym:
        w("- asymmetric X (no mirror pairs; not part of the bar below): " + ", ".join(
            f"{r['case'].split(',')[0].split()[-1]} n={r['n']} {r['set']} {r['ratio']:.1f}x" for r in asym) + ".")
    w(f"- all cases: ratio {min(allr):.1f}x .. {max(allr):.1f}x (median {statistics.median(allr):.1f}x).")
    tk_per = statistics.median(r["t_tk"] / r["lps_tk"] for r in rows)
    pl_per = statistics.median(r["t_pl"] / r["lps_pl"] for r in rows)
    lp_ratio = statistics.median(r["lps_tk"] / r["lps_pl"] for r in rows)
    w(f"- time per LP (median over the rows, whole call / LPs): toolkit {1e3 * tk_per:.2f} ms, plain "
      f"{1e3 * pl_per:.2f} ms ({pl_per / tk_per:.0f}x); LPs solved: toolkit / plain = {lp_ratio:.1f} "
      "(median).  The toolkit solves fewer LPs (rows that stopped cutting are not tested again, "
      "mirror rows of symmetric sets share one LP, "
      "witness points decide most cuts) and cheaper ones (no scipy wrapper; DAQP for small LPs, "
      "certified).")
    solver_per = statistics.median(r["solver_lp"] for r in rows)
    w(f"- solver time per LP (median over the rows; time inside the solver calls / LPs, see above): "
      f"{1e6 * solver_per:.0f} µs; the toolkit's own work is the rest of the {1e3 * tk_per:.2f} ms.")
    worst = sorted(rows, key=lambda r: r["ratio"])[:5]
    w("- lowest ratios: " + ", ".join(f"{r['case']} n={r['n']} {r['set']} {r['ratio']:.1f}x" for r in worst) + ".")
    med = statistics.median(allr)
    below = [r for r in rows if r["ratio"] < 20.0]
    w(f"- issue 14's bars: median ratio ≥ 50x: {med:.1f}x, **{'met' if med >= 50 else 'not met'}**; no row "
      f"below 20x: {len(below)} rows below, **{'met' if not below else 'not met'}**; median cost per LP "
      f"≤ 0.1 ms: whole call / LPs {1e3 * tk_per:.3f} ms, **{'met' if tk_per <= 1e-4 else 'not met'}** "
      f"(solver time alone {1e3 * solver_per:.3f} ms).")
    w(f"- the earlier bar (toolkit ≥ 20x faster on the thesis examples and on n = 6) is met in "
      f"{len(met)} of {len(thesis + n6)} of those rows: " + ("**met**." if len(met) == len(thesis + n6)
                                                               else "**not met**."))
    if rejected:
        w(f"- {len(rejected)} random draws were skipped, "
          f"{sum('toolkit' in why for _, _, why in rejected)} of them because the toolkit failed on "
          "them (listed above).")
    w("")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(out))
    print(f"wrote {path}")


def main(argv=None):
    global TOOLKIT_REPS, PLAIN_REPS
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "invsets.md")
    ap.add_argument("--quick", action="store_true", help="smoke run: 1 repetition, n <= 4")
    args = ap.parse_args(argv)
    dims = DIMS
    if args.quick:
        TOOLKIT_REPS, PLAIN_REPS, dims = 1, 1, tuple(d for d in DIMS if d <= 4)
    t_start = time.perf_counter()
    info = _common.machine("numpy", "scipy", "pycddlib", "highspy", "invsets")
    info["load"] = " / ".join(f"{v:.1f}" for v in os.getloadavg()) + " (1/5/15 min)"
    # before measuring: HEAD may move during the run in a shared tree
    info["code"] = _common.code_state(ROOT, Path(invsets.__file__).parent)
    print(f"code: {info['code']}")
    print(f"{info['nproc']} CPUs, {info['cpu']}; python {info['python']}, numpy {info['numpy']}, "
          f"scipy {info['scipy']}, pycddlib {info['pycddlib']}")
    rows, rejected = [], []
    for ex, label in ((siso(), "thesis SISO"), (mimo(), "thesis MIMO")):
        d = ex.design
        rows += run_case(label, d.n, d.m, d, ex.X, ex.U, None, TOOLKIT_REPS, PLAIN_REPS)
    for kind, kid in (("SISO", 1), ("MIMO", 2)):
        for n in dims:
            design, X, U, seed, rej = draw_case(kind, n, 10_000 * kid + 100 * n)
            rejected += [(f"random {kind} n={n}", sd, why) for sd, why in rej]
            rows += run_case(f"random {kind}", n, design.m, design, X, U, seed, TOOLKIT_REPS, PLAIN_REPS)
    # the same generator with an asymmetric X: no mirror pairs, the other refinements only
    for kind, kid in (("SISO", 1), ("MIMO", 2)):
        for n in (d for d in ASYM_DIMS if d in dims):
            design, X, U, seed, rej = draw_case(kind, n, 10_000 * kid + 100 * n, asym=True)
            rejected += [(f"random {kind} n={n}, asymmetric X", sd, why) for sd, why in rej]
            rows += run_case(f"random {kind}, X asym.", n, design.m, design, X, U, seed, TOOLKIT_REPS,
                             PLAIN_REPS)
    total = time.perf_counter() - t_start
    print(f"total {total:.1f} s")
    write_report(args.out, rows, rejected, info, total, args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())
