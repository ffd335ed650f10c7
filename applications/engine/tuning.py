"""One tuning procedure for both controllers (section 6.4.2; G6.7, [S]).

The thesis tunes ``rho, W`` (RHSC) and ``Q, R`` (MPC) "with the aid of a genetic algorithm" on
"a joint performance index that considers tracking performance and computational
characteristics", neither given.  [S] the same procedure for both:

* search space: log10 of every weight within one decade of the prototype's hand tuning
  (``applications.md`` 2.5, G6.7), and ``rho`` in [0.5, 0.99];
* index on a ``TUNE_STEPS``-step run from the scenario's initial state (the transient, where
  nearly all the error is)::

      J = sum_i cum|e_i| / cum|e_i|_ref + 0.5 * mean(iterations) / 20 + 10 * fallback fraction

  with ``i`` over engine speed, AFR and T_exh and ``ref`` the MPC at the hand tuning on the same
  run (the fallback term is ours: it prices steps the solver did not solve);
* optimiser: :func:`scipy.optimize.differential_evolution` with the same population (the hand
  tuning plus ``POPULATION - 1`` Latin-hypercube points from ``SEED``), ``MAXITER`` generations,
  no polishing: ``POPULATION * (MAXITER + 1)`` closed-loop evaluations per controller, the same
  budget for both, deterministic for a seed (the solver and the plant are deterministic).
  The stored tuning (``tuning.json``) was computed with SLSQP (:data:`~.scenario.SLSQP_SETTINGS`);
  the parameters are the solver-independent result and are used as they are.
"""

from __future__ import annotations

import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from scipy.optimize import differential_evolution
from scipy.stats import qmc

from invsets.errors import ParameterError

from . import scenario as S
from .scoring import SIGNALS

__all__ = ["HAND", "BOUNDS", "SEED", "POPULATION", "MAXITER", "TUNE_STEPS", "decode", "index",
           "tune", "tune_both", "load", "save", "STORED"]

STORED = Path(__file__).resolve().parent / "tuning.json"
SEED = 0
POPULATION = 6
MAXITER = 1
TUNE_STEPS = 120
#: [P] the prototype's hand tuning (applications.md 2.6), the centre of the search
HAND = {"RHSC": {"rho": 0.95, "W": [1.0, 1e5, 0.05]},
        "MPC": {"Q": [1.0, 4e10, 0.04], "R": [1e4, 1e4, 1e-2]}}


def _log_box(v):
    return [(float(np.log10(a)) - 1.0, float(np.log10(a)) + 1.0) for a in v]


BOUNDS = {"RHSC": [(0.5, 0.99)] + _log_box(HAND["RHSC"]["W"]),
          "MPC": _log_box(HAND["MPC"]["Q"]) + _log_box(HAND["MPC"]["R"])}


def encode(name, params) -> np.ndarray:
    if name == "RHSC":
        return np.array([params["rho"]] + list(np.log10(params["W"])))
    return np.log10(list(params["Q"]) + list(params["R"]))


def decode(name, z) -> dict:
    """Parameters of the search vector ``z``."""
    z = [float(v) for v in z]
    if name == "RHSC":
        return {"rho": z[0], "W": [10.0 ** v for v in z[1:4]]}
    if name == "MPC":
        return {"Q": [10.0 ** v for v in z[0:3]], "R": [10.0 ** v for v in z[3:6]]}
    raise ParameterError(f"controller must be 'RHSC' or 'MPC', got {name!r}")


build = S.build


def cumulative_errors(run) -> dict:
    return {k: float(np.sum(np.abs(v))) for k, v in run.errors().items()}


def index(run, ref: dict) -> float:
    """The joint index ``J`` of the module docstring for a closed loop ``run``."""
    cum = cumulative_errors(run)
    n = run.steps
    frac = float(np.sum(run.fallbacks)) / n
    return (sum(cum[s] / ref[s] for s in SIGNALS) + 0.5 * float(np.mean(run.iterations)) / 20.0
            + 10.0 * frac)


