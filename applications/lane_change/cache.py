"""Regenerate the cached runs of ``results/``: ``python -m applications.lane_change.cache``.

The thesis harness (``thesis/lane_change.py``) and figures 7.5-7.8 read these files instead of
driving the course (see ``NOTES.md``); this module is the one way they are written, so that
every cached number comes from a command that anybody can rerun:

* ``results/iso3888_2.json`` and ``.txt`` -- the default course (SLAM in the loop, the default
  solver), i.e. ``python -m applications lane_change --json results/iso3888_2.json``;
* ``results/variants.json`` -- the ``checks()`` of each run of :data:`VARIANTS`, keyed by name,
  each with the command that produced it, and one ``<name>.txt`` with its printout.

``--only NAME ...`` reruns some of them (``main`` is the default course) and keeps the others.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import pathlib
import sys
import tempfile

from .. import __main__ as app_main

__all__ = ["VARIANTS", "RESULTS", "refresh", "main"]

RESULTS = pathlib.Path(__file__).resolve().parent / "results"

#: name -> arguments of ``python -m applications lane_change`` for the cached variants
VARIANTS = {
    "mirrored": ["--mirrored"],
    "range30": ["--lidar-range", "30"],
    "rate00433": ["--rate", "0.00433"],
    "exact_map": ["--estimator", "exact"],
    "shifted": ["--estimator", "exact", "--alignment", "shifted"],
    "slsqp": ["--solver", "slsqp"],
    "noise_seed0": ["--noise-seed", "0"],
}


def _run(args: list[str], json_path: pathlib.Path) -> tuple[int, str, dict]:
    """Run the CLI in this process; return its exit status, printout and JSON document."""
    out = io.StringIO()
    argv = ["lane_change", *args, "--no-progress", "--json", str(json_path)]
    with contextlib.redirect_stdout(out):
        status = app_main.main(argv)
    text = out.getvalue().replace(str(json_path), json_path.name)
    return status, text, json.loads(json_path.read_text())


def refresh(names=None, results: pathlib.Path = RESULTS, log=print) -> dict:
    """Rerun ``main`` and/or the variants ``names`` (default: all) into ``results``.

    Returns ``{name: exit status}``; a variant that is expected to fail (``rate00433``: the
    literal rate bound of the text hits cones) is cached like any other.
    """
    names = ["main", *VARIANTS] if names is None else list(names)
    unknown = sorted(set(names) - {"main", *VARIANTS})
    if unknown:
        raise SystemExit(f"unknown run(s) {unknown}; choose from main, {', '.join(VARIANTS)}")
    results.mkdir(parents=True, exist_ok=True)
    statuses = {}
    if "main" in names:
        log("lane_change cache: default course")
        status, text, _ = _run([], results / "iso3888_2.json")
        (results / "iso3888_2.txt").write_text(text)
        statuses["main"] = status
    vfile = results / "variants.json"
    variants = json.loads(vfile.read_text()) if vfile.exists() else {}
    variants = {k: v for k, v in variants.items() if k in VARIANTS}  # drop retired variants
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            if name == "main":
                continue
            log(f"lane_change cache: variant {name} ({' '.join(VARIANTS[name])})")
            status, text, doc = _run(VARIANTS[name], pathlib.Path(tmp) / f"{name}.json")
            (results / f"{name}.txt").write_text(text)
            checks = dict(doc["checks"])
            checks.update(
                estimator=doc["estimator"],
                lidar_range=doc["lidar_range"],
                rate_bound=doc["rate_bound"],
                track=doc["track"],
                command=" ".join(["python -m applications lane_change", *VARIANTS[name]]),
            )
            variants[name] = checks
            statuses[name] = status
    vfile.write_text(json.dumps({k: variants[k] for k in VARIANTS if k in variants}, indent=1))
    return statuses


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m applications.lane_change.cache",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="+", metavar="NAME",
                    help=f"rerun only these: main, {', '.join(VARIANTS)}")
    args = ap.parse_args(argv)
    for name, status in refresh(args.only, log=lambda s: print(s, file=sys.stderr)).items():
        print(f"{name}: exit status {status}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
