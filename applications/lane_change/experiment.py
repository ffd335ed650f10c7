"""The closed loop of section 7.5.2: ISO 3888-2 with SLAM, path generation, RHSC and speed loop.

Each controller sample ``k`` (``Ts = 0.1 s``), through the hooks of :func:`rhsc_core.simulate`:

1. ``measure(x, k)``: the LIDAR scan of the true pose (G7.8) and the UKF-SLAM pass of
   algorithm 5 (prediction with ``u_{k-1}``, vehicle update with ``y = x``, LIDAR returns);
   the estimate ``x̂_k`` goes to the controller.  ``estimator="exact"`` skips the SLAM: the
   controller sees the true state and the exact cone map (the "no SLAM" loop of issue 13);
2. gates and waypoints from the current map (G7.9), the piecewise-affine path, and
   ``reference(k, x̂, previous)``: the reference sequence (7.24) from the previous plan (G7.10);
3. the RHSC step (7.25)/(7.26) at ``x̂_k`` with ``δ_{k-1}``;
4. the plant: the speed loop's ``a_k`` (7.51) at ``x̂_k``, then RK4 at 10 ms over ``Ts`` with
   ``[a_k, δ_k]`` held.

The run starts at ``X₀ = -10 m`` at 10 m/s (G7.4) and stops when ``X`` reaches ``X_end = 65 m``
(for another cone file: 10 m before its first cone, on its first waypoint's ``Y``, and 4 m after
its last cone)
(a hook raises, :func:`simulate` hands back the steps done; at most ``max_steps``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from invsets.errors import ParameterError
from rhsc_core import simulate
from rhsc_nonlinear import NLPSettings

from .controller import TUNING, SpeedLoop, build_controller
from .estimation import NOISE, UKFSLAM
from .model import RK4Plant, VehicleParameters, euler_step
from .track import (
    PiecewiseAffinePath,
    Track,
    cone_hits,
    detect_gates,
    iso3888_2,
    lidar_scan,
    reference_window,
)

__all__ = ["X0", "X_END", "RunResult", "LaneChangeLoop", "run", "rms_tracking"]

X0 = np.array([-10.0, 0.0, 0.0, 0.0, 10.0, 0.0])  # G7.4
X_END = 65.0
MAX_STEPS = 200


class _Finished(Exception):
    """Raised by the measurement hook when the car has passed ``X_end``."""


@dataclass
class RunResult:
    """One closed loop (see :meth:`to_json` for the fields written by the CLI)."""

    track: Track
    estimator: str
    lidar_range: float
    rate: float
    t: np.ndarray
    x: np.ndarray  # true states at the controller samples (steps + 1 rows)
    x_hat: np.ndarray  # estimates the controller saw (steps rows)
    trace: np.ndarray  # plant states at every 10 ms step (10 steps + 1 rows)
    delta: np.ndarray  # applied steering (steps)
    accel: np.ndarray  # applied a (steps)
    reference: np.ndarray  # r_k = Y^des + η ψ^des used at each step
    y_des: np.ndarray  # Y^des(X̂_k) and ψ^des(X̂_k) of the path used at each step
    psi_des: np.ndarray
    cost: np.ndarray
    iterations: np.ndarray
    solve_times: np.ndarray
    step_times: np.ndarray
    statuses: list
    fallbacks: np.ndarray
    landmarks: list  # per step: the map's landmark estimates (rows X, Y)
    landmark_cov: list  # per step: 2×2 covariances of the landmarks
    vehicle_cov: np.ndarray  # per step: 2×2 covariance of the position estimate
    n_gates: np.ndarray
    waypoints: list
    repairs: int = 0
    wall_time: float = 0.0
    extra: dict = field(default_factory=dict)
    X_end: float = X_END
    release_X: float = TUNING["release_X"]

    @property
    def steps(self) -> int:
        return len(self.delta)

    def rate_active(self, tol: float = 1e-6) -> np.ndarray:
        """Steps where ``|δ_k - δ_{k-1}|`` is at the rate bound (``δ_{-1} = 0``)."""
        d = np.abs(np.diff(np.concatenate([[0.0], self.delta])))
        return d >= self.rate - tol

    def checks(self) -> dict:
        """The closed-loop numbers of issue 13's "Done when"."""
        path = self.track.path()
        hits, clearance = cone_hits(self.trace, self.track.cones)
        lo, hi = float(self.track.cones[:, 0].min()), float(self.track.length)
        rms_y, rms_psi, max_y = rms_tracking(self.trace, path, lo, hi)
        d = np.abs(np.diff(np.concatenate([[0.0], self.delta])))
        released = self.x[:-1, 0] > self.release_X
        out = dict(
            steps=self.steps,
            X_final=float(self.x[-1, 0]),
            reached_end=bool(self.x[-1, 0] >= self.X_end),
            max_abs_delta=float(np.max(np.abs(self.delta))),
            max_rate=float(d.max()),
            rate_active_fraction=float(np.mean(self.rate_active())),
            accel_zero_after_release=bool(np.all(self.accel[released] == 0.0)),
            cone_hits=len(hits),
            min_clearance=clearance,
            rms_eY=rms_y,
            max_abs_eY=max_y,
            rms_epsi=rms_psi,
            median_iterations=float(np.median(self.iterations)),
            mean_iterations=float(np.mean(self.iterations)),
            max_iterations=int(np.max(self.iterations)),
            n_fallbacks=int(np.sum(self.fallbacks)),
            statuses={s: self.statuses.count(s) for s in sorted(set(self.statuses))},
            median_solve_ms=float(1e3 * np.median(self.solve_times)),
            median_step_ms=float(1e3 * np.nanmedian(self.step_times)),
            speed_at_end=float(np.interp(hi, self.trace[:, 0], self.trace[:, 4])),
        )
        if self.estimator == "slam":
            cones = self.track.cones
            final = np.asarray(self.landmarks[-1])
            out["landmarks_first_scan"] = len(self.landmarks[0])
            out["gates_first_scan"] = int(self.n_gates[0])
            out["waypoints_first_scan"] = len(self.waypoints[0])
            out["landmarks_final"] = len(final)
            err = np.linalg.norm(final[:, None, :] - cones[None], axis=2)
            out["landmark_error_max"] = float(err.min(axis=1).max()) if len(final) else float("nan")
            out["cones_matched"] = int(len(set(err.argmin(axis=1).tolist()))) if len(final) else 0
            out["vehicle_error_max"] = float(
                np.max(np.hypot(*(self.x_hat[:, :2] - self.x[:-1, :2]).T))
            )
            out["covariance_repairs"] = self.repairs
        return out

    def to_json(self) -> dict:
        return dict(
            track=self.track.name,
            cones=self.track.cones.tolist(),
            estimator=self.estimator,
            lidar_range=self.lidar_range,
            rate_bound=self.rate,
            Ts=0.1,
            t=self.t.tolist(),
            x_true=self.x.tolist(),
            x_hat=self.x_hat.tolist(),
            plant_trace_dt=0.01,
            plant_trace=self.trace.tolist(),
            delta=self.delta.tolist(),
            accel=self.accel.tolist(),
            reference=self.reference.tolist(),
            y_des=self.y_des.tolist(),
            psi_des=self.psi_des.tolist(),
            cost=self.cost.tolist(),
            iterations=self.iterations.tolist(),
            solve_times=self.solve_times.tolist(),
            step_times=self.step_times.tolist(),
            statuses=list(self.statuses),
            fallbacks=self.fallbacks.tolist(),
            landmarks=[np.asarray(m).tolist() for m in self.landmarks],
            landmark_cov=[np.asarray(c).tolist() for c in self.landmark_cov],
            vehicle_cov=self.vehicle_cov.tolist(),
            n_gates=self.n_gates.tolist(),
            waypoints=[np.asarray(w).tolist() for w in self.waypoints],
            wall_time=self.wall_time,
            slam_times=list(self.extra.get("slam_times", [])),
            checks=self.checks(),
        )


