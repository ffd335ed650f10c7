"""``python -m applications lane_change [--json PATH] [--track FILE] [--lidar-range R] ...``

Drives the noise-free simulation of section 7.5.2 (ISO 3888-2 by default, or the cones of
``--track FILE``: one ``X Y`` per line, ``#`` comments) with UKF-SLAM in the loop, prints the
checks of issue 13 and writes everything to ``--json``: the cones, the landmark estimates after
each step, the true and estimated vehicle states at every controller sample, the plant trajectory
at every 10 ms step, the applied steering and acceleration, the reference, SQP iterations, solve
times and statuses.  Exit status 0 when the course is driven to ``X_end`` without a cone hit,
1 otherwise, 2 for a bad argument or cone file.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np

from invsets.errors import InvsetsError, ParameterError

from .controller import TUNING
from .experiment import X_END
from .experiment import run as run_loop
from .track import iso3888_2, load_cones

__all__ = ["add_arguments", "run", "format_checks"]


def add_arguments(parser) -> None:
    parser.add_argument("--json", metavar="PATH", help="write the run (traces included) to PATH")
    parser.add_argument(
        "--track", metavar="FILE", help="cone file (one 'X Y' per line); default ISO 3888-2"
    )
    parser.add_argument(
        "--mirrored", action="store_true", help="ISO 3888-2 with the offset lane at -Y"
    )
    parser.add_argument(
        "--lidar-range",
        type=float,
        default=200.0,
        metavar="R",
        help="LIDAR range in metres (table 7.1: 200; the experiment saw less)",
    )
    parser.add_argument(
        "--estimator",
        choices=["slam", "exact"],
        default="slam",
        help="slam: UKF-SLAM in the loop (default); exact: true state and exact cone map",
    )
    parser.add_argument(
        "--rate",
        type=float,
        default=TUNING["rate"],
        help="steering-rate bound per 0.1 s sample (default 0.0433, G7.1)",
    )
    parser.add_argument(
        "--alignment",
        choices=["previous", "shifted"],
        default="previous",
        help="rows of the previous plan used for the reference window (G7.10)",
    )
    parser.add_argument(
        "--solver",
        choices=["slsqp", "sqp"],
        default="sqp",
        help="NLP solver of rhsc_nonlinear (NLPSettings.solver): sqp, its SQP with DAQP "
        "subproblems (default, real time), or slsqp (scipy's SLSQP, the reference)",
    )
    parser.add_argument(
        "--noise-seed",
        type=int,
        default=None,
        metavar="SEED",
        help="measurement noise φ ~ N(0, Φ), ω ~ N(0, Ω) (G7.5) with this seed; "
        "default noise-free as in section 7.5.2",
    )
    parser.add_argument(
        "--x-end",
        type=float,
        default=None,
        help=f"stop when X reaches this (m; default {X_END:g}, 4 m past the last cone)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress display")


def format_checks(c: dict, rate: float) -> str:
    lines = [
        f"  steps {c['steps']}, X reached {c['X_final']:.2f} m",
        f"  |δ| max {c['max_abs_delta']:.4f} (bound 0.4333), |Δδ| max {c['max_rate']:.6f} (bound "
        f"{rate:g})",
        f"  rate bound active on {100 * c['rate_active_fraction']:.0f} % of the steps; a = 0 after "
        "X > 2 m: "
        f"{c['accel_zero_after_release']}",
        f"  cone hits (10 ms footprint) {c['cone_hits']}, min clearance {c['min_clearance']:.3f} m",
        f"  RMS e_Y over the course {c['rms_eY']:.4f} m (max {c['max_abs_eY']:.3f}), RMS e_ψ "
        f"{c['rms_epsi']:.4f} rad",
        f"  SQP iterations median {c['median_iterations']:.1f}, mean {c['mean_iterations']:.1f}, "
        f"max {c['max_iterations']}; statuses {c['statuses']}; fallbacks {c['n_fallbacks']}",
        f"  median solve {c['median_solve_ms']:.0f} ms, median step {c['median_step_ms']:.0f} ms "
        f"(Ts = 100 ms); speed at the last cone {c['speed_at_end']:.2f} m/s",
    ]
    if "landmarks_first_scan" in c:
        lines.append(
            f"  SLAM: first scan {c['landmarks_first_scan']} landmarks, {c['gates_first_scan']} "
            "gates, "
            f"{c['waypoints_first_scan']} waypoints; final {c['landmarks_final']} landmarks "
            f"(max error {c['landmark_error_max']:.4f} m), max vehicle error "
            f"{c['vehicle_error_max']:.4f} m, "
            f"covariance repairs {c['covariance_repairs']}"
        )
    return "\n".join(lines)


def run(args) -> int:
    try:
        track = load_cones(args.track) if args.track else iso3888_2(mirrored=args.mirrored)
        if args.track and args.mirrored:
            raise ParameterError(
                "--mirrored applies to the built-in ISO 3888-2 course, not to --track"
            )
        t0 = time.perf_counter()
        stream = sys.stderr

        def progress(k, X, res):
            stream.write(
                f"\rlane_change [{track.name}] step {k + 1:3d}  X = {X:6.2f} m  "
                f"δ = {float(res.u[0]):+.4f}  it {res.iterations:2d}  {res.status:<10s} "
                f"{time.perf_counter() - t0:5.1f} s"
            )
            stream.flush()

        res = run_loop(
            track,
            estimator=args.estimator,
            lidar_range=args.lidar_range,
            rate=args.rate,
            alignment=args.alignment,
            X_end=args.x_end,
            solver=args.solver,
            noise_seed=args.noise_seed,
            progress=None if args.no_progress else progress,
        )
    except (InvsetsError, OSError) as exc:
        print(f"\nlane_change: {exc}", file=sys.stderr)
        return 2
    if not args.no_progress:
        sys.stderr.write("\n")
    c = res.checks()
    print(
        f"{track.name}: {res.estimator}, LIDAR range {res.lidar_range:g} m, rate bound "
        f"{res.rate:g} rad/sample, "
        f"{res.wall_time:.1f} s"
    )
    print(format_checks(c, res.rate))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res.to_json(), fh, default=_plain)
        print(f"wrote {args.json}")
    return 0 if (c["reached_end"] and c["cone_hits"] == 0) else 1


def _plain(o):
    if isinstance(o, (np.integer, np.bool_)):
        return o.item()
    if isinstance(o, np.floating):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)
