"""The controller (5.14)-(5.19) and the experiment of section 5.4 (table 5.2).

The RHSC minimises ``||S_{k+1}||²`` (5.18) with ``s_i = e_{j,i+1} - ρ e_{j,i}`` (5.14) on the
cross-track error of the closest segment ``j`` (5.8), held over the horizon, subject to the Euler
model (5.13) and the bounds on ``u = [τ_θ̇ τ_ψ̇]``; no state constraints and no terminal set
(section 5.2).  Two operators:

* ``"thesis"``: the thesis' first-order operator (5.14), ``DifferenceOperator.first_order(ρ,
  "monic")``, on an output whose relative degree is 3 (``applications.md`` 1.6): built with
  ``RHSC(relative_degree="at_least")``;
* ``"consistent"``: the second-order operator with the double pole ``ρ`` (coefficients
  ``(ρ², -2ρ, 1)``), which matches the relative degree 3 (the default check passes).

The output changes with ``j``: :class:`SegmentRHSC` is a bank of one ``RHSC`` per segment, built
once, and each step uses the controller of the segment closest to the measured position (G5.8).

Scenarios (section 5.4, substitutes G5.4, G5.6, G5.11): ``"nominal"`` (controller model = plant,
bounds ×2.5: 25 rad/s²) and ``"perturbed"`` (controller model with ``C_A ≡ 0`` and ``1.5 D_A``,
σ = 0.1 m position noise at each controller sample, bounds 10 rad/s²).

Solver (G5.16, a substitute for the thesis' NPSOL): :data:`SETTINGS`, rhsc_nonlinear's SQP with
DAQP subproblems (``NLPSettings(solver="sqp")``); :data:`SLSQP_SETTINGS` (scipy's SLSQP, the
set-up of the first two sessions) is the alternative, ``--solver slsqp`` on the command line.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from invsets import Polytope
from invsets.errors import ParameterError
from rhsc_core import simulate
from rhsc_nonlinear import RHSC, DifferenceOperator, NLPSettings, NonlinearModel

from .model import AUVParameters, RK4Plant, euler_jacobians, euler_step, roll_angle
from .path import WaypointPath

__all__ = [
    "THESIS_TABLE_5_2",
    "RHOS",
    "SETTINGS",
    "SLSQP_SETTINGS",
    "solver_settings",
    "Scenario",
    "SCENARIOS",
    "operator",
    "SegmentRHSC",
    "build_controller",
    "RunResult",
    "run",
    "rms_cross_track",
]

RHOS = (0.975, 0.95, 0.9, 0.8, 0.6)
#: table 5.2 of the thesis: RMS cross-track error (m); None = "fail"
THESIS_TABLE_5_2 = {
    "nominal": dict(zip(RHOS, (0.3020, 0.2404, 0.1976, 0.1877, 0.1793), strict=True)),
    "perturbed": dict(zip(RHOS, (0.3096, 0.2522, 0.2034, None, None), strict=True)),
}
X0 = np.array([1.0, 0.0, 0.0, 1.0, 0, 0, 0, 0, 0, 0, 0, 0, 0])  # at rest at [1 0 0], q = 1 (G5.7)
STEPS = 300  # 30 s at Ts = 0.1 s
HORIZON = 8
#: the default solver (G5.16, substitute for the thesis' NPSOL, as the engine application of
#: chapter 6): rhsc_nonlinear's SQP with dense QP subproblems solved by DAQP and a Gauss-Newton
#: Hessian of the least-squares cost (5.18); ftol 1e-8, at most 100 iterations; the applied
#: inputs are projected onto the box 𝒰 (``project_inputs``), so |u| <= b holds to rounding
SETTINGS = NLPSettings(solver="sqp", tol=1e-8, max_iterations=100, project_inputs=True)
#: scipy's SLSQP, the set-up of sessions 1-2 (``--solver slsqp``; ``results/slsqp/``)
SLSQP_SETTINGS = NLPSettings(solver="slsqp", tol=1e-8, max_iterations=100)


def solver_settings(solver: str = "sqp", *, tol: float = 1e-8, max_iterations: int = 100) -> NLPSettings:
    """:data:`SETTINGS` (``"sqp"``) or :data:`SLSQP_SETTINGS` (``"slsqp"``) with ``tol`` and
    ``max_iterations`` replaced.

    Raises
    ------
    ParameterError
        ``solver`` is neither ``"sqp"`` nor ``"slsqp"``.
    """
    if solver == "sqp":
        base = SETTINGS
    elif solver == "slsqp":
        base = SLSQP_SETTINGS
    else:
        raise ParameterError(f"solver must be 'sqp' or 'slsqp', got {solver!r}")
    return dataclasses.replace(base, tol=tol, max_iterations=max_iterations)


@dataclass(frozen=True)
class Scenario:
    """One column set of table 5.2: bound on ``|τ_θ̇|, |τ_ψ̇|``, model error, noise."""

    name: str
    bound: float
    perturbed_model: bool
    noise_sigma: float
    #: the controller's ``D_A`` factor when ``perturbed_model`` (G5.6: 1.5; variant 0.5)
    da_scale: float = 1.5


SCENARIOS = {
    "nominal": Scenario("nominal", 25.0, False, 0.0),  # G5.4: 10 rad/s² × 2.5
    "perturbed": Scenario("perturbed", 10.0, True, 0.1),
}


def operator(rho: float, kind: str = "thesis") -> DifferenceOperator:
    """(5.14) ``s_k = e_{k+1} - ρ e_k`` (``"thesis"``) or ``(z - ρ)²`` (``"consistent"``)."""
    if kind == "thesis":
        return DifferenceOperator.first_order(rho, convention="monic")
    if kind == "consistent":
        return DifferenceOperator((rho * rho, -2.0 * rho, 1.0))
    raise ParameterError(f"operator kind must be 'thesis' or 'consistent', got {kind!r}")


def _segment_model(prm: AUVParameters, path: WaypointPath, j: int, analytic: bool = True) -> NonlinearModel:
    def f(x, u):
        return euler_step(x, u, prm)

    def f_jac(x, u):
        return euler_jacobians(x, u, prm)

    def h(x):
        return path.smooth_cross_track(x[:3], j)

    def h_jac(x):
        C = np.zeros((1, 13))
        C[0, :3] = path.smooth_cross_track_gradient(x[:3], j)
        return C

    if not analytic:  # the baseline of benchmarks/auv.py: central differences in rhsc_nonlinear
        return NonlinearModel(f, h, n=13, m=2, p=1)
    return NonlinearModel(f, h, n=13, m=2, p=1, f_jac=f_jac, h_jac=h_jac)


class SegmentRHSC:
    """A bank of RHSC (one per path segment, built once) stepping with the segment closest to
    the measured position: the output ``e_j`` (5.8) with ``j`` fixed over the horizon (G5.8).

    Duck-types the controller interface of :func:`rhsc_core.simulate`
    (``n``, ``m``, ``p``, ``output``, ``step``).  ``output(x)`` is the exact ``e_j`` of the
    closest segment.
    """

    def __init__(self, controllers, path: WaypointPath) -> None:
        self.controllers = tuple(controllers)
        self.path = path
        c = self.controllers[0]
        self.n, self.m, self.p = c.n, c.m, c.p
        self.segments: list[int] = []  # segment used at each step (diagnostic)

    def output(self, x) -> np.ndarray:
        p = np.asarray(x, dtype=float)[:3]
        return np.array([self.path.cross_track(p, self.path.closest_segment(p))])

    def step(self, x, r=None, *, u_prev=None, previous=None):
        j = self.path.closest_segment(np.asarray(x, dtype=float)[:3])
        self.segments.append(j)
        return self.controllers[j].step(x, r, u_prev=u_prev, previous=previous)


def build_controller(
    rho: float,
    scenario: Scenario,
    kind: str = "thesis",
    *,
    prm: AUVParameters | None = None,
    path: WaypointPath | None = None,
    settings: NLPSettings | None = None,
    N: int = HORIZON,
    analytic: bool = True,
) -> SegmentRHSC:
    """The RHSC of (5.18)-(5.19) for one tuning ``ρ`` (one ``RHSC`` per segment)."""
    prm = AUVParameters() if prm is None else prm
    path = WaypointPath() if path is None else path
    model_prm = prm.perturbed(scenario.da_scale) if scenario.perturbed_model else prm
    b = scenario.bound
    U = Polytope.box([-b, -b], [b, b])
    X = Polytope.full(13)  # no state constraints (section 5.2)
    settings = SETTINGS if settings is None else settings
    op = operator(rho, kind)
    # both operators run in the "at_least" mode: the thesis' one needs it (relative degree 3 >
    # 2), the consistent one passes the exact check (tests/applications/test_auv_controller.py)
    # but has m = 2 inputs for p = 1 output, so (3.34) has no isolated solution and no
    # equivalent control completes the shifted plan; it holds the last input instead
    ctrls = [
        RHSC(
            _segment_model(model_prm, path, j, analytic),
            [op],
            X,
            U,
            N,
            formulation="difference",
            settings=settings,
            relative_degree="at_least",
        )
        for j in range(path.n_segments)
    ]
    return SegmentRHSC(ctrls, path)


def rms_cross_track(positions, path: WaypointPath) -> tuple[float, np.ndarray, np.ndarray]:
    """RMS of the exact ``e_j`` (5.8) over the rows of ``positions``, ``j`` the closest segment
    at each row (G5.10; jumps included); also the errors and segment indices."""
    segs = np.array([path.closest_segment(p) for p in positions])
    e = np.array([path.cross_track(p, j) for p, j in zip(positions, segs, strict=True)])
    return float(np.sqrt(np.mean(e**2))), e, segs


@dataclass
class RunResult:
    """One closed loop: ``rho``, ``scenario``, ``seed``, RMS, D–E reached, traces at every sample."""

    rho: float
    scenario: str
    seed: int | None
    kind: str
    rms: float
    reached_DE: bool
    t: np.ndarray
    x: np.ndarray  # true states, steps + 1 rows
    u: np.ndarray  # applied [τ_θ̇ τ_ψ̇], steps rows
    segment: np.ndarray  # closest segment of the true position at each sample
    cross_track: np.ndarray
    solve_times: np.ndarray
    step_times: np.ndarray
    iterations: np.ndarray
    statuses: list = field(default_factory=list)
    n_fallbacks: int = 0
    wall_time: float = 0.0
    bound: float = 0.0
    variant: dict = field(default_factory=dict)  # non-default settings (studies of NOTES.md)
    solver: str = "sqp"  # NLPSettings.solver of the run


    def to_json(self) -> dict:
        return dict(
            rho=self.rho,
            scenario=self.scenario,
            seed=self.seed,
            operator=self.kind,
            solver=self.solver,
            rms=self.rms,
            reached_DE=self.reached_DE,
            bound=self.bound,
            variant=dict(self.variant),
            n_fallbacks=self.n_fallbacks,
            wall_time=self.wall_time,
            t=self.t.tolist(),
            position=self.x[: len(self.t), :3].tolist(),
            roll=[roll_angle(q) for q in self.x[: len(self.t), 3:7]],
            quaternion_norm_max_dev=float(np.max(np.abs(np.linalg.norm(self.x[:, 3:7], axis=1) - 1))),
            u=self.u.tolist(),
            segment=self.segment.tolist(),
            cross_track=self.cross_track.tolist(),
            solve_times=self.solve_times.tolist(),
            step_times=self.step_times.tolist(),
            iterations=self.iterations.tolist(),
            statuses=list(self.statuses),
        )


def run(
    rho: float,
    scenario: str | Scenario = "nominal",
    seed: int | None = 0,
    *,
    kind: str = "thesis",
    steps: int = STEPS,
    progress=None,
    prm: AUVParameters | None = None,
    analytic: bool = True,
    settings: NLPSettings | None = None,
    N: int = HORIZON,
    variant: dict | None = None,
) -> RunResult:
    """One closed loop of section 5.4 (``steps`` controller samples of ``Ts``).

    ``prm``, ``settings``, ``N`` and a :class:`Scenario` object in place of its name are for
    the studies of ``NOTES.md``; ``variant`` (a label dict) is stored with the run.
    """
    sc = SCENARIOS[scenario] if isinstance(scenario, str) else scenario
    prm = AUVParameters() if prm is None else prm
    path = WaypointPath()
    settings = SETTINGS if settings is None else settings
    ctrl = build_controller(rho, sc, kind, prm=prm, path=path, analytic=analytic, settings=settings, N=N)
    plant = RK4Plant(prm)
    rng = np.random.default_rng(seed)
    sigma = sc.noise_sigma

    def measure(x, k):
        if sigma == 0:
            return x
        xh = np.array(x, dtype=float)
        xh[:3] += sigma * rng.standard_normal(3)  # G5.11: at each controller sample
        return xh

    stamps = []

    def tick(*_args, **_kw):
        stamps.append(time.perf_counter())
        if callable(progress):
            progress(*_args, **_kw)

    t0 = time.perf_counter()
    stamps.append(t0)
    cl = simulate(
        ctrl, plant, X0, np.zeros(1), steps, measure=measure, u_prev=np.zeros(2),
        progress=tick,
    )
    wall = time.perf_counter() - t0
    pos = cl.x[:steps, :3]
    rms, e, segs = rms_cross_track(pos, path)
    step_times = np.diff(stamps) if len(stamps) == steps + 1 else np.full(steps, np.nan)
    return RunResult(
        rho=float(rho),
        scenario=sc.name,
        seed=None if sigma == 0 else seed,
        kind=kind,
        rms=rms,
        reached_DE=bool(np.any(segs == path.n_segments - 1)),
        t=np.arange(steps) * prm.Ts,
        x=np.asarray(cl.x),
        u=np.asarray(cl.u),
        segment=segs,
        cross_track=e,
        solve_times=np.asarray(cl.solve_times, dtype=float),
        step_times=step_times,
        iterations=np.array([r.iterations for r in cl.results]),
        statuses=[r.status for r in cl.results],
        n_fallbacks=int(cl.n_fallbacks),
        wall_time=wall,
        bound=sc.bound,
        variant={} if variant is None else dict(variant),
        solver=settings.solver,
    )
