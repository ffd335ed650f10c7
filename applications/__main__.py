"""``python -m applications <chapter> [options]``: run one of the thesis' applications.

Each chapter's subpackage provides ``cli.add_arguments(parser)`` and ``cli.run(args) -> int``;
the chapters are imported only when chosen.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: chapter command -> (module with add_arguments/run, one-line help)
CHAPTERS = {
    "auv": ("applications.auv.cli", "chapter 5: micro AUV waypoint following, table 5.2"),
    "engine": ("applications.engine.cli", "chapter 6: engine cold start, tables 6.1 and 6.2"),
    "lane_change": (
        "applications.lane_change.cli",
        "chapter 7: ISO 3888-2 double lane change with UKF-SLAM",
    ),
}


def _available():
    out = {}
    for name, (mod, help_) in CHAPTERS.items():
        try:
            out[name] = (importlib.import_module(mod), help_)
        except ModuleNotFoundError as exc:
            if exc.name is None or not mod.startswith(exc.name):
                raise
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m applications", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="chapter", required=True)
    for name, (mod, help_) in _available().items():
        p = sub.add_parser(name, help=help_)
        mod.add_arguments(p)
        p.set_defaults(run=mod.run)
    args = parser.parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