def rms_tracking(states, path: PiecewiseAffinePath, lo: float = 0.0, hi: float = 61.0):
    """``(RMS e_Y, RMS e_ψ, max |e_Y|)`` of the rows of ``states`` with ``lo <= X <= hi``
    against ``path`` (the path of the exact cones)."""
    S = np.asarray(states, dtype=float)
    m = (S[:, 0] >= lo) & (S[:, 0] <= hi)
    if not np.any(m):
        return float("nan"), float("nan"), float("nan")
    eY = S[m, 1] - path.y(S[m, 0])
    ep = S[m, 2] - path.psi(S[m, 0])
    return float(np.sqrt(np.mean(eY**2))), float(np.sqrt(np.mean(ep**2))), float(np.max(np.abs(eY)))


class LaneChangeLoop:
    """The hooks of one closed loop (see the module docstring); :meth:`run` runs it."""

    def __init__(
        self,
        track: Track | None = None,
        *,
        estimator: str = "slam",
        lidar_range: float = 200.0,
        rate: float = TUNING["rate"],
        prm: VehicleParameters | None = None,
        x0=None,
        X_end: float | None = None,
        max_steps: int = MAX_STEPS,
        cross: str = "linearised",
        settings=None,
        analytic: bool = True,
        alignment: str = "previous",
        solver: str | None = None,
        noise_seed: int | None = None,
    ) -> None:
        if estimator not in ("slam", "exact"):
            raise ParameterError(f"estimator must be 'slam' or 'exact', got {estimator!r}")
        if not (lidar_range > 0):
            raise ParameterError(f"the LIDAR range must be > 0 m, got {lidar_range}")
        self.track = iso3888_2() if track is None else track
        self.estimator, self.lidar_range, self.rate = estimator, float(lidar_range), float(rate)
        self.prm = VehicleParameters() if prm is None else prm
        first_X = float(self.track.cones[:, 0].min())
        if x0 is None:
            wps = self.track.gates()[1]
            x0 = X0.copy()
            x0[0] = first_X - 10.0
            x0[1] = float(wps[0, 1]) if len(wps) else 0.0
        self.x0 = np.array(x0, dtype=float)
        self.X_end = float(self.track.length + 4.0 if X_end is None else X_end)
        self.max_steps = int(max_steps)
        # None: noise-free as in section 7.5.2; a seed: φ ~ N(0, Φ) on y, ω ~ N(0, Ω) on every
        # LIDAR return (the filter's own G7.5 covariances; the plant stays noise-free)
        self.rng = None if noise_seed is None else np.random.default_rng(noise_seed)
        if self.rng is not None and estimator != "slam":
            raise ParameterError("noise_seed needs estimator='slam' (the exact loop has no filter)")
        # throttle release 2 m after the start of the first cone section (section 7.4.1)
        self.speed = SpeedLoop(release_X=first_X + TUNING["release_X"])
        if solver is not None:  # "sqp" (the default, controller.DEFAULT_SETTINGS) or "slsqp"
            settings = NLPSettings(max_iterations=100, tol=1e-8, solver=solver)
        self.ctrl = build_controller(
            self.speed, self.prm, rate=self.rate, settings=settings, analytic=analytic
        )
        self.eta, self.N = TUNING["eta"], TUNING["N"]
        self.alignment = alignment
        reference_window(
            PiecewiseAffinePath([[0.0, 0.0]]), self.x0, None, 2, 0.1, 1.0, alignment
        )  # check
        self.trace = [self.x0.copy()]
        self.plant = RK4Plant(self.prm, trace=self.trace)
        prm = self.prm
        self.slam = (
            UKFSLAM(lambda x, u: euler_step(x, u, prm), self.x0, NOISE["Phi"], cross=cross)
            if estimator == "slam"
            else None
        )
        self.u_last = None
        self.x_hat = None
        self.slam_times: list[float] = []  # wall time of each pass of algorithm 5
        self.log: dict[str, list] = {
            k: []
            for k in (
                "accel",
                "reference",
                "y_des",
                "psi_des",
                "landmarks",
                "landmark_cov",
                "vehicle_cov",
                "n_gates",
                "waypoints",
            )
        }
        self.path = None

    # -- hooks ---------------------------------------------------------------------------
    def measure(self, x, k):
        if x[0] >= self.X_end:
            raise _Finished
        if self.slam is not None:
            z, _ = lidar_scan(x, self.track.cones, self.lidar_range)
            y = np.array(x, dtype=float)  # noise-free: y = x (θ, φ, ω = 0, section 7.5.2)
            if self.rng is not None:
                y = y + self.rng.multivariate_normal(np.zeros(6), NOISE["Phi"])
                z = z + self.rng.multivariate_normal(np.zeros(2), NOISE["Omega"], size=len(z))
            t0 = time.perf_counter()
            self.slam.step(self.u_last, y, z)
            self.slam_times.append(time.perf_counter() - t0)
            xh, lm = self.slam.vehicle, self.slam.landmarks
            self.log["landmark_cov"].append(self.slam.landmark_covariances())
            self.log["vehicle_cov"].append(self.slam.cov[:2, :2].copy())
        else:
            xh, lm = np.array(x, dtype=float), self.track.cones
            self.log["landmark_cov"].append(np.zeros((len(lm), 2, 2)))
            self.log["vehicle_cov"].append(np.zeros((2, 2)))
        pairs, wps = detect_gates(lm)
        self.log["landmarks"].append(np.array(lm))
        self.log["n_gates"].append(len(pairs))
        self.log["waypoints"].append(wps)
        # no gate yet: hold the current lateral position (a straight path)
        self.path = PiecewiseAffinePath(wps if len(wps) else [[xh[0], xh[1]]])
        self.x_hat = xh
        return xh

    def reference(self, k, x_hat, previous):
        R = reference_window(
            self.path, x_hat, previous, self.N + 3, self.prm.Ts, self.eta, self.alignment
        )
        self.log["reference"].append(float(R[0, 0]))
        self.log["y_des"].append(self.path.y(float(x_hat[0])))
        self.log["psi_des"].append(self.path.psi(float(x_hat[0])))
        return R

    def plant_step(self, x, u):
        a = self.speed.accel(self.x_hat)
        self.speed.advance(self.x_hat)
        self.u_last = np.array([a, float(u[0])])
        self.log["accel"].append(a)
        return self.plant(x, self.u_last)

    # -- the run -------------------------------------------------------------------------
    def run(self, progress=None) -> RunResult:
        stamps = [time.perf_counter()]

        def tick(k, steps, res):
            stamps.append(time.perf_counter())
            if progress is not None:
                progress(k, float(self.trace[-1][0]), res)

        t0 = stamps[0]
        try:
            cl = simulate(
                self.ctrl,
                self.plant_step,
                self.x0,
                self.reference,
                self.max_steps,
                measure=self.measure,
                u_prev=np.zeros(1),
                progress=tick,
            )
        except _Finished as exc:
            cl = exc.partial
        wall = time.perf_counter() - t0
        k = len(cl.results)
        L = self.log
        for key in ("landmarks", "landmark_cov", "vehicle_cov", "n_gates", "waypoints"):
            del L[key][k:]  # the sample at which the run stopped was measured but not controlled
        res = cl.results
        st = np.diff(stamps)
        return RunResult(
            track=self.track,
            X_end=self.X_end,
            release_X=self.speed.release_X,
            estimator=self.estimator,
            lidar_range=self.lidar_range,
            rate=self.rate,
            t=np.arange(k + 1) * self.prm.Ts,
            x=np.asarray(cl.x),
            x_hat=np.asarray(cl.x_hat),
            trace=np.array(self.trace),
            delta=np.asarray(cl.u)[:, 0],
            accel=np.array(L["accel"]),
            reference=np.array(L["reference"]),
            y_des=np.array(L["y_des"]),
            psi_des=np.array(L["psi_des"]),
            cost=np.array([r.cost for r in res]),
            iterations=np.array([r.iterations for r in res]),
            solve_times=np.array([r.solve_time for r in res], dtype=float),
            step_times=st if len(st) == k else np.full(k, np.nan),
            statuses=[r.status for r in res],
            fallbacks=np.array([bool(r.fallback) for r in res]),
            landmarks=L["landmarks"],
            landmark_cov=L["landmark_cov"],
            vehicle_cov=np.array(L["vehicle_cov"]),
            n_gates=np.array(L["n_gates"]),
            waypoints=L["waypoints"],
            repairs=0 if self.slam is None else self.slam.repairs,
            wall_time=wall,
            extra=dict(slam_times=self.slam_times[:k]),
        )


def run(
    track: Track | None = None,
    *,
    estimator: str = "slam",
    lidar_range: float = 200.0,
    rate: float = TUNING["rate"],
    progress=None,
    **kw,
) -> RunResult:
    """One closed loop of section 7.5.2 (see :class:`LaneChangeLoop`)."""
    return LaneChangeLoop(track, estimator=estimator, lidar_range=lidar_range, rate=rate, **kw).run(
        progress
    )
