"""Command line of the toolkit.

``python -m invsets compute SYSTEM.toml [--out DIR] [--quiet]``
    Computes 𝒯, 𝒮 = proj_x 𝒯, 𝒮̄ and 𝒳ˢˢ for your own linear system described
    in a TOML or JSON file (see ``docs/cli.md``), saves them with
    ``Polytope.save`` and draws a figure.  A progress line per set goes to
    standard error unless ``--quiet`` (alias ``--no-progress``).
``python -m invsets demo``
    Builds a few polytopes, prints their counts and writes ``figures/demo.png``.

The main job, the thesis reproduction, is not part of the library: it is the ``thesis/``
package at the repository root, run there as ``python -m thesis`` (or ``./run.sh``).
``python -m invsets thesis`` only says so, with exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _demo(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from invsets import Polytope

    hexagon = Polytope.from_vertices(
        [[np.cos(t), np.sin(t)] for t in np.linspace(0, 2 * np.pi, 6, endpoint=False)]
    )
    box = Polytope.box([-1, -0.5], [1, 0.5])
    cube = Polytope.box([-1, -1, -1], [1, 1, 1])
    octa = Polytope.from_vertices(np.vstack([np.eye(3), -np.eye(3)]))
    sets = {
        "hexagon (V)": hexagon,
        "box 2x1": box,
        "hexagon + box (Minkowski)": hexagon + box,
        "hexagon - 0.2*box (Pontryagin)": hexagon - 0.2 * box,
        "hexagon & box": hexagon & box,
        "cube": cube,
        "cross-polytope": octa,
        "cube rotated and projected": (cube.affine_map(_rotation())).project([0, 1]),
    }
    print(f"{'set':34s} {'n':>2s} {'dim':>3s} {'facets':>6s} {'vertices':>8s} {'volume':>9s}")
    for name, P in sets.items():
        print(f"{name:34s} {P.n:2d} {P.dim:3d} {P.n_facets:6d} {P.n_vertices:8d} {P.volume():9.4f}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig = plt.figure(figsize=(10, 4.5))
    ax = fig.add_subplot(1, 2, 1)
    (hexagon + box).plot(ax, facecolor="#bfe9ee", label="hexagon ⊕ box")
    hexagon.plot(ax, facecolor="#5bc0de", label="hexagon")
    (hexagon & box).plot(ax, facecolor="#1f5f99", label="hexagon ∩ box")
    (hexagon - 0.2 * box).plot(ax, facecolor="none", edgecolor="crimson", linewidth=1.5,
                               label="hexagon ⊖ 0.2·box")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title("2-D operations")
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    cube.plot(ax3, facecolor="#bfe9ee", alpha=0.25)
    octa.plot(ax3, facecolor="#1f5f99", alpha=0.8)
    ax3.set_title("cube and cross-polytope")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


def _rotation():
    import numpy as np

    a, b = 0.4, 0.7
    Rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    Rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    return Rz @ Rx


MOVED = ("python -m invsets thesis has moved: run `python -m thesis [--figdir DIR]` from the "
         "repository root (or ./run.sh)")


def _thesis_moved() -> int:
    print(MOVED, file=sys.stderr)
    return 2


def _compute(args) -> int:
    from invsets.cli import compute_from_file

    return compute_from_file(args.system, args.out, progress=not args.quiet)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m invsets", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("thesis", help="moved: run `python -m thesis` from the repository root")
    p = sub.add_parser("compute", help="sets for your own system given in a TOML/JSON file")
    p.add_argument("system", help="path to a .toml or .json system description")
    p.add_argument("--out", default="invsets_out", help="output directory (default: invsets_out)")
    p.add_argument("-q", "--quiet", "--no-progress", dest="quiet", action="store_true",
                   help="no progress lines on standard error (the printout and files are the same)")
    p.set_defaults(func=_compute)
    p = sub.add_parser("demo", help="build a few polytopes, print counts, write a figure")
    p.add_argument("--out", default="figures/demo.png")
    p.set_defaults(func=_demo)
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["thesis"]:  # whatever follows (--figdir DIR, ...)
        return _thesis_moved()
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
