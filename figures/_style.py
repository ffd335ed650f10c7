"""Shared style of the thesis figures (colours named after the thesis' captions)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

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


def save(fig, outdir, name):
    from pathlib import Path

    out = Path(outdir) / name
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, bbox_inches="tight")
    plt.close(fig)
    return out
