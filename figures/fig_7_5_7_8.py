"""Thesis figures 7.5-7.8: the noise-free ISO 3888-2 simulation with UKF-SLAM in the loop.

* 7.5 -- map snapshots at ``X ≈ -9, 19, 65 m``: exact cones (black squares), estimated cones
  (red crosses) with covariance ellipses (red), waypoints (black circles) and path (black),
  vehicle (blue cross) with its uncertainty ellipse (blue); 3σ ellipses to scale (those of the
  noise-free filter shrink to millimetres, each panel's title gives the largest semi-axes);
* 7.6 -- commanded steering, residual cost after optimisation, SQP iterations over time;
* 7.7 -- desired path from the true cones (black) and the driven path (magenta, 10 ms plant);
* 7.8 -- position error ``Y - Y^des`` and yaw error ``ψ - ψ^des`` over time (against the path
  the controller used at each sample; the jumps are the corners of the piecewise-affine path).

Drawn from the cached run ``applications/lane_change/results/iso3888_2.json`` (written by
``python -m applications lane_change --json ...``), or from a live run with ``live=True``::

    .venv/bin/python -m figures.fig_7_5_7_8 [OUTDIR]
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from figures import _style

CACHE = (
    Path(__file__).resolve().parent.parent
    / "applications"
    / "lane_change"
    / "results"
    / "iso3888_2.json"
)
SNAPSHOTS = (-9.0, 19.0, 65.0)
ELLIPSE_SCALE = 1.0  # 3σ ellipses drawn to scale


def load(path=CACHE) -> dict:
    return json.loads(Path(path).read_text())


def _live() -> dict:
    from applications.lane_change import cli, experiment

    return json.loads(json.dumps(experiment.run().to_json(), default=cli._plain))


def _ellipse(ax, centre, cov, color, scale=ELLIPSE_SCALE, **kw):
    w, V = np.linalg.eigh(0.5 * (np.asarray(cov) + np.asarray(cov).T))
    w = np.maximum(w, 0.0)
    t = np.linspace(0, 2 * np.pi, 60)
    pts = (V @ (3.0 * scale * np.sqrt(w)[:, None] * np.vstack([np.cos(t), np.sin(t)]))).T + centre
    ax.plot(pts[:, 0], pts[:, 1], "-", color=color, lw=0.8, **kw)


def _path_line(wps, x_lo=-12.0, x_hi=66.0):
    wps = np.asarray(wps).reshape(-1, 2)
    if len(wps) == 0:
        return np.zeros((0, 2))
    xs = np.concatenate([[min(x_lo, wps[0, 0])], wps[:, 0], [max(x_hi, wps[-1, 0])]])
    ys = np.concatenate([[wps[0, 1]], wps[:, 1], [wps[-1, 1]]])
    return np.column_stack([xs, ys])


def fig_7_5(d, outdir) -> Path:
    cones = np.asarray(d["cones"])
    xt = np.asarray(d["x_true"])
    xh = np.asarray(d["x_hat"])
    fig, axes = _style.plt.subplots(3, 1, figsize=(10, 8.5), sharex=True)
    for ax, Xs in zip(axes, SNAPSHOTS, strict=True):
        k = int(np.argmin(np.abs(xh[:, 0] - Xs)))
        lm = np.asarray(d["landmarks"][k]).reshape(-1, 2)
        lc = np.asarray(d["landmark_cov"][k]).reshape(-1, 2, 2)
        ax.plot(cones[:, 0], cones[:, 1], "s", color="k", ms=5, mfc="none", label="exact cones")
        ax.plot(lm[:, 0], lm[:, 1], "x", color=_style.RED, ms=6, label="estimated cones")
        for m, P in zip(lm, lc, strict=True):
            _ellipse(ax, m, P, _style.RED)
        wp = np.asarray(d["waypoints"][k]).reshape(-1, 2)
        line = _path_line(wp)
        ax.plot(line[:, 0], line[:, 1], "-", color="k", lw=1.0, label="path")
        ax.plot(wp[:, 0], wp[:, 1], "o", color="k", ms=4, mfc="none", label="waypoints")
        ax.plot(xh[k, 0], xh[k, 1], "x", color=_style.BLUE, ms=9, mew=2, label="vehicle estimate")
        _ellipse(ax, xh[k, :2], d["vehicle_cov"][k], _style.BLUE)
        ax.plot(xt[: k + 1, 0], xt[: k + 1, 1], ":", color=_style.BLUE, lw=0.8)
        ax.set_ylabel(r"$Y_O$ [m]")
        big = 3 * np.sqrt(max(float(np.linalg.eigvalsh(P).max()) for P in lc)) if len(lc) else 0.0
        veh = 3 * np.sqrt(float(np.linalg.eigvalsh(np.asarray(d["vehicle_cov"][k])).max()))
        ax.set_title(
            f"X ≈ {xh[k, 0]:.1f} m (step {k}): {len(lm)} landmarks, {len(wp)} waypoints; largest "
            "3σ "
            f"semi-axis: cones {100 * big:.1f} cm, vehicle {100 * veh:.1f} cm",
            fontsize=9,
        )
        ax.set_xlim(-12, 67)
        ax.set_ylim(-3, 7)
    axes[-1].set_xlabel(r"$X_O$ [m]")
    axes[0].legend(loc="upper left", fontsize=7, ncol=3)
    fig.suptitle("Figure 7.5: UKF-SLAM map snapshots (noise-free; 3σ ellipses to scale)")
    fig.tight_layout()
    return _style.save(fig, outdir, "fig_7_5.png")


def fig_7_6(d, outdir) -> Path:
    t = np.asarray(d["t"])[: len(d["delta"])]
    fig, ax = _style.plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    delta = np.asarray(d["delta"])
    rate = np.abs(np.diff(np.concatenate([[0.0], delta])))
    active = rate >= d["rate_bound"] - 1e-6
    ax[0].step(t, delta, where="post", color=_style.BLUE, lw=1.2, label=r"$\delta$")
    ax[0].plot(
        t[active],
        delta[active],
        ".",
        color=_style.RED,
        ms=5,
        label=f"rate bound active ({active.sum()} of {len(t)} steps)",
    )
    ax[0].set_ylabel(r"$\delta$ [rad]")
    ax[0].legend(fontsize=8, loc="lower left")
    cost = np.asarray(d["cost"])
    ax[1].semilogy(t, np.maximum(cost, 1e-16), color=_style.BLUE, lw=1.2)
    ax[1].set_ylabel("residual cost")
    it = np.asarray(d["iterations"])
    ax[2].step(t, it, where="post", color=_style.BLUE, lw=1.2)
    ax[2].axhline(10, color=_style.DARK_GRAY, ls="--", lw=0.8)
    ax[2].set_ylabel(f"SQP iterations\n(median {np.median(it):g})")
    ax[2].set_xlabel("time [s]")
    ax[0].set_title("Figure 7.6: steering, residual cost and SQP iterations (noise-free)")
    fig.tight_layout()
    return _style.save(fig, outdir, "fig_7_6.png")


def fig_7_7(d, outdir) -> Path:
    from applications.lane_change.track import PiecewiseAffinePath, detect_gates

    cones = np.asarray(d["cones"])
    trace = np.asarray(d["plant_trace"])
    wp = detect_gates(cones)[1]
    path = PiecewiseAffinePath(wp)
    X = np.linspace(-12, 67, 800)
    fig, ax = _style.plt.subplots(figsize=(10, 3.6))
    ax.plot(cones[:, 0], cones[:, 1], "s", color="k", ms=4, mfc="none", label="cones")
    ax.plot(X, path.y(X), "-", color="k", lw=1.0, label="desired path (true cones)")
    ax.plot(trace[:, 0], trace[:, 1], "-", color=_style.MAGENTA, lw=1.4, label="driven path (COG)")
    ax.set_xlabel(r"$X_O$ [m]")
    ax.set_ylabel(r"$Y_O$ [m]")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title("Figure 7.7: desired and driven path (noise-free)")
    fig.tight_layout()
    return _style.save(fig, outdir, "fig_7_7.png")


def fig_7_8(d, outdir) -> Path:
    xt = np.asarray(d["x_true"])[: len(d["delta"])]
    t = np.asarray(d["t"])[: len(d["delta"])]
    eY = xt[:, 1] - np.asarray(d["y_des"])
    ep = xt[:, 2] - np.asarray(d["psi_des"])
    fig, ax = _style.plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    ax[0].plot(t, eY, ".-", color=_style.BLUE, lw=1.0, ms=3)
    ax[0].set_ylabel(r"$e_Y$ [m]")
    ax[1].plot(t, ep, ".-", color=_style.BLUE, lw=1.0, ms=3)
    ax[1].set_ylabel(r"$e_\psi$ [rad]")
    ax[1].set_xlabel("time [s]")
    ax[0].set_title("Figure 7.8: position and yaw tracking errors (noise-free)")
    fig.tight_layout()
    return _style.save(fig, outdir, "fig_7_8.png")


def make(outdir=_style.HERE, data=None, live: bool = False) -> list[Path]:
    """Write ``fig_7_5.png`` .. ``fig_7_8.png`` into ``outdir`` (from the cache unless ``data``
    or ``live`` is given)."""
    d = data if data is not None else (_live() if live else load())
    return [fig_7_5(d, outdir), fig_7_6(d, outdir), fig_7_7(d, outdir), fig_7_8(d, outdir)]


if __name__ == "__main__":
    _style.main(make)
