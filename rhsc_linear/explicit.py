"""Explicit RHSC and explicit tracking MPC (thesis outlook, section 8.3).

The QP of (4.22), (4.23) and (2.27), condensed (:mod:`rhsc_linear.condensed`), depends on the
measured state and the reference only through the parameter ``θ = p = [x; c]`` (``c = T r``
clipped to the range it can affect, or ``c = T θ_r`` for (2.27)), affinely, in its linear cost
term and right-hand side: it is a multiparametric QP.  :func:`explicit` solves it for every
``θ ∈ Θ = {x ∈ 𝒳, c within its clipping range, rows on the data only hold}`` at once with
:func:`invsets.parametric.solve_mpqp`; the control law is then piecewise affine over the
critical regions and a step is *point location* plus one affine map.

* :class:`ExplicitController` -- :meth:`~ExplicitController.step` (the same
  :class:`~rhsc_core.StepResult` as the online controller, so :func:`rhsc_linear.simulate` runs
  it), :meth:`~ExplicitController.evaluate` (the input only, microseconds),
  :meth:`~ExplicitController.validate` (against the online QP on random samples),
  :meth:`~ExplicitController.export_c` (one self-contained C file pair),
  :meth:`~ExplicitController.plot_slice` (2-D slices of the partition).

Point location: the facets of all regions are stacked in one matrix; one matrix-vector product
gives every facet's residual and ``numpy.maximum.reduceat`` each region's worst one; the region
with the smallest worst residual is chosen if it is at most ``1e-8`` (so a point on a shared
facet gets either neighbour's law, equal there by continuity).  The previously located region
is tried first (a closed loop stays in one region for many steps), which halves the median
cost; the answer does not depend on it.  Its cost is measured in ``benchmarks/results/explicit.md``.

Outside ``Θ`` or the feasible part of it (no region), :meth:`~ExplicitController.step` answers
with the online controller's own ``step`` (and its fallback), so the explicit controller is
never worse than the online one; :meth:`~ExplicitController.evaluate` does the same.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from invsets import Polytope
from invsets.parametric import MPQP, solve_mpqp
from rhsc_core import status as ST
from rhsc_core import validate as V
from rhsc_core.fallback import select_plan, streak_before
from rhsc_core.result import StepResult

__all__ = ["ExplicitController", "explicit"]

_LOCATE_TOL = 1e-8


def explicit(controller, *, max_regions: int = 20000, time_limit: float = 600.0, **mpqp_options):
    """The explicit form of ``controller`` (:class:`~rhsc_linear.TrackingRHSC` (4.22)/(4.23) or
    :class:`~rhsc_linear.TrackingMPC` (2.27)).

    ``max_regions``, ``time_limit`` and the other keywords go to
    :func:`invsets.parametric.solve_mpqp`; when it stops early the partition is incomplete
    (``status`` says so) and uncovered parameters are answered by the online controller.

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import examples
    >>> from rhsc_linear import TrackingRHSC
    >>> from rhsc_linear.explicit import explicit
    >>> ex = examples.siso()
    >>> ctrl = TrackingRHSC(ex.design, ex.X, ex.U, 3)
    >>> e = explicit(ctrl)
    >>> e.status, bool(abs(e.evaluate([0.0, 0.0], [0.5]) - ctrl.step([0, 0], 0.5).u).max() < 1e-8)
    ('complete', True)
    """
    return ExplicitController(controller, max_regions=max_regions, time_limit=time_limit,
                              **mpqp_options)


class ExplicitController:
    """A controller's QP solved offline for all ``θ = [x; c]``: the piecewise affine law.

    Build it with :func:`explicit`.  Attributes: ``controller`` (the online one), ``solution``
    (:class:`invsets.parametric.MPQPSolution`), ``theta_set`` (``Θ``), ``status`` (the mpQP's),
    ``n_regions``, ``solve_time`` (seconds of the mpQP).
    """

    def __init__(self, controller, *, max_regions=20000, time_limit=600.0, **mpqp_options):
        if not hasattr(controller, "condensed_qp"):
            raise TypeError("controller must be a rhsc_linear.TrackingRHSC or TrackingMPC")
        self.controller = c = controller
        cqp = c.condensed_qp
        self.n, self.m, self.p = c.n, c.m, c.p
        self._Tc, self._bounds = c._param_map()
        lo_c, hi_c = c._clip
        # Θ: x ∈ 𝒳, c in its clipping range, and the rows on the data only
        X = c.X
        k = len(lo_c)
        A = np.vstack(
            [
                np.hstack([np.asarray(X.A), np.zeros((X.A.shape[0], k))]),
                np.hstack([np.zeros((2 * k, c.n)), np.vstack([np.eye(k), -np.eye(k)])]),
                -cqp.Dp,
            ]
        )
        b = np.concatenate([np.asarray(X.b), hi_c, -lo_c, cqp.d0])
        self.theta_set = Polytope(A, b).minimal()
        self.problem = MPQP(cqp.H, cqp.F, cqp.f0, cqp.G, cqp.w0, cqp.E, self.theta_set)
        self.solution = solve_mpqp(
            self.problem, max_regions=max_regions, time_limit=time_limit, **mpqp_options
        )
        self.status = self.solution.status
        self.solve_time = self.solution.solve_time
        self._cqp = cqp
        self._build_tables()
        self._last = 0

    # -- tables ----------------------------------------------------------------------------------
    def _build_tables(self):
        cqp, regs = self._cqp, self.solution.regions
        u_rows = self.controller._qp.blocks["u"]
        u_rows = slice(u_rows.start, u_rows.start + self.m)
        Zu, Zup, zu0 = cqp.Z[u_rows], cqp.Zp[u_rows], cqp.z0[u_rows]
        d = self.problem.d
        self._Ku = np.array([Zu @ r.Kz + Zup for r in regs]).reshape(len(regs), self.m, d)
        self._ku = np.array([Zu @ r.kz + zu0 for r in regs]).reshape(len(regs), self.m)
        if regs:
            self._A = np.ascontiguousarray(np.vstack([r.A for r in regs]))
            self._b = np.concatenate([r.b for r in regs])
            sizes = [len(r.b) for r in regs]
        else:
            self._A, self._b, sizes = np.zeros((0, d)), np.zeros(0), []
        self._starts = np.cumsum([0] + sizes[:-1]).astype(np.intp)
        self._sizes = np.array(sizes, dtype=np.intp)
        # per region [A_i, -b_i; Ku_i, ku_i] [θ; 1]: the facet residuals and the input in one
        # product with the buffer [θ; 1]
        self._regMq = [
            np.ascontiguousarray(np.block([[r.A, -r.b[:, None]], [K, k[:, None]]]))
            for r, K, k in zip(regs, self._Ku, self._ku)
        ]
        self._regk = [len(r.b) for r in regs]
        self._bind()
        from .condensed import _scalar_map

        self._scalar = _scalar_map(self._Tc, self._bounds)

    def _bind(self):
        """The buffer ``[θ; 1]`` and its views ``θ = [x; c]`` (rebuilt after unpickling and
        copying, which would turn the views into copies)."""
        d = self.problem.d
        self._theta1 = np.zeros(d + 1)
        self._theta1[-1] = 1.0
        self._theta = self._theta1[:d]
        self._th_x, self._th_c = self._theta[: self.n], self._theta[self.n :]

    def __getstate__(self):
        state = self.__dict__.copy()
        for k in ("_theta1", "_theta", "_th_x", "_th_c"):
            del state[k]
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._bind()

    @property
    def n_regions(self) -> int:
        """Number of critical regions."""
        return len(self.solution.regions)

    @property
    def n_facets(self) -> int:
        """Facets stored over all regions (the size of the point-location table)."""
        return int(self._b.size)

    # -- evaluation ------------------------------------------------------------------------------
    def parameter(self, x, r) -> np.ndarray:
        """``θ = [x; clip(Tc r)]`` (an internal buffer, overwritten by the next call)."""
        self._th_x[:] = x
        if self._scalar is not None:  # one reference: Python floats beat three ufunc calls
            t, lo, hi = self._scalar
            v = t * float(r[0])
            self._theta[-1] = lo if v < lo else hi if v > hi else v
            return self._theta
        pc = self._th_c
        np.dot(self._Tc, r, out=pc)
        if self._bounds is not None:
            np.minimum(np.maximum(pc, self._bounds[0], out=pc), self._bounds[1], out=pc)
        return self._theta

    def locate(self, theta) -> int:
        """Index of the critical region of ``θ`` (``-1``: none within ``1e-8``)."""
        i = self._last
        if i < len(self._regMq):
            self._theta1[:-1] = theta  # θ may be any vector: through the buffer [θ; 1]
            y = self._regMq[i] @ self._theta1
            if max(y[: self._regk[i]].tolist(), default=-1.0) <= _LOCATE_TOL:
                return i
        return self._search(theta)

    def _search(self, theta) -> int:
        if not self._sizes.size:
            return -1
        worst = np.maximum.reduceat(self._A @ theta - self._b, self._starts)
        i = int(worst.argmin())
        if worst[i] > _LOCATE_TOL:
            return -1
        self._last = i
        return i

    def evaluate(self, x, r) -> np.ndarray:
        """The input ``u(k)`` for the state ``x`` (shape ``(n,)``) and reference ``r`` (``(p,)``).

        No argument checks (use :meth:`step` for those).  Outside the partition the online
        controller's ``step(x, r).u`` is returned.
        """
        th = self.parameter(x, r)
        i = self._last
        if i < len(self._regMq):  # the previous region first: residuals and input in one product
            y = self._regMq[i] @ self._theta1  # [A_i θ - b_i; u]; θ is a view of the buffer
            k = self._regk[i]
            if max(y[:k].tolist(), default=-1.0) <= _LOCATE_TOL:  # Python's max beats .max()
                return y[k:]
        i = self._search(th)
        if i < 0:
            return self.controller.step(x, r).u
        return self._Ku[i] @ th + self._ku[i]

    def step(self, x, r=None, *, u_prev=None, previous: StepResult | None = None) -> StepResult:
        """One step, with the online controller's signature and :class:`~rhsc_core.StepResult`.

        Inside the partition the plan is the explicit law's (``solver_status`` ``"explicit
        region <i>"``, ``iterations`` 0); outside, the online controller's ``step`` answers
        (its QP, its fallback).
        """
        c = self.controller
        x = V.vector("x", x, self.n)
        if r is None or np.ndim(r) == 2:
            r = V.reference_window(r, self.p, 1)[0]
        else:
            r = V.vector("r", r, self.p)
        t0 = time.perf_counter()
        th = self.parameter(x, r).copy()
        i = self.locate(th)
        if i < 0:
            return c.step(x, r, u_prev=u_prev, previous=previous)
        previous = c._previous(previous, c.N)
        reg = self.solution.regions[i]
        z = self._cqp.z(reg.z(th), th)
        resid = c._qp.residual(z, th)
        plan = c._plan(*c._unpack(z, x), r, resid)
        choice = select_plan(
            ST.OPTIMAL,
            plan,
            lambda: c._plan(*c._fallback_plan(x, r, previous), r),
            tol=c.settings.check_tol,
            policy=c.fallback_policy,
            compare_costs=False,
            streak=streak_before(previous),
        )
        wall = time.perf_counter() - t0
        xs, aux = choice.plan.x, choice.plan.aux
        return c._result(
            choice,
            previous,
            solve_time=wall,
            iterations=0,
            solver_status=f"explicit region {i}",
            message=choice.note,
            y_pred=xs @ c.C.T,
            s_pred=c._sliding(xs, aux),
            reference=r,
            r_tilde=c._r_tilde(xs, aux),
            theta_tilde=c._theta(aux),
            solver_time=wall,
            max_violation=resid,
            candidate_cost=None if choice.candidate is None else float(choice.candidate.cost),
        )

    def output(self, x) -> np.ndarray:
        """``y = C x`` (as the online controller)."""
        return self.controller.output(x)

    # -- validation ------------------------------------------------------------------------------
    def validate(self, n_samples: int = 2000, seed: int = 0, r_range=None) -> dict:
        """Compare the explicit law with the online QP at random ``(x, r)``.

        ``x`` uniform in 𝒳 (rejection from its bounding box), ``r`` uniform in ``r_range``
        (``(lo, hi)`` per output; default: the outputs whose ``c`` spans the clipping range).
        The online answer is the condensed QP by DAQP at tight tolerances (``compile()``),
        checked to be optimal.

        Returns
        -------
        dict
            ``samples``, ``feasible`` (online optimal), ``covered`` (feasible and located),
            ``uncovered`` (feasible, not located: should be 0 for a complete partition),
            ``max_abs_du`` (largest input difference where both exist), ``worst`` (its
            ``(x, r)``), ``spurious`` (located but the online QP is infeasible).
        """
        c = self.controller
        rng = np.random.default_rng(seed)
        X = c.X
        lo = np.array([-X.support(-e) for e in np.eye(self.n)])
        hi = np.array([X.support(e) for e in np.eye(self.n)])
        if r_range is None:
            Ti = np.linalg.pinv(self._Tc)
            ends = np.array([Ti @ self._bounds_or_clip()[0], Ti @ self._bounds_or_clip()[1]])
            r_lo, r_hi = ends.min(axis=0), ends.max(axis=0)
        else:
            r_lo, r_hi = (np.asarray(v, dtype=float).reshape(self.p) for v in r_range)
        online = c.with_settings(backend="daqp", tol_feas=1e-10)
        out = dict(samples=0, feasible=0, covered=0, uncovered=0, max_abs_du=0.0, worst=None,
                   spurious=0)
        while out["samples"] < n_samples:
            x = rng.uniform(lo, hi)
            if not X.contains(x):
                continue
            r = rng.uniform(r_lo, r_hi)
            out["samples"] += 1
            th = self.parameter(x, r).copy()
            i = self.locate(th)
            res = online.step(x, r)
            if res.optimal:
                out["feasible"] += 1
                if i < 0:
                    out["uncovered"] += 1
                    continue
                out["covered"] += 1
                du = float(np.abs(self._Ku[i] @ th + self._ku[i] - res.u).max())
                if du > out["max_abs_du"]:
                    out["max_abs_du"], out["worst"] = du, (x.tolist(), r.tolist())
            elif i >= 0 and res.status == ST.INFEASIBLE:
                out["spurious"] += 1
        return out

    def _bounds_or_clip(self):
        return self._bounds if self._bounds is not None else self.controller._clip

    # -- C export ------------------------------------------------------------------------------
    def export_c(self, directory, name: str = "explicit_rhsc") -> tuple[Path, Path]:
        """Write ``<name>.h`` and ``<name>.c``: the evaluator in plain C99 (no dependencies).

        ``int <name>_evaluate(const double *x, const double *r, double *u)`` computes
        ``θ = [x; clip(Tc r)]``, finds the region by the same rule as :meth:`locate` (smallest
        worst facet residual, at most ``1e-8``, without the last-region shortcut) and writes
        ``u``; it returns the region index, or ``-1`` (``u`` untouched) outside the partition.
        """
        if not name.isidentifier():
            raise ValueError(f"name must be a C identifier, got {name!r}")
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        d, m, n, R = self.problem.d, self.m, self.n, self.n_regions
        k = d - n
        lo, hi = self._bounds_or_clip()
        clip = 1 if self._bounds is not None else 0

        def arr(v):
            v = np.asarray(v, dtype=float).ravel()
            if v.size == 0:
                return "{0.0}"
            return "{" + ", ".join(repr(float(t)) for t in v) + "}"

        def iarr(v):
            v = np.asarray(v, dtype=int).ravel()
            return "{" + ", ".join(str(int(t)) for t in v) + "}" if v.size else "{0}"

        up = name.upper()
        h = (
            f"/* {name}.h: explicit controller exported by rhsc_linear.explicit "
            f"({R} regions). */\n"
            f"#ifndef {up}_H\n#define {up}_H\n"
            f"#define {up}_NX {n}\n#define {up}_NR {self.p}\n#define {up}_NU {m}\n"
            f"#define {up}_NREGIONS {R}\n"
            f"int {name}_evaluate(const double *x, const double *r, double *u);\n"
            f"#endif\n"
        )
        ends = np.concatenate([self._starts, [self._b.size]]) if R else np.zeros(1, dtype=int)
        c_src = f"""/* {name}.c: explicit controller exported by rhsc_linear.explicit.
 * theta = [x; clip(Tc r, lo, hi)]; region j: A[s_j..s_(j+1)) theta <= b + 1e-8;
 * u = Ku[j] theta + ku[j].  {R} regions, {self._b.size} facets, theta in R^{d}. */
#include "{name}.h"

static const double Tc[{max(k * self.p, 1)}] = {arr(self._Tc)};
static const double c_lo[{max(k, 1)}] = {arr(lo)};
static const double c_hi[{max(k, 1)}] = {arr(hi)};
static const int do_clip = {clip};
static const int starts[{R + 1}] = {iarr(ends)};
static const double A[{max(self._b.size * d, 1)}] = {arr(self._A)};
static const double b[{max(self._b.size, 1)}] = {arr(self._b)};
static const double Ku[{max(R * m * d, 1)}] = {arr(self._Ku)};
static const double ku[{max(R * m, 1)}] = {arr(self._ku)};

int {name}_evaluate(const double *x, const double *r, double *u)
{{
    double th[{d}];
    int i, j, q, best = -1;
    double best_worst = 1e300;
    for (i = 0; i < {n}; ++i) th[i] = x[i];
    for (i = 0; i < {k}; ++i) {{
        double s = 0.0;
        for (j = 0; j < {self.p}; ++j) s += Tc[i * {self.p} + j] * r[j];
        if (do_clip) {{
            if (s < c_lo[i]) s = c_lo[i];
            if (s > c_hi[i]) s = c_hi[i];
        }}
        th[{n} + i] = s;
    }}
    for (q = 0; q < {R}; ++q) {{
        double worst = -1e300;
        for (i = starts[q]; i < starts[q + 1]; ++i) {{
            double s = -b[i];
            for (j = 0; j < {d}; ++j) s += A[i * {d} + j] * th[j];
            if (s > worst) worst = s;
        }}
        if (worst < best_worst) {{ best_worst = worst; best = q; }}
    }}
    if (best < 0 || best_worst > {_LOCATE_TOL!r}) return -1;
    for (i = 0; i < {m}; ++i) {{
        double s = ku[best * {m} + i];
        for (j = 0; j < {d}; ++j) s += Ku[(best * {m} + i) * {d} + j] * th[j];
        u[i] = s;
    }}
    return best;
}}
"""
        hp, cp = directory / f"{name}.h", directory / f"{name}.c"
        hp.write_text(h)
        cp.write_text(c_src)
        return hp, cp

    # -- plots ----------------------------------------------------------------------------------
    def plot_slice(self, ax=None, *, dims=(0, 1), fixed=None, color_by="input",
                   return_artists: bool = False, **style):
        """Draw the 2-D slice of the partition through ``θ[other dims] = fixed``.

        ``dims`` are the two coordinates of ``θ = [x; c]`` drawn; ``fixed`` gives the values of
        the others (default: 0 for states, the first clipped ``c`` of ``r = 0``).  Regions are
        coloured by the input at their slice's centre (``color_by="input"``) or by index.
        Returns the axes; with ``return_artists=True`` a dict ``{region index: Polygon}`` of
        the patches drawn (regions whose slice is empty or lower-dimensional are left out).
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        d = self.problem.d
        dims = tuple(int(i) for i in dims)
        others = [i for i in range(d) if i not in dims]
        if fixed is None:
            base = self.parameter(np.zeros(self.n), np.zeros(self.p)).copy()
            fixed = [base[i] for i in others]
        fixed = np.asarray(fixed, dtype=float).reshape(len(others))
        cmap = plt.get_cmap("coolwarm" if color_by == "input" else "tab20")
        us = []
        polys = []
        for i, reg in enumerate(self.solution.regions):
            P = reg.polytope
            S = P.slice(others, fixed) if others else P
            if S.is_empty or not S.is_full_dim:
                continue
            ctr = np.asarray(S.chebyshev_center()[0], dtype=float)
            th = np.zeros(d)
            th[list(dims)] = ctr
            th[others] = fixed
            us.append(float((self._Ku[i] @ th + self._ku[i])[0]))
            polys.append((i, S))
        artists = {}
        if polys:
            umin, umax = min(us), max(us)
            for (i, S), u in zip(polys, us):
                t = (u - umin) / (umax - umin) if umax > umin else 0.5
                col = cmap(t) if color_by == "input" else cmap(i % 20)
                artists[i] = S.plot(ax, facecolor=col, edgecolor="k", linewidth=0.3,
                                    return_artist=True, **style)
        names = [f"x{i + 1}" for i in range(self.n)] + [f"c{i + 1}" for i in range(d - self.n)]
        ax.set_xlabel(names[dims[0]])
        ax.set_ylabel(names[dims[1]])
        where = ", ".join(f"{names[i]} = {float(v):.3g}" for i, v in zip(others, fixed))
        ax.set_title(f"{self.n_regions} regions; slice {where}")
        return artists if return_artists else ax

    def __repr__(self) -> str:
        return (
            f"ExplicitController({self.controller!r}, {self.n_regions} regions, "
            f"status {self.status}, mpQP {self.solve_time:.2f} s)"
        )
