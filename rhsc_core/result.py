"""What a controller step returns and what a closed loop returns, for both controller packages.

:class:`StepResult` is the one step-result type of :mod:`rhsc_linear` and
:mod:`rhsc_nonlinear`; :class:`ClosedLoopResult` the one closed-loop type of
:func:`rhsc_core.simulate`.  Arrays are read-only copies; sequences have one row per time step.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from invsets.errors import FormatError

from . import status as S
from .validate import Rows, readonly

__all__ = ["StepResult", "ClosedLoopResult"]

_FORMAT = "rhsc_core.ClosedLoopResult"
_VERSION = 1


def _deprecated(old: str, new: str):
    warnings.warn(
        f"StepResult.{old} is deprecated; use StepResult.{new}", DeprecationWarning, stacklevel=3
    )


@dataclass(frozen=True)
class StepResult:
    """One controller step: the input to apply, the plan it comes from, and how it was obtained.

    Every controller fills the fields from ``u`` to ``constraint_violation``; those from
    ``y_pred`` on it fills where they exist (``None`` otherwise).

    Attributes
    ----------
    u : ndarray (m,)
        The input to apply, ``u(k)`` (algorithms 2-4, line 4): the first row of ``u_pred``.
    status : str
        What the solver achieved, one of :data:`rhsc_core.STATUSES` (``"optimal"``,
        ``"suboptimal"``, ``"infeasible"``, ``"solver_failure"``, ``"iteration_limit"``,
        ``"time_limit"``); see :mod:`rhsc_core.status`.
    fallback : bool
        The applied plan is the fallback plan, not the solver's point: the previous plan shifted
        by one step and completed by the terminal law (4.8)/(4.13)/(2.22) or the equivalent
        control (3.33) (without a previous plan: those laws from the measured state).
    admissible : bool
        The applied plan satisfies every constraint of the problem within the check tolerance.
        ``False`` means no admissible plan was found (the measured state is outside the feasible
        set, or the model failed).
    cost : float
        The problem's cost at the applied plan (the optimal value when :attr:`optimal`).
    x_pred : ndarray (M + 1, n)
        Predicted states ``x_k .. x_{k+M}`` (row 0 the measured state).
    u_pred : ndarray (M, m)
        Planned inputs ``u_k .. u_{k+M-1}``.
    solve_time : float
        Wall-clock seconds of the solve (data update, solver, unpacking, verification).
    iterations : int
        Solver iterations (``-1`` when unknown).
    solver_status : str
        The solver's own word (Clarabel ``"Solved"``, cvxpy ``"optimal"``, SLSQP's message, ...).
    message : str
        A human-readable account of the step (why it fell back, what was clipped).
    fallback_streak : int
        Consecutive steps, this one included, that applied the fallback plan (0 if it did not).
    constraint_violation : float
        Largest violation of the applied plan (unit-normalised rows; 0 when it satisfies all).
    y_pred : ndarray (M + 1, p) or None
        Predicted outputs.
    s_pred : ndarray (N, p) or None
        Predicted sliding variables ``s_{k+1} .. s_{k+N}`` (RHSC).
    reference : ndarray or None
        The reference the problem was solved for (linear: ``r_k``; nonlinear: the window
        ``r_k ..`` after clipping to the feasible outputs).
    r_tilde, theta_tilde : ndarray or None
        Artificial reference of (4.22)/(4.23) and (2.27) and the parameter ``θ~`` of (2.27).
    solver_time : float
        The solver's own time (``nan`` when unknown).
    max_violation : float
        Largest violation of the solver's point (``nan`` when it returned none).
    candidate_cost : float or None
        Cost of the fallback plan when it was evaluated (``V(x(k), U°)`` of (3.30)).
    candidate_certified : bool
        The fallback plan's appended inputs are the equivalent control (3.33), not a held input.
    warm_start : str
        ``"shifted"`` (the fallback plan), ``"cold"`` or ``"none"`` (the solver needs none).
    """

    u: np.ndarray
    status: str
    fallback: bool
    admissible: bool
    cost: float
    x_pred: np.ndarray
    u_pred: np.ndarray
    solve_time: float
    iterations: int
    solver_status: str
    message: str = ""
    fallback_streak: int = 0
    constraint_violation: float = 0.0
    y_pred: np.ndarray | None = None
    s_pred: np.ndarray | None = None
    reference: np.ndarray | None = None
    r_tilde: np.ndarray | None = None
    theta_tilde: np.ndarray | None = None
    solver_time: float = math.nan
    max_violation: float = math.nan
    candidate_cost: float | None = None
    candidate_certified: bool = False
    warm_start: str = "none"

    _ARRAYS = ("u", "x_pred", "u_pred", "y_pred", "s_pred", "reference", "r_tilde", "theta_tilde")

    def __post_init__(self):
        if self.status not in S.STATUSES:
            raise ValueError(f"status must be one of {S.STATUSES}, got {self.status!r}")
        for name in self._ARRAYS:
            object.__setattr__(self, name, readonly(getattr(self, name)))
        object.__setattr__(self, "fallback", bool(self.fallback))
        object.__setattr__(self, "admissible", bool(self.admissible))

    # -- derived -------------------------------------------------------------------------------
    @property
    def optimal(self) -> bool:
        """``status == "optimal"`` and the solver's plan was applied (no fallback)."""
        return self.status == S.OPTIMAL and not self.fallback

    @property
    def ok(self) -> bool:
        """Deprecated name of :attr:`admissible` (a verified feasible plan is applied)."""
        _deprecated("ok", "admissible")
        return self.admissible

    # -- deprecated names of rhsc_nonlinear's former StepResult --------------------------------
    @property
    def U(self):
        _deprecated("U", "u_pred")
        return self.u_pred

    @property
    def X(self):
        _deprecated("X", "x_pred")
        return self.x_pred

    @property
    def Y(self):
        _deprecated("Y", "y_pred")
        return self.y_pred

    @property
    def S(self):
        _deprecated("S", "s_pred")
        return self.s_pred

    @property
    def solver_message(self):
        _deprecated("solver_message", "message")
        return self.message

    @property
    def solver_success(self) -> bool:
        _deprecated("solver_success", "status")
        return self.status in S.CONVERGED

    def to_dict(self) -> dict:
        """The fields as plain Python values (lists for arrays), e.g. for JSON."""
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.tolist() if isinstance(v, np.ndarray) else v
        return out


