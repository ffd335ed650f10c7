"""Tables 6.1 and 6.2: statistics of the tracking errors and of the solver, and the thesis' values.

Statistics (G6.10, [S]: the text does not define them; these reproduce its identities): for a
signal ``v_k``, ``k = 0 .. K-1``,

* tracking errors (table 6.1): average ``mean |e_k|``, standard deviation of the *signed* error
  ``std(e_k)`` (population, ``ddof = 0``), cumulative ``sum |e_k|`` -- a sum over samples, not a
  time integral ([D]: cumulative / average = 1876 in every row of both tables);
* solver features (table 6.2): average ``mean v_k``, ``std(v_k)``, cumulative ``sum v_k`` of the
  per-step CPU time [s] and iteration count.

The AFR row is the air-fuel ratio (6.6) against ``AFR^des``, not the controlled ``mdot_f``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from invsets.errors import DimensionError, NonFiniteError

__all__ = ["Stat", "statistics", "THESIS_6_1", "THESIS_6_2", "table_6_1", "table_6_2",
           "format_tables", "claims"]

#: [T] table 6.1: (signal, controller) -> (average absolute error, standard deviation, cumulative)
THESIS_6_1 = {
    ("engine speed", "MPC"): (0.2871, 2.3171, 538.57),
    ("engine speed", "RHSC"): (0.0765, 0.8850, 143.46),
    ("air-fuel ratio", "MPC"): (0.0641, 1.1278, 120.32),
    ("air-fuel ratio", "RHSC"): (0.0008, 0.0255, 1.6074),
    ("exhaust temperature", "MPC"): (10.971, 48.527, 20583.0),
    ("exhaust temperature", "RHSC"): (6.7075, 46.904, 12583.0),
}
#: [T] table 6.2 (NPSOL): (feature, controller) -> (average, standard deviation, cumulative)
THESIS_6_2 = {
    ("CPU time", "MPC"): (0.0027, 0.0001, 5.0765),
    ("CPU time", "RHSC"): (0.0018, 0.0003, 3.4470),
    ("iterations", "MPC"): (25.055, 1.7600, 47004.0),
    ("iterations", "RHSC"): (17.014, 6.1069, 31920.0),
}
SIGNALS = ("engine speed", "air-fuel ratio", "exhaust temperature")
FEATURES = ("CPU time", "iterations")


@dataclass(frozen=True)
class Stat:
    """One row: average, standard deviation, cumulative value and the number of samples."""

    average: float
    std: float
    cumulative: float
    samples: int


def statistics(v, *, absolute: bool) -> Stat:
    """Row statistics of a 1-D signal: ``absolute=True`` is table 6.1 (mean and sum of ``|v|``,
    std of the signed ``v``), ``False`` table 6.2 (mean, std and sum of ``v``)."""
    v = np.asarray(v, dtype=float)
    if v.ndim != 1 or v.size == 0:
        raise DimensionError(f"statistics: need a non-empty 1-D signal, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise NonFiniteError("statistics: the signal contains NaN or inf")
    a = np.abs(v) if absolute else v
    return Stat(float(np.mean(a)), float(np.std(v)), float(np.sum(a)), int(v.size))


def table_6_1(runs) -> dict:
    """``{(signal, controller): Stat}`` for ``runs`` = ``{"MPC": Run, "RHSC": Run}``."""
    out = {}
    for name, run in runs.items():
        for sig, e in run.errors().items():
            out[(sig, name)] = statistics(e, absolute=True)
    return out


def table_6_2(runs) -> dict:
    """``{(feature, controller): Stat}``: per-step solve time [s] and iterations."""
    out = {}
    for name, run in runs.items():
        out[("CPU time", name)] = statistics(run.solve_times, absolute=False)
        out[("iterations", name)] = statistics(run.iterations, absolute=False)
    return out


def _fmt(v):
    return f"{v:.4g}" if abs(v) < 1e5 else f"{v:.0f}"


def format_tables(t1: dict, t2: dict) -> str:
    """Both tables in the thesis' layout, thesis values beside the computed ones."""
    lines = []
    for title, tab, ref, keys, cols in (
            ("Table 6.1  tracking errors", t1, THESIS_6_1, SIGNALS,
             ("average |e|", "std", "cumulative")),
            ("Table 6.2  solver (thesis: NPSOL; here: rhsc_nonlinear's SQP with DAQP subproblems, "
             "CPU time = wall time per solve [s])",
             t2, THESIS_6_2, FEATURES, ("average", "std", "cumulative"))):
        lines.append(title)
        head = f"{'':22}{'':6}" + "".join(f"{c + ' thesis':>20}{c + ' here':>18}" for c in cols)
        lines.append(head)
        for k in keys:
            for c in ("MPC", "RHSC"):
                th, s = ref[(k, c)], tab[(k, c)]
                ours = (s.average, s.std, s.cumulative)
                lines.append(f"{k:22}{c:6}" + "".join(f"{_fmt(a):>20}{_fmt(b):>18}"
                                                      for a, b in zip(th, ours)))
        lines.append("")
    return "\n".join(lines)


def claims(t1: dict, t2: dict) -> list[tuple[str, float, float, bool]]:
    """The thesis' claims row by row: ``(claim, thesis ratio RHSC/MPC, computed ratio,
    reproduced)``; a claim "RHSC below MPC" is reproduced when the computed ratio is < 1."""
    rows = []
    for sig in SIGNALS:
        th = THESIS_6_1[(sig, "RHSC")][2] / THESIS_6_1[(sig, "MPC")][2]
        ours = t1[(sig, "RHSC")].cumulative / t1[(sig, "MPC")].cumulative
        rows.append((f"RHSC cumulative {sig} error < MPC's", th, ours, ours < 1.0))
    for feat, word in (("iterations", "mean iterations"), ("CPU time", "mean solve time")):
        th = THESIS_6_2[(feat, "RHSC")][0] / THESIS_6_2[(feat, "MPC")][0]
        ours = t2[(feat, "RHSC")].average / t2[(feat, "MPC")].average
        rows.append((f"RHSC {word} < MPC's", th, ours, ours < 1.0))
    return rows
