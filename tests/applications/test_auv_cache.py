"""The chapter-5 solver settings and the cache loader of table 5.2 (hand-made files)."""

import argparse
import json

import pytest

from applications.auv import cli
from applications.auv.cache import load_runs, solver_of
from applications.auv.experiment import SETTINGS, SLSQP_SETTINGS, solver_settings
from invsets.errors import ParameterError


def test_default_solver_is_sqp_and_slsqp_stays_available():
    assert SETTINGS.solver == "sqp" and SETTINGS.project_inputs
    assert SLSQP_SETTINGS.solver == "slsqp"
    s = solver_settings("slsqp", tol=1e-10, max_iterations=7)
    assert (s.solver, s.tol, s.max_iterations) == ("slsqp", 1e-10, 7)
    with pytest.raises(ParameterError, match="'sqp' or 'slsqp'"):
        solver_settings("npsol")
    ap = argparse.ArgumentParser()
    cli.add_arguments(ap)
    assert ap.parse_args([]).solver == "sqp"
    assert ap.parse_args(["--solver", "slsqp"]).solver == "slsqp"
    # the solver is not a 'variant' of the thesis' set-up (it is G5.16 either way)
    assert cli._variant(ap.parse_args(["--solver", "slsqp"])) == {}


def _run(rho, seed, rms, **extra):
    return dict(scenario="perturbed" if seed is not None else "nominal", rho=rho, seed=seed, rms=rms, **extra)


def test_load_runs_filters_solver_operator_variant_and_checks_duplicates(tmp_path):
    # session-2 file: no solver entry -> slsqp; one study run with variant solver=sqp
    (tmp_path / "nominal.json").write_text(json.dumps(dict(operator="thesis", variant={}, runs=[
        _run(0.9, None, 0.2), _run(0.8, None, 0.19, variant={"solver": "sqp"})])))
    (tmp_path / "perturbed_a.json").write_text(json.dumps(dict(operator="thesis", solver="sqp", variant={}, runs=[
        _run(0.9, 0, 0.4), _run(0.9, 1, 0.5), _run(0.9, 2, 0.6, variant={"roll": "tilt"})])))
    (tmp_path / "perturbed_b.json").write_text(json.dumps(dict(operator="consistent", solver="sqp", runs=[
        _run(0.6, 0, 0.3)])))
    assert solver_of({}, {}) == "slsqp" and solver_of({"solver": "sqp"}, {}) == "sqp"
    got = {(r["scenario"], r["rho"], r["seed"]) for r in load_runs(tmp_path, "sqp")}
    assert got == {("nominal", 0.8, None), ("perturbed", 0.9, 0), ("perturbed", 0.9, 1)}
    assert [r["rms"] for r in load_runs(tmp_path, "slsqp")] == [0.2]
    assert [r["rms"] for r in load_runs(tmp_path, "sqp", variant={"roll": "tilt"})] == [0.6]
    assert [r["rms"] for r in load_runs(tmp_path, "sqp", operator="consistent")] == [0.3]
    # a duplicate (same scenario, ρ, seed) with another RMS is refused
    (tmp_path / "perturbed_c.json").write_text(json.dumps(dict(operator="thesis", solver="sqp", runs=[
        _run(0.9, 1, 0.55)])))
    with pytest.raises(ValueError, match="disagrees"):
        load_runs(tmp_path, "sqp")
