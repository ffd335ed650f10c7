"""Chapter 6 benchmark: per-step solve time and SLSQP iterations of RHSC (6.23) and the
delta-input MPC (6.25) over the 1876-step cold-start run, from the JSON written by
``python -m applications engine --json PATH``.

    .venv/bin/python -m applications engine --json /tmp/engine.json
    .venv/bin/python benchmarks/engine.py /tmp/engine.json     # writes benchmarks/results/engine.md

The two closed loops run in two processes on the two cores, so the times are measured with the
other controller running beside; other load on the machine is reported (load average).
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parent / "results" / "engine.md"


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    data = json.loads(Path(argv[0]).read_text())
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    lines = ["# Engine cold start (chapter 6): per-step solve time and iterations", "",
             f"From `python -m applications engine --json` (commit {commit}), "
             f"written {datetime.now(timezone.utc).isoformat(timespec='seconds')} on "
             f"{platform.processor() or platform.machine()}, nproc {os.cpu_count()}, load average "
             f"{' '.join(f'{v:.2f}' for v in os.getloadavg())}.  Times in ms; SLSQP, N = 4, "
             "analytic Jacobians, sample time 16 ms.", "",
             "| controller | steps | solve median | solve p95 | solve mean | iterations median | "
             "iterations mean | iterations max | solved (not fallback) | median < 16 ms |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name in ("RHSC", "MPC"):
        r = data["runs"][name]
        st = 1e3 * np.array(r["solve_times"])
        it = np.array(r["iterations"])
        solved = 1.0 - float(np.mean(r["fallbacks"]))
        lines.append(f"| {name} | {st.size} | {np.median(st):.2f} | {np.percentile(st, 95):.2f} | "
                     f"{st.mean():.2f} | {np.median(it):.0f} | {it.mean():.2f} | {it.max():.0f} | "
                     f"{100 * solved:.2f} % | {'yes' if np.median(st) < 16 else 'no'} |")
    OUT.write_text("\n".join(lines) + "\n")
    print(OUT.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
