"""``python -m thesis [--figdir DIR]``: the main job (``./run.sh``).

Computes every set and closed loop of the thesis' examples (sections 3.5, 4.4.1, 4.4.2),
prints one progress line per part, the table "quantity · thesis · computed · ✓/✗" and a
summary, and writes the figures into ``DIR`` (default ``figures/``).

Exit status: 0 if every check agrees, 1 if a check disagrees (✗), 2 if ``DIR`` cannot be
created or written (checked first, before any computation, with one line on standard error).
Claims of the application chapters that the substitute scenarios do not reproduce are marked ≠
and counted in the summary without failing the job (:class:`thesis.report.Row`).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

# only the standard library at import: the --figdir check must answer at once


def check_figdir(figdir) -> str | None:
    """Create ``figdir`` if needed and write a file into it: why that fails, or ``None``."""
    path = Path(figdir)
    if path.exists() and not path.is_dir():
        return "it is a file, not a directory"
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".thesis-check-"):
            pass
    except OSError as exc:
        return exc.strerror or str(exc)
    return None


def default_parts():
    """``[(name, thesis_rows), ...]`` of the three parts (imported only now: they are heavy)."""
    from thesis import linear, nonlinear, sets

    from thesis import engine

    from thesis import auv

    from thesis import lane_change

    return [("thesis.sets", sets.thesis_rows), ("thesis.linear", linear.thesis_rows),
            ("thesis.nonlinear", nonlinear.thesis_rows),
            ("thesis.engine", engine.thesis_rows),
            ("thesis.auv", auv.thesis_rows),
            ("thesis.lane_change", lane_change.thesis_rows)]


def main(argv=None, parts=None) -> int:
    """Run the harness; ``parts`` (a list of ``(name, thesis_rows)``) replaces the three parts."""
    parser = argparse.ArgumentParser(prog="python -m thesis", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--figdir", default="figures",
                        help="directory the figures are written to (default: figures)")
    args = parser.parse_args(argv)
    reason = check_figdir(args.figdir)
    if reason is not None:
        print(f"thesis: cannot write figures to {args.figdir}: {reason}", file=sys.stderr)
        return 2

    from thesis.report import format_table

    t0 = time.perf_counter()
    rows = []
    for name, thesis_rows in default_parts() if parts is None else parts:
        t = time.perf_counter()
        rows += thesis_rows(args.figdir)
        print(f"{name}: {time.perf_counter() - t:.1f} s", flush=True)
    print()
    print(format_table(rows))
    checks = [r for r in rows if not r.claim]
    claims = [r for r in rows if r.claim]
    bad = [r for r in checks if not r.ok]
    summary = f"\n{len(checks) - len(bad)} of {len(checks)} rows agree"
    if claims:
        summary += (f"; {sum(r.ok for r in claims)} of {len(claims)} claims of the application "
                    "chapters reproduced with the substitute scenarios (≠: not reproduced, see "
                    "applications/*/NOTES.md)")
    print(f"{summary}; figures in {args.figdir}/; {time.perf_counter() - t0:.0f} s in all")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
