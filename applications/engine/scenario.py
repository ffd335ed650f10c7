"""The cold-start scenario of section 6.4 and both controllers on :mod:`rhsc_nonlinear`.

* references (G6.4, [S]): ``omega^des(t) = 125 + 25 exp(-t/4)`` rad/s, ``AFR^des(t) = 14.7 +
  0.8 exp(-t/5)``, ``T^des_exh = 650 degC`` (the thesis' value); ``mdot_f^des = mdot_ao /
  AFR^des`` (section 6.2, "a trajectory for mdot_f^des = mdot_ao / AFR^des is derived"), with
  ``mdot_ao`` from the measured state ``x(k)`` held over the horizon ([S]: the text does not say
  over which state);
* initial state and ``u(-1)`` (G6.5, [S]): ``x0 = [8.4e-4 kg, 125 rad/s, 8.0e-5 kg/s, 200 degC]``,
  ``u(-1) = [1.15e-3, 8e-5, 0]``;
* RHSC (6.23): operators (6.19) ``s = [rho e1_k - e1_{k+1}, e2_k, e3_k]`` (coefficients
  ``(rho, -1)``, ``(1,)``, ``(1,)``), weight ``W = diag(w)``, rate bounds (6.16), no terminal set;
* MPC (6.25) = :class:`rhsc_nonlinear.DeltaInputMPC` (2.33) without terminal set, ``Q``, ``R``
  diagonal;
* both: ``N = 4``, ``Ts = 16 ms``, the same :class:`rhsc_nonlinear.NLPSettings` ([S] G6.9 for
  NPSOL: the package's SQP with dense QP subproblems solved by DAQP, ``solver="sqp"``, an SQP
  method like NPSOL; applied inputs projected exactly onto (6.15)-(6.16),
  ``project_inputs=True``; :data:`SLSQP_SETTINGS` is the earlier SLSQP set-up), plant = the Euler model itself (G6.11, [S]), 1876 steps (30 s, derived from the
  tables: cumulative / average = 1876 for every row).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from invsets.errors import ParameterError
from rhsc_core import FallbackPolicy
from rhsc_nonlinear import RHSC, DeltaInputMPC, DifferenceOperator, NLPSettings, simulate

from . import model as M

__all__ = ["N", "STEPS", "X0", "U_PREV", "SETTINGS", "omega_des", "afr_des", "T_DES",
           "reference_window", "make_rhsc", "make_mpc", "Run", "run", "build", "run_both",
           "load_runs", "Actuator", "SLSQP_SETTINGS"]

N = 4  #: horizon, section 6.4.1
STEPS = 1876  #: [D] cumulative / average of tables 6.1/6.2 = 1876 samples = 30.0 s
X0 = (8.4e-4, 125.0, 8.0e-5, 200.0)  #: [S] G6.5
U_PREV = (1.15e-3, 8e-5, 0.0)  #: [S] G6.5, u(-1)
T_DES = 650.0  #: [T] section 6.4.3
#: default constant reference (the final values of the trajectories; every step passes a window)
REFERENCE = (125.0, 1.15294118e-3 / 14.7, T_DES)
#: [S] G6.9: an SQP method for NPSOL (rhsc_nonlinear's "sqp": DAQP subproblems, Gauss-Newton /
#: BFGS Hessian), an iteration limit of 100 and tolerance 1e-10 for both controllers; the
#: applied inputs are projected onto (6.15)-(6.16) by the library (``project_inputs``)
SETTINGS = NLPSettings(solver="sqp", tol=1e-10, max_iterations=100, project_inputs=True)
#: the set-up of the first full run (SLSQP, applied inputs projected by :class:`Actuator`): the
#: baseline of ``benchmarks/engine.py``
SLSQP_SETTINGS = NLPSettings(solver="slsqp", tol=1e-10, max_iterations=100)
#: a fallback streak is reported in the statistics, not warned about on every run
POLICY = FallbackPolicy(warn_after=None)


def omega_des(t):
    """[S] G6.4: ``125 + 25 exp(-t / 4)`` rad/s (fast-idle flare decaying to 1194 rpm)."""
    return 125.0 + 25.0 * np.exp(-np.asarray(t, dtype=float) / 4.0)


def afr_des(t):
    """[S] G6.4: ``14.7 + 0.8 exp(-t / 5)``."""
    return 14.7 + 0.8 * np.exp(-np.asarray(t, dtype=float) / 5.0)


def reference_window(k: int, x, rows: int = N + 2) -> np.ndarray:
    """Rows ``r_k .. r_{k+rows-1}`` of ``[omega^des, mdot_f^des, T^des]`` at step ``k`` with
    ``mdot_f^des = mdot_ao(x(k)) / AFR^des(t_{k+i})`` (section 6.2; G6.4)."""
    t = (k + np.arange(rows)) * M.TS
    mao = M.air_flow(float(x[0]), float(x[1]))
    return np.column_stack([omega_des(t), mao / afr_des(t), np.full(rows, T_DES)])


def _weights(name, w, n):
    w = np.asarray(w, dtype=float).reshape(-1)
    if w.shape != (n,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ParameterError(f"{name} must be {n} positive finite weights, got {w.tolist()}")
    return w


def make_rhsc(rho: float, W, settings: NLPSettings = SETTINGS,
              formulation: str = "difference") -> RHSC:
    """RHSC (6.23) with the operators (6.19), ``W = diag(W)``, the rate bounds (6.16).

    ``formulation="difference"`` is (3.25)/(3.45), which is (6.23) as printed: errors up to
    ``e_{k+N+1}`` (6.21), inputs ``u_k .. u_{k+N}`` (6.22); ``"psi"`` ((3.22)/(3.42)) has the
    same optimum and was about twice as slow here.  The equivalent control of the warm start and
    fallback (3.33) is the closed form :func:`applications.engine.model.equivalent_control`.
    """
    if not 0.0 < rho < 1.0:
        raise ParameterError(f"rho of (6.19) must lie in (0, 1), got {rho}")
    ops = [DifferenceOperator.first_order(float(rho)), DifferenceOperator((1.0,)),
           DifferenceOperator((1.0,))]
    rho = float(rho)
    return RHSC(M.engine_model(), ops, M.state_set(), M.input_set(), N, formulation=formulation,
                W=np.diag(_weights("W", W, 3)), du_max=list(M.U_RATE), settings=settings,
                fallback_policy=POLICY, reference=list(REFERENCE),
                equivalent_control=lambda x, R1: M.equivalent_control(x, R1, rho))


def make_mpc(Q, R, settings: NLPSettings = SETTINGS) -> DeltaInputMPC:
    """Delta-input MPC (6.25)/(2.33) with ``Q = diag(Q)``, ``R = diag(R)``, no terminal set."""
    return DeltaInputMPC(M.engine_model(), M.state_set(), M.input_set(), N,
                         Q=np.diag(_weights("Q", Q, 3)), R=np.diag(_weights("R", R, 3)),
                         du_max=list(M.U_RATE), settings=settings, fallback_policy=POLICY,
                         reference=list(REFERENCE))


@dataclass
class Run:
    """One closed loop as plain arrays (picklable, written to the JSON of the command).

    ``x`` has ``steps + 1`` rows, ``u``, ``y``, ``r`` (the reference row ``r_k`` applied at step
    ``k``), ``iterations``, ``solve_times``, ``statuses`` and ``fallbacks`` one per step.
    """

    name: str
    x: np.ndarray
    u: np.ndarray
    y: np.ndarray
    r: np.ndarray
    iterations: np.ndarray
    solve_times: np.ndarray
    statuses: list
    fallbacks: np.ndarray
    wall_time: float
    params: dict | None = None
    projection: np.ndarray | None = None  #: per step, max |applied u - controller's u|

    @classmethod
    def from_closed_loop(cls, name, cl, wall_time, params=None) -> "Run":
        res = cl.results
        return cls(name, np.asarray(cl.x, dtype=float), np.asarray(cl.u, dtype=float),
                   np.asarray(cl.y, dtype=float), np.asarray(cl.r, dtype=float),
                   np.array([r.iterations for r in res], dtype=float),
                   np.asarray(cl.solve_times, dtype=float), [str(r.status) for r in res],
                   np.array([bool(r.fallback) for r in res]), float(wall_time), params)

    @property
    def steps(self) -> int:
        return int(self.u.shape[0])

    @property
    def t(self):
        return np.arange(self.steps) * M.TS

    @property
    def afr(self):
        """Measured AFR (6.6) at every sample ``k = 0 .. steps-1``."""
        return np.array([M.afr(x) for x in self.x[:-1]])

    @property
    def afr_ref(self):
        return afr_des(self.t)

    @property
    def solved(self):
        """Steps whose applied plan is the solver's (not the fallback plan), as booleans."""
        return ~self.fallbacks

    def errors(self) -> dict[str, np.ndarray]:
        """Signed errors of table 6.1 (G6.10): ``omega_e - omega^des``, ``AFR - AFR^des``,
        ``T_exh - T^des`` at ``k = 0 .. steps-1``."""
        return {"engine speed": self.y[:, 0] - omega_des(self.t),
                "air-fuel ratio": self.afr - self.afr_ref,
                "exhaust temperature": self.y[:, 2] - T_DES}

    def bound_violations(self) -> tuple[float, float]:
        """Largest violation of (6.15) and of (6.16) (with ``u(-1) = U_PREV``) over the run."""
        lo, hi, rate = np.array(M.U_LOW), np.array(M.U_UP), np.array(M.U_RATE)
        vb = float(np.max(np.maximum(lo - self.u, self.u - hi)))
        du = np.diff(np.vstack([np.array(U_PREV), self.u]), axis=0)
        vr = float(np.max(np.abs(du) - rate))
        return max(vb, 0.0), max(vr, 0.0)

    def to_json(self) -> dict:
        return {"name": self.name, "params": self.params, "t": self.t.tolist(),
                "x": self.x.tolist(), "u": self.u.tolist(), "y": self.y.tolist(),
                "r": self.r.tolist(), "afr": self.afr.tolist(), "afr_ref": self.afr_ref.tolist(),
                "iterations": self.iterations.tolist(), "solve_times": self.solve_times.tolist(),
                "statuses": self.statuses, "fallbacks": self.fallbacks.tolist(),
                "projection": None if self.projection is None else self.projection.tolist(),
                "wall_time": self.wall_time}