def _plain(v):
    return v.item() if isinstance(v, np.generic) else v


def _stack(results, name):
    vals = [getattr(r, name) for r in results]
    if any(v is None for v in vals):
        return None
    try:
        return np.array(vals, dtype=float)
    except ValueError:  # ragged (cannot happen for one controller; kept safe)
        return None


@dataclass(frozen=True)
class ClosedLoopResult:
    """A simulated closed loop (arrays read-only, one row per time step).

    Attributes
    ----------
    x : ndarray (steps + 1, n)
        Plant states ``x(0) .. x(steps)``.
    u : ndarray (steps, m)
        Applied inputs ``u(0) .. u(steps - 1)``.
    y : ndarray (steps, p)
        Plant outputs ``y(k)``, ``k = 0 .. steps - 1`` (aligned with ``r``).
    r : ndarray (steps, p)
        The reference as applied: row ``k`` is the first row of the window step ``k`` was given.
    x_hat : ndarray (steps, n)
        What the controller saw (``measure(x(k), k)``; ``x(k)`` plus the noise, if any).
    w : ndarray (steps, n)
        Additive state disturbance that was applied (zeros without one).
    v : ndarray (steps, n)
        Measurement error ``x_hat(k) - x(k)`` (exactly the ``noise`` rows when the built-in
        noise option is used; zeros without noise or ``measure``).
    results : tuple of StepResult
        The controller's result of every step.
    y_final : ndarray (p,) or None
        The output at ``x(steps)``, after the last input.
    complete : bool
        ``False`` for the ``partial`` result attached to an exception raised mid-run.
    """

    x: np.ndarray
    u: np.ndarray
    y: np.ndarray
    r: np.ndarray
    x_hat: np.ndarray
    w: np.ndarray
    v: np.ndarray
    results: tuple
    y_final: np.ndarray | None = None
    complete: bool = True

    def __post_init__(self):
        for name in ("x", "u", "y", "r", "x_hat", "w", "v", "y_final"):
            object.__setattr__(self, name, readonly(getattr(self, name)))
        object.__setattr__(self, "results", tuple(self.results))

    @property
    def steps(self) -> int:
        return int(self.u.shape[0])

    @property
    def statuses(self) -> tuple[str, ...]:
        return tuple(res.status for res in self.results)

    @property
    def fallbacks(self) -> np.ndarray:
        """Boolean array: step ``k`` applied the fallback plan."""
        return np.array([res.fallback for res in self.results], dtype=bool)

    @property
    def n_fallbacks(self) -> int:
        return int(sum(res.fallback for res in self.results))

    @property
    def n_non_optimal(self) -> int:
        """Steps that were not :attr:`StepResult.optimal` (any other status, or a fallback)."""
        return int(sum(not res.optimal for res in self.results))

    @property
    def all_optimal(self) -> bool:
        """Every step's problem was solved to optimality and the solver's plan applied."""
        return all(res.optimal for res in self.results)

    @property
    def all_admissible(self) -> bool:
        """Every step applied a plan that satisfies all constraints (optimal or fallback)."""
        return all(res.admissible for res in self.results)

    @property
    def all_ok(self) -> bool:
        """Deprecated name of :attr:`all_admissible`."""
        warnings.warn(
            "ClosedLoopResult.all_ok is deprecated; use all_admissible",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.all_admissible

    @property
    def cost(self) -> np.ndarray:
        """Cost of each step's applied plan."""
        return np.array([res.cost for res in self.results], dtype=float)

    @property
    def costs(self) -> np.ndarray:
        """Deprecated name of :attr:`cost`."""
        warnings.warn(
            "ClosedLoopResult.costs is deprecated; use cost", DeprecationWarning, stacklevel=2
        )
        return self.cost

    @property
    def solve_times(self) -> np.ndarray:
        return np.array([res.solve_time for res in self.results], dtype=float)

    @property
    def iterations(self) -> np.ndarray:
        return np.array([res.iterations for res in self.results], dtype=int)

    @property
    def r_tilde(self) -> np.ndarray:
        """Artificial reference of each step (NaN rows where a controller has none)."""
        p = self.r.shape[1] if self.r.ndim == 2 else 1
        rows = [np.full(p, np.nan) if res.r_tilde is None else res.r_tilde for res in self.results]
        return np.array(rows, dtype=float).reshape(self.steps, -1)

    def constraint_violation(self, X, U) -> float:
        """Largest violation of ``x(k) ∈ X`` (k = 0..steps) and ``u(k) ∈ U`` by the closed loop.

        A signed distance for each (unit-normalised) constraint row; 0 when all hold.
        """
        vx = Rows(X).violation(self.x)
        vu = Rows(U).violation(self.u) if self.steps else 0.0
        return max(vx, vu)

    # -- files ---------------------------------------------------------------------------------
    def save(self, path) -> Path:
        """Write the run to ``path`` (numpy ``.npz``, no pickles): every array, the per-step
        results and a JSON header.  :meth:`load` reads it back exactly."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        arrays = {f"cl_{k}": getattr(self, k) for k in ("x", "u", "y", "r", "x_hat", "w", "v")}
        if self.y_final is not None:
            arrays["cl_y_final"] = self.y_final
        scalars = {}
        for f in fields(StepResult):
            name = f.name
            if name in StepResult._ARRAYS:
                st = _stack(self.results, name)
                if st is not None:
                    arrays[f"step_{name}"] = st
            else:
                scalars[name] = [_plain(getattr(r, name)) for r in self.results]
        header = {
            "format": _FORMAT,
            "version": _VERSION,
            "complete": self.complete,
            "steps": self.steps,
            "step_scalars": scalars,
        }
        arrays["header"] = np.array(json.dumps(header, allow_nan=True))
        with open(path, "wb") as fh:
            np.savez_compressed(fh, **arrays)
        return path

    @classmethod
    def load(cls, path) -> ClosedLoopResult:
        """Read a run written by :meth:`save`."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                data = {k: z[k] for k in z.files}
            header = json.loads(str(data["header"]))
        except (OSError, ValueError, KeyError) as exc:
            raise FormatError(f"{path} is not a file written by ClosedLoopResult.save ({exc})") from None
        if header.get("format") != _FORMAT:
            raise FormatError(f"{path}: not a {_FORMAT} file (format {header.get('format')!r})")
        steps = int(header["steps"])
        scal = header["step_scalars"]
        results = []
        for k in range(steps):
            kw = {name: vals[k] for name, vals in scal.items()}
            for name in StepResult._ARRAYS:
                key = f"step_{name}"
                kw[name] = data[key][k] if key in data else None
            results.append(StepResult(**kw))
        return cls(
            x=data["cl_x"],
            u=data["cl_u"].reshape(steps, -1),
            y=data["cl_y"].reshape(steps, -1),
            r=data["cl_r"].reshape(steps, -1),
            x_hat=data["cl_x_hat"].reshape(steps, -1),
            w=data["cl_w"].reshape(steps, -1),
            v=data["cl_v"].reshape(steps, -1),
            results=tuple(results),
            y_final=data.get("cl_y_final"),
            complete=bool(header["complete"]),
        )
