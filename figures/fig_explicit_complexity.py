"""Complexity of explicit RHSC (4.23) against explicit tracking MPC (2.27) (thesis section 8.3).

Panels: (a) critical regions against the horizon N, (b) mpQP solve time (a cross: the run was
stopped by its time limit, the count is a lower bound), (c) evaluation time of the explicit law
against the online lean DAQP evaluator (complete partitions only), all read from the table of
``benchmarks/results/explicit.md`` (run ``benchmarks/explicit.py`` first); (d) a slice of the
partition of explicit (4.23), SISO example, N = 5, through ``c = T r = 0.5`` (computed live,
about a second), coloured by the input.

Usage, from the repository root: ``.venv/bin/python -m figures.fig_explicit_complexity [OUTDIR]``
writes ``fig_explicit_complexity.png`` (default: into ``figures/``).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from figures import _style
from figures._style import plt

TABLE = Path(__file__).resolve().parent.parent / "benchmarks" / "results" / "explicit.md"


def read_table(path=TABLE):
    """Rows of part 2 of ``explicit.md`` as dicts (example, N, problem, regions, status, time,
    evaluate and DAQP times in µs)."""
    rows = []
    part2 = False
    for line in Path(path).read_text().splitlines():
        if line.startswith("## 2."):
            part2 = True
        if not part2 or not line.startswith("| ") or line.startswith("| example"):
            continue
        c = [t.strip() for t in line.strip("|").split("|")]
        if len(c) < 12:
            continue
        num = lambda s: float(re.findall(r"[-+0-9.e]+", s)[0])  # noqa: E731
        rows.append(dict(example=c[0], N=int(c[1]), problem=c[2], regions=int(c[5]),
                         status=c[7], time=num(c[8]), evaluate=num(c[9]), daqp=num(c[10])))
    return rows


def make(outdir=_style.HERE) -> Path:
    rows = read_table()
    fig, axes = plt.subplots(2, 2, figsize=(10.5, 8.0))
    (a, b), (c, d) = axes
    styles = {("SISO", "(4.23)"): (_style.BLUE, "o-"), ("SISO", "(2.27)"): (_style.RED, "s-"),
              ("MIMO", "(4.23)"): (_style.DARK_CYAN, "o--"), ("MIMO", "(2.27)"): (_style.MAGENTA, "s--")}
    for (ex, prob), (col, ls) in styles.items():
        sel = sorted((r for r in rows if r["example"] == ex and r["problem"] == prob),
                     key=lambda r: r["N"])
        if not sel:
            continue
        N = [r["N"] for r in sel]
        lab = f"{ex} {prob} {'RHSC' if prob == '(4.23)' else 'MPC'}"
        a.semilogy(N, [r["regions"] for r in sel], ls, color=col, label=lab)
        b.semilogy(N, [r["time"] for r in sel], ls, color=col, label=lab)
        full = [r for r in sel if r["status"] == "complete"]  # else uncovered θ go online
        if full:
            c.plot([r["N"] for r in full], [r["evaluate"] for r in full], ls, color=col,
                   label=lab + " explicit")
            c.plot([r["N"] for r in full], [r["daqp"] for r in full], ":", color=col,
                   marker=ls[0], alpha=0.6, label=lab + " online DAQP")
        for r in sel:  # a run stopped by a limit: open marker
            if r["status"] != "complete":
                a.plot(r["N"], r["regions"], "x", color="black", ms=9)
                b.plot(r["N"], r["time"], "x", color="black", ms=9)
    a.set(xlabel="horizon N", ylabel="critical regions", title="(a) regions (x: stopped by a limit)")
    b.set(xlabel="horizon N", ylabel="mpQP time [s]", title="(b) offline: mpQP solve time")
    c.set(xlabel="horizon N", ylabel="median time per call [µs]",
          title="(c) online: explicit evaluate vs DAQP (complete partitions)")
    c.set_yscale("log")
    for ax in (a, b):
        ax.legend(fontsize=7)
    c.legend(fontsize=6, ncol=2)
    # (d) a slice of the partition of explicit (4.23), SISO, N = 5
    from invsets import examples
    from rhsc_linear import TrackingRHSC
    from rhsc_linear.explicit import explicit

    ex = examples.siso()
    e = explicit(TrackingRHSC(ex.design, ex.X, ex.U, 5))
    c_half = float(e.parameter(np.zeros(2), np.array([0.5]))[2])
    e.plot_slice(d, dims=(0, 1), fixed=[c_half])
    d.set_title(f"(d) explicit (4.23), SISO, N = 5: {e.n_regions} regions;\n"
                f"slice c = T r = {c_half:.2f} (r = 0.5), colour = u(k)", fontsize=9)
    fig.tight_layout()
    return _style.save(fig, outdir, "fig_explicit_complexity.png")


if __name__ == "__main__":
    _style.main(make)