def reference_errors(steps: int = TUNE_STEPS) -> dict:
    """``cum|e_i|_ref``: the MPC at the hand tuning on the tuning run."""
    return cumulative_errors(S.run(build("MPC", HAND["MPC"]), steps))


def tune(name, *, seed=SEED, population=POPULATION, maxiter=MAXITER, steps=TUNE_STEPS, ref=None,
         progress=None) -> dict:
    """Run the procedure for one controller; returns the record stored in ``tuning.json``."""
    if ref is None:
        ref = reference_errors(steps)
    bounds = BOUNDS[name]
    lo, hi = np.array(bounds).T
    x0 = np.clip(encode(name, HAND[name]), lo, hi)
    init = qmc.scale(qmc.LatinHypercube(d=len(bounds), seed=seed).random(population - 1), lo, hi)
    init = np.vstack([x0, init])
    log = []
    t0 = time.perf_counter()

    def J(z):
        params = decode(name, z)
        try:
            run = S.run(build(name, params), steps)
            val = index(run, ref)
        except Exception as exc:  # noqa: BLE001 -- a failing candidate is a bad candidate
            val, exc_s = 1e6, f"{type(exc).__name__}: {exc}"
        else:
            exc_s = ""
        log.append({"z": [float(v) for v in z], "J": float(val), "error": exc_s})
        if progress is not None:
            progress(name, len(log), population * (maxiter + 1), float(val),
                     min(e["J"] for e in log), time.perf_counter() - t0)
        return val

    res = differential_evolution(J, bounds, init=init, maxiter=maxiter, seed=seed, polish=False,
                                 tol=0.0, atol=0.0, updating="immediate")
    best = min(log, key=lambda e: e["J"])
    return {"params": decode(name, best["z"]), "J": best["J"], "evaluations": len(log),
            "seed": seed, "population": population, "maxiter": maxiter, "steps": steps,
            "bounds": bounds, "reference_errors": ref, "de_message": str(res.message),
            "seconds": time.perf_counter() - t0, "log": log}


def print_progress(name, i, n, val, best, sec):
    """The progress display of ``--retune``: one line per evaluation on standard error."""
    import sys

    print(f"  tuning {name}: {i}/{n} evaluations, J = {val:.4f}, best {best:.4f}, {sec:.0f} s",
          file=sys.stderr, flush=True)


def _tune_one(args):
    name, kw, show = args
    return name, tune(name, progress=print_progress if show else None, **kw)


def tune_both(*, seed=SEED, population=POPULATION, maxiter=MAXITER, steps=TUNE_STEPS,
              progress=None, workers=2) -> dict:
    """Both controllers, same procedure, seed and budget (in two processes when ``workers=2``)."""
    ref = reference_errors(steps)
    kw = dict(seed=seed, population=population, maxiter=maxiter, steps=steps, ref=ref)
    out = {}
    if workers > 1:
        with ProcessPoolExecutor(max_workers=2) as ex:
            show = progress is not None
            for name, rec in ex.map(_tune_one, [("RHSC", kw, show), ("MPC", kw, show)]):
                out[name] = rec
    else:
        for name in ("RHSC", "MPC"):
            out[name] = tune(name, progress=progress, **kw)
    out["procedure"] = ("differential evolution (scipy), same bounds rule, seed, population and "
                        "generations for both; index J = sum_i cum|e_i|/cum|e_i|_ref + "
                        "0.5*mean(iterations)/20 + 10*fallback fraction on the first "
                        f"{steps} steps; ref = MPC at the hand tuning")
    return out


def save(record, path=STORED) -> Path:
    path = Path(path)
    path.write_text(json.dumps(record, indent=1))
    return path


def load(path=STORED) -> dict:
    """The stored tuning (``tuning.json``)."""
    return json.loads(Path(path).read_text())
