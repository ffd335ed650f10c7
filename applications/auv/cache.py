"""The cached runs of ``applications/auv/results/`` (written by ``python -m applications auv --json``).

Layout: ``results/nominal.json`` and ``results/perturbed*.json`` hold the runs of table 5.2 with
the default solver (:data:`~applications.auv.experiment.SETTINGS`, SQP/DAQP); ``results/slsqp/``
the same files of sessions 1-2 with scipy's SLSQP; ``results/variants/`` the studies of
``NOTES.md`` (never read as table 5.2).  Each file is ``{"operator", "solver", "variant",
"runs": [...]}`` with the run dicts of :meth:`~applications.auv.experiment.RunResult.to_json`;
files of sessions 1-2 have no ``solver`` entry (SLSQP, or ``variant["solver"]`` in a study).
"""

from __future__ import annotations

import json
import pathlib

__all__ = ["RESULTS", "SLSQP_RESULTS", "VARIANTS", "solver_of", "variant_of", "load_runs"]

RESULTS = pathlib.Path(__file__).resolve().parent / "results"
SLSQP_RESULTS = RESULTS / "slsqp"
VARIANTS = RESULTS / "variants"


def solver_of(d: dict, r: dict) -> str:
    """The NLP solver of run ``r`` of file ``d``: its own entry, else the file's, else the
    study's ``variant["solver"]``, else ``"slsqp"`` (the files of sessions 1-2)."""
    return r.get("solver") or d.get("solver") or (r.get("variant") or {}).get("solver") or "slsqp"


def variant_of(d: dict, r: dict) -> dict:
    """The non-default options of run ``r`` (the solver excluded: :func:`solver_of`)."""
    return {k: v for k, v in (r.get("variant") or d.get("variant") or {}).items() if k != "solver"}


def load_runs(directory=None, solver: str = "sqp", *, operator: str = "thesis", variant: dict | None = None,
              pattern: str | None = None) -> list[dict]:
    """The cached runs of one set-up, one per (scenario, ρ, seed).

    Parameters
    ----------
    directory : path, optional
        Default :data:`RESULTS`; the files are ``nominal.json`` and ``perturbed*.json``, or
        ``pattern`` (a glob) if given.
    solver, operator : str
        Keep only runs of this solver and operator.
    variant : dict, optional
        Keep only runs with exactly these non-default options (default: none, the thesis' set-up).

    Returns
    -------
    list of dict

    Raises
    ------
    ValueError
        Two files hold the same (scenario, ρ, seed) with RMS values more than 1e-12 m apart.
    """
    directory = RESULTS if directory is None else pathlib.Path(directory)
    if pattern is None:
        files = [directory / "nominal.json"] + sorted(directory.glob("perturbed*.json"))
    else:
        files = sorted(directory.glob(pattern))
    want = {} if variant is None else dict(variant)
    runs: dict = {}
    for f in files:
        if not f.exists():
            continue
        d = json.loads(f.read_text())
        if d.get("operator", "thesis") != operator:
            continue
        for r in d["runs"]:
            if variant_of(d, r) != want or solver_of(d, r) != solver:
                continue
            key = (r["scenario"], r["rho"], r["seed"])
            if key in runs and abs(runs[key]["rms"] - r["rms"]) > 1e-12:
                raise ValueError(f"{f.name}: run {key} disagrees with an earlier file "
                                 f"({r['rms']} vs {runs[key]['rms']})")
            runs[key] = r
    return list(runs.values())
