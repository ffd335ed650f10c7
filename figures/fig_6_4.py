"""Thesis figure 6.4: solver exit flags, iterations and CPU time per step.

"Solver exit flags, required number of NPSOL SQP iterations, and CPU execution time" of MPC
(blue) and RHSC (red); here rhsc_nonlinear's SQP with DAQP subproblems (G6.9, [S]), whose
status codes are SLSQP's, with its statuses mapped to NPSOL-like flags
(:data:`FLAGS`: 0 optimal, 4 iteration limit as in the thesis; the others are ours) and the wall
time of each solve.  ``.venv/bin/python -m figures.fig_6_4 [OUTDIR]``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from figures import _style, fig_6_2

#: [S] status -> flag: 0 and 4 as NPSOL's inform (no warning, iteration limit); the rest ours
FLAGS = {"optimal": 0, "suboptimal": 1, "infeasible": 2, "iteration_limit": 4, "time_limit": 4,
         "solver_failure": 6}


def make(outdir=_style.HERE, runs=None) -> Path:
    """Write ``fig_6_4.png`` into ``outdir``."""
    runs = fig_6_2.run() if runs is None else runs
    fig, ax = _style.plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for name, color, ls in (("MPC", _style.BLUE, "-"), ("RHSC", _style.RED, "--")):
        r = runs[name]
        flags = np.array([FLAGS[s] for s in r.statuses])
        ax[0].step(r.t, flags, ls, color=color, lw=1.2, where="post", label=name)
        ax[1].plot(r.t, r.iterations, ls, color=color, lw=1.0, label=name)
        ax[2].plot(r.t, 1e3 * r.solve_times, ls, color=color, lw=0.8, label=name)
    ax[0].set_ylabel("exit flag")
    ax[0].set_yticks(sorted(set(FLAGS.values())))
    ax[1].set_ylabel("SQP iterations")
    ax[2].set_ylabel("solve time [ms]")
    ax[2].set_yscale("log")
    ax[2].set_xlabel("time [s]")
    ax[0].legend(loc="upper right", fontsize=8)
    ax[0].set_title("Figure 6.4: solver exit flags, iterations and solve time (SQP, DAQP subproblems)")
    fig.tight_layout()
    return _style.save(fig, outdir, "fig_6_4.png")


if __name__ == "__main__":
    _style.main(make)
