"""Shared style and entry point of the thesis figures (colours named after the thesis' captions).

* the colours below and the matplotlib settings every figure is drawn with (Agg backend);
* :func:`save` -- write a figure into an output directory;
* :func:`main` -- the one entry convention: every figure module has ``make(outdir)`` returning
  the path (or list of paths) it wrote, and ends with
  ``if __name__ == "__main__": _style.main(make)``, so that
  ``.venv/bin/python -m figures.fig_4_1 [OUTDIR]`` writes into ``OUTDIR`` (default: this folder).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["HERE", "plt", "save", "main", "LIGHT_GRAY", "DARK_GRAY", "LIGHT_CYAN", "CYAN",
           "DARK_CYAN", "BLUE", "RED", "MAGENTA"]

HERE = Path(__file__).resolve().parent  # the default output directory

LIGHT_GRAY = "#d9d9d9"
DARK_GRAY = "#7f7f7f"
LIGHT_CYAN = "#bfeff5"
CYAN = "#35c7dc"
DARK_CYAN = "#0f8c9c"
BLUE = "#1f4fbf"
RED = "#e8463a"
MAGENTA = "#d633b8"

plt.rcParams.update({
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "savefig.dpi": 150,
    "figure.dpi": 100,
})


def save(fig, outdir, name, *, dpi=None, bbox="tight") -> Path:
    """Write ``fig`` to ``outdir/name`` (creating ``outdir``), close it and return the path.

    ``dpi`` defaults to ``savefig.dpi`` (150); ``bbox=None`` keeps the figure's own size
    (for figures laid out with ``fig.tight_layout()``).
    """
    out = Path(outdir) / name
    out.parent.mkdir(parents=True, exist_ok=True)
    kwargs = {} if dpi is None else {"dpi": dpi}
    fig.savefig(out, bbox_inches=bbox, **kwargs)
    plt.close(fig)
    return out


def axes_3d(ax, zlabel, *, elev, azim) -> None:
    """The 3-D axes of figures 4.1 and 4.5: ticks every 0.5 (every 0.25 made the x1/x2 labels
    run into each other; x2 starts at -0.5 so that its label does not touch x1's 1.0 at the
    shared corner), labels padded off the ticks, an upright z label, and the box zoomed out so
    that the z label is not clipped."""
    import numpy as np

    ax.set_xticks(np.linspace(-1, 1, 5))
    ax.set_yticks(np.linspace(-0.5, 1, 4))
    ax.set_zticks(np.linspace(-1, 1, 5))
    ax.tick_params(labelsize=8, pad=1)
    ax.set_xlabel("$x_1$", labelpad=4)
    ax.set_ylabel("$x_2$", labelpad=4)
    ax.zaxis.set_rotate_label(False)  # upright, like x1 and x2
    ax.set_zlabel(zlabel, labelpad=2, rotation=0)
    ax.set_box_aspect(None, zoom=0.88)
    ax.view_init(elev=elev, azim=azim)


def main(make, argv=None) -> None:
    """Command line of a figure module: ``[OUTDIR]`` (default ``figures/``); print what it wrote."""
    module = sys.modules.get(make.__module__)
    parser = argparse.ArgumentParser(description=getattr(module, "__doc__", None),
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("outdir", nargs="?", default=HERE, type=Path,
                        help="output directory (default: the figures/ folder)")
    args = parser.parse_args(argv)
    written = make(args.outdir)
    for path in [written] if isinstance(written, (str, Path)) else written:
        print(f"wrote {path}")