class Actuator:
    """The controller followed by the actuators' limits: the applied input is the controller's
    ``u`` projected onto (6.15)-(6.16), ``clip(u, max(u_l, u(k-1) - u_r), min(u_u, u(k-1) + u_r))``.

    Superseded by ``NLPSettings(project_inputs=True)`` (the library projects the applied plan
    itself, :data:`SETTINGS`); :func:`run` wraps a controller in it only when its settings do
    not project (the SLSQP baseline :data:`SLSQP_SETTINGS`).

    SLSQP returns points that satisfy the constraints only to its tolerance (up to about 4e-6 on
    the 5 deg/step rate bound of Delta, i.e. 1e-6 of the row; the library accepts 1e-6); the
    actuator removes that residue, so the applied inputs hold (6.15)-(6.16) to rounding.  The size
    of every projection is kept in :attr:`projections` and reported (``Run.projection``); it is
    not a substitute for the thesis but the implementation of "u_k satisfies (6.15)-(6.16)".
    """

    def __init__(self, controller):
        self.controller = controller
        self.n, self.m, self.p = controller.n, controller.m, controller.p
        self.output = controller.output
        self.projections: list[float] = []

    def step(self, x, r=None, *, u_prev=None, previous=None):
        res = self.controller.step(x, r, u_prev=u_prev, previous=previous)
        lo, hi = np.array(M.U_LOW), np.array(M.U_UP)
        if u_prev is not None:
            up = np.asarray(u_prev, dtype=float)
            lo = np.maximum(lo, up - np.array(M.U_RATE))
            hi = np.minimum(hi, up + np.array(M.U_RATE))
        u = np.clip(res.u, lo, hi)
        self.projections.append(float(np.max(np.abs(u - res.u))))
        return dataclasses.replace(res, u=u) if self.projections[-1] > 0 else res


