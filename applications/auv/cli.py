"""``python -m applications auv [--json PATH] [--seeds ...]``: table 5.2, thesis beside computed.

Runs the closed loops of section 5.4 (five tunings ρ, nominal and perturbed; the perturbed ones
once per noise seed, the table shows the mean over seeds, G5.11), prints table 5.2 as
*thesis · computed · ratio* with the checks of issue 11, and writes every run to ``--json``
(ρ, scenario, seed, RMS, whether segment D–E was reached, true positions, inputs and segment at
every controller sample, solve and step times).
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace

import numpy as np

from .experiment import HORIZON, RHOS, SCENARIOS, STEPS, THESIS_TABLE_5_2, solver_settings
from .experiment import run as run_once
from .model import AUVParameters

__all__ = ["add_arguments", "run_table", "format_table", "summarise", "run"]


def add_arguments(parser) -> None:
    parser.add_argument("--json", metavar="PATH", help="write every run (traces included) to PATH")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4],
                        help="noise seeds of the perturbed scenario (default 0 1 2 3 4)")
    parser.add_argument("--rhos", type=float, nargs="+", default=list(RHOS), help="tunings ρ")
    parser.add_argument("--scenarios", nargs="+", default=["nominal", "perturbed"],
                        choices=["nominal", "perturbed"])
    parser.add_argument("--operator", default="thesis", choices=["thesis", "consistent"],
                        help="thesis: first-order (5.14) in relative_degree='at_least' mode; "
                        "consistent: second-order (z - ρ)² matching relative degree 3")
    parser.add_argument("--steps", type=int, default=STEPS, help="controller samples (300 = 30 s)")
    parser.add_argument("--no-progress", action="store_true", help="no progress display")
    g = parser.add_argument_group("variants (studies of applications/auv/NOTES.md, not the thesis' setup)")
    g.add_argument("--bound", type=float, default=None,
                   help="bound on |τ_θ̇|, |τ_ψ̇| (rad/s²) for every scenario (default: 25 nominal, 10 perturbed)")
    g.add_argument("--da-scale", type=float, default=1.5,
                   help="D_A factor of the perturbed controller model (G5.6: 1.5; variant 0.5)")
    g.add_argument("--roll", default="euler", choices=["euler", "tilt"],
                   help="angle of the roll loop (5.10): euler = φ of (5.11); tilt = cos θ · φ")
    g.add_argument("--tol", type=float, default=1e-8, help="solver tolerance (SLSQP ftol)")
    g.add_argument("--max-iterations", type=int, default=100, help="solver iteration limit")
    g.add_argument("--horizon", type=int, default=HORIZON, help="horizon N (thesis: 8)")
    parser.add_argument("--solver", default="sqp", choices=["sqp", "slsqp"],
                        help="NLP solver: sqp (default: rhsc_nonlinear's SQP with DAQP subproblems, G5.16) "
                        "or slsqp (scipy's SLSQP, the set-up of the first sessions)")
    g.add_argument("--sigma", type=float, default=None,
                   help="position noise σ (m) of the perturbed scenario (default 0.1)")
    g.add_argument("--exact-model", action="store_true",
                   help="perturbed scenario with the controller's model = plant (noise and bound only)")


def _variant(args) -> dict:
    """The non-default options of ``args`` (empty for the thesis' setup)."""
    defaults = dict(bound=None, da_scale=1.5, roll="euler", tol=1e-8, max_iterations=100, horizon=HORIZON,
                    sigma=None, exact_model=False)
    return {k: getattr(args, k) for k, v in defaults.items() if getattr(args, k, v) != v}


def run_table(rhos, scenarios, seeds, kind="thesis", steps=STEPS, progress=True, stream=sys.stderr,
              variant=None, solver="sqp"):
    """All runs, in order; ``progress`` shows one line per run and a bar within it.

    ``variant``: non-default options (keys of :func:`_variant`: ``bound``, ``da_scale``,
    ``roll``, ``tol``, ``max_iterations``, ``horizon``, ``sigma``, ``exact_model``), stored with
    every run; ``solver``: ``"sqp"`` (default, :data:`~applications.auv.experiment.SETTINGS`) or
    ``"slsqp"``, stored as the run's ``solver``.
    """
    variant = {} if variant is None else dict(variant)
    prm = AUVParameters(roll=variant.get("roll", "euler"))
    if "solver" in variant:  # the JSON of session 2 stored the solver as a variant
        solver = variant.pop("solver")
    settings = solver_settings(solver, tol=variant.get("tol", 1e-8),
                               max_iterations=variant.get("max_iterations", 100))
    N = variant.get("horizon", HORIZON)
    plan = [(sc, rho, None if sc == "nominal" else s)
            for sc in scenarios for rho in rhos for s in ([0] if sc == "nominal" else seeds)]
    out = []
    t0 = time.perf_counter()
    for i, (sc, rho, seed) in enumerate(plan):
        label = f"[{i + 1}/{len(plan)}] {sc} ρ={rho} seed={seed}"

        def bar(k, n, _res, label=label):
            if progress and (k % 10 == 0 or k == n - 1):
                done = int(30 * (k + 1) / n)
                stream.write(f"\r{label} [{'#' * done}{'.' * (30 - done)}] {k + 1}/{n} "
                             f"{time.perf_counter() - t0:6.0f} s")
                stream.flush()

        scen = SCENARIOS[sc]
        if sc == "perturbed":
            scen = replace(scen, da_scale=variant.get("da_scale", 1.5),
                           perturbed_model=not variant.get("exact_model", False),
                           noise_sigma=scen.noise_sigma if variant.get("sigma") is None else variant["sigma"])
        if variant.get("bound") is not None:
            scen = replace(scen, bound=variant["bound"])
        r = run_once(rho, scen, 0 if seed is None else seed, kind=kind, steps=steps, progress=bar,
                     prm=prm, settings=settings, N=N, variant=variant)
        if progress:
            stream.write(f"\r{label}: RMS {r.rms:.4f} m, D–E {'yes' if r.reached_DE else 'no'}, "
                         f"median step {1e3 * np.nanmedian(r.step_times):.0f} ms{' ' * 20}\n")
        out.append(r)
    return out


def summarise(runs) -> dict:
    """Per (scenario, ρ): mean RMS over seeds, all/any reached D–E, bound and norm checks."""
    table = {}
    for r in runs:
        table.setdefault((r.scenario, r.rho), []).append(r)
    summ = {}
    for (sc, rho), rs in table.items():
        each = np.array([r.rms for r in rs])
        summ[(sc, rho)] = dict(
            rms=float(np.mean(each)),
            rms_each=each.tolist(),
            rms_std=float(np.std(each, ddof=1)) if len(rs) > 1 else 0.0,
            rms_min=float(np.min(each)),
            rms_max=float(np.max(each)),
            seeds=[r.seed for r in rs],
            reached_each=[bool(r.reached_DE) for r in rs],
            reached_all=all(r.reached_DE for r in rs),
            reached_count=sum(r.reached_DE for r in rs),
            runs=len(rs),
            within_bounds=all(np.max(np.abs(r.u)) <= r.bound + 1e-9 for r in rs),
            quaternion_ok=all(np.max(np.abs(np.linalg.norm(r.x[:, 3:7], axis=1) - 1)) <= 1e-9 for r in rs),
            median_step_ms=float(1e3 * np.nanmedian(np.concatenate([r.step_times for r in rs]))),
            mean_iterations=float(np.mean(np.concatenate([r.iterations for r in rs]))),
        )
    return summ


def format_table(summ) -> str:
    """Table 5.2 as thesis · computed · ratio, then the checks of issue 11."""
    lines = ["Table 5.2 -- RMS cross-track error (m): thesis · computed · ratio "
             "(perturbed: mean over seeds; 'fail' = D–E not reached in 30 s)"]
    for sc in ("nominal", "perturbed"):
        for rho in RHOS:
            if (sc, rho) not in summ:
                continue
            s = summ[(sc, rho)]
            th = THESIS_TABLE_5_2[sc][rho]
            comp = f"{s['rms']:.4f}"
            if s["runs"] > 1:
                comp += f" ± {s['rms_std']:.4f} [{s['rms_min']:.4f}, {s['rms_max']:.4f}]"
            comp += "" if s["reached_all"] else f" (D–E {s['reached_count']}/{s['runs']})"
            ratio = f"{s['rms'] / th:.3f}" if th else "--"
            lines.append(f"  {sc:9s} ρ={rho:<6} {('fail' if th is None else f'{th:.4f}'):>7} · {comp:>18} · {ratio}")
    if any(s["runs"] > 1 for s in summ.values()):
        lines.append("  (several seeds: mean ± sample standard deviation [min, max])")
    lines.append("Checks:")
    nom = [(rho, summ[("nominal", rho)]) for rho in RHOS if ("nominal", rho) in summ]
    if nom:
        rms = [s["rms"] for _, s in nom]
        lines.append(f"  nominal all reach D–E: {all(s['reached_all'] for _, s in nom)}")
        lines.append(f"  nominal RMS strictly decreasing in ρ order given: "
                     f"{all(a > b for a, b in zip(rms, rms[1:], strict=False))}")
        lines.append(f"  nominal within ±25 % of the thesis: "
                     f"{all(abs(s['rms'] / THESIS_TABLE_5_2['nominal'][r] - 1) <= 0.25 for r, s in nom)}")
    for rho in (0.975, 0.95, 0.9):
        if ("perturbed", rho) in summ and ("nominal", rho) in summ:
            p, n = summ[("perturbed", rho)], summ[("nominal", rho)]
            lines.append(f"  perturbed ρ={rho}: reaches D–E {p['reached_all']}, "
                         f"RMS ≥ nominal - 0.01: {p['rms'] >= n['rms'] - 0.01}")
    for rho in (0.8, 0.6):
        if ("perturbed", rho) in summ:
            p = summ[("perturbed", rho)]
            lines.append(f"  thesis 'fail' at ρ={rho}: {'reproduced' if not p['reached_all'] else 'not reproduced'}"
                         f" (D–E reached in {p['reached_count']}/{p['runs']} seeds)")
    lines.append(f"  inputs within bounds: {all(s['within_bounds'] for s in summ.values())}; "
                 f"plant |q| within 1 ± 1e-9: {all(s['quaternion_ok'] for s in summ.values())}")
    lines.append("  median step time (ms) / mean solver iterations: " + ", ".join(
        f"{k[0][:3]} {k[1]}: {s['median_step_ms']:.0f}/{s['mean_iterations']:.1f}" for k, s in summ.items()))
    return "\n".join(lines)


def run(args) -> int:
    variant = _variant(args)
    runs = run_table(args.rhos, args.scenarios, args.seeds, args.operator, args.steps,
                     progress=not args.no_progress, variant=variant, solver=args.solver)
    summ = summarise(runs)
    print(f"solver: {args.solver}")
    if variant:
        print(f"VARIANT (not the thesis' setup): {variant}")
    print(format_table(summ))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(operator=args.operator, solver=args.solver, steps=args.steps, seeds=args.seeds,
                           variant=variant,
                           summary=[dict(scenario=k[0], rho=k[1], **v) for k, v in summ.items()],
                           runs=[r.to_json() for r in runs]), fh)
        print(f"wrote {args.json}")
    return 0