def run(controller, steps: int = STEPS, *, name: str = "", progress=None, params=None) -> Run:
    """Closed loop of ``controller`` from ``X0`` with ``u(-1) = U_PREV`` on the Euler plant
    (G6.11).  A controller whose settings do not project the applied inputs onto
    (6.15)-(6.16) (``project_inputs=False``, e.g. :data:`SLSQP_SETTINGS`) runs behind
    :class:`Actuator`, whose projections are kept in ``Run.projection``."""
    act = None if controller.settings.project_inputs else Actuator(controller)
    t0 = time.perf_counter()
    cl = simulate(controller if act is None else act, M.f, list(X0),
                  lambda k, x_hat, previous: reference_window(k, x_hat),
                  steps=steps, u_prev=list(U_PREV), progress=progress)
    out = Run.from_closed_loop(name, cl, time.perf_counter() - t0, params)
    if act is not None:
        out.projection = np.array(act.projections)
    return out


def build(name: str, params: dict, settings: NLPSettings = SETTINGS):
    """The controller ``"RHSC"`` (``rho``, ``W``) or ``"MPC"`` (``Q``, ``R``) with ``params``."""
    if name == "RHSC":
        return make_rhsc(params["rho"], params["W"], settings)
    if name == "MPC":
        return make_mpc(params["Q"], params["R"], settings)
    raise ParameterError(f"controller must be 'RHSC' or 'MPC', got {name!r}")


def load_runs(path) -> dict:
    """``{"MPC": Run, "RHSC": Run}`` from the JSON of ``python -m applications engine --json``."""
    import json
    from pathlib import Path

    data = json.loads(Path(path).read_text())["runs"]
    out = {}
    for name, d in data.items():
        out[name] = Run(name, np.array(d["x"]), np.array(d["u"]), np.array(d["y"]),
                        np.array(d["r"]), np.array(d["iterations"], dtype=float),
                        np.array(d["solve_times"]), list(d["statuses"]),
                        np.array(d["fallbacks"], dtype=bool), float(d["wall_time"]), d["params"],
                        None if d.get("projection") is None else np.array(d["projection"]))
    return out


def _run_one(args):
    name, params, steps = args
    return run(build(name, params), steps, name=name, params=params)


def run_both(params: dict, steps: int = STEPS, *, workers: int = 1, repeats: int = 1) -> dict:
    """``{"MPC": Run, "RHSC": Run}`` with ``params = {"RHSC": {...}, "MPC": {...}}``.

    ``workers=1`` (default): the closed loops run one after the other in this process, each
    controller alone as in the thesis, ``repeats`` times each in alternating order (MPC, RHSC,
    RHSC, MPC, ...); every repetition must give the same trajectory (the controllers are
    deterministic; a difference raises :class:`RuntimeError`), and each step's solve time is the
    median over the repetitions.  On the shared 2-core VM the mean solve time of a 250-step
    closed loop run alone varies by a few per cent between runs (RHSC 0.96-1.01 ms, MPC
    1.11-1.27 ms in eight alternating runs, 2026-12-24), while two loops at once in two
    processes (``workers=2``, half the wall time, one run each) or taking turns step by step in
    one process disturb each other's timings by 10-40 %, enough to flip the thesis' claim "RHSC
    mean solve time < MPC's" (``NOTES.md``)."""
    jobs = [("MPC", params["MPC"], steps), ("RHSC", params["RHSC"], steps)]
    if workers >= 2:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=2) as ex:
            out = list(ex.map(_run_one, jobs))
        return {r.name: r for r in out}
    if int(repeats) < 1:
        raise ParameterError(f"run_both: repeats must be at least 1, got {repeats!r}")
    repeats = int(repeats)
    reps: dict[str, list[Run]] = {"MPC": [], "RHSC": []}
    for k in range(repeats):
        for job in (jobs if k % 2 == 0 else jobs[::-1]):
            reps[job[0]].append(_run_one(job))
    out = {}
    for name, runs in reps.items():
        first = runs[0]
        if any(not np.array_equal(r.u, first.u) for r in runs[1:]):
            raise RuntimeError(f"run_both: the repetitions of the {name} closed loop differ (not deterministic)")
        if len(runs) > 1:
            first = dataclasses.replace(
                first, solve_times=np.median([r.solve_times for r in runs], axis=0),
                wall_time=float(np.median([r.wall_time for r in runs])))
        out[name] = first
    return out
