"""The chapter-6 command, figures and main-job rows on a short run (the full run is the main
job's: ``./run.sh``, or ``python -m applications engine``)."""

from __future__ import annotations

import argparse

import numpy as np

from applications.engine import cli, scenario, tuning

PNG = b"\x89PNG\r\n\x1a\n"


def test_stored_tuning_is_complete_and_inside_its_box():
    rec = tuning.load()
    assert rec["RHSC"]["evaluations"] == rec["MPC"]["evaluations"]
    for name in ("RHSC", "MPC"):
        r = rec[name]
        assert (r["seed"], r["population"], r["maxiter"], r["steps"]) == (
            tuning.SEED, tuning.POPULATION, tuning.MAXITER, tuning.TUNE_STEPS)
        z = tuning.encode(name, r["params"])
        assert all(lo - 1e-12 <= v <= hi + 1e-12 for v, (lo, hi) in zip(z, tuning.BOUNDS[name]))
        assert r["J"] == min(e["J"] for e in r["log"])
    assert rec["RHSC"]["reference_errors"] == rec["MPC"]["reference_errors"]


def test_thesis_rows_and_figures_on_a_short_run(tmp_path, capsys):
    from thesis import engine

    rows = engine.thesis_rows(tmp_path, steps=10)
    names = [r.quantity for r in rows]
    assert any("claim" in q for q in names) and any("bounds" in q for q in names)
    steps_rows = [r for r in rows if "steps run" in r.quantity]
    assert len(steps_rows) == 2 and all(r.ok for r in steps_rows)
    assert all(r.ok for r in rows if "bounds" in r.quantity)
    for name in ("fig_6_2.png", "fig_6_3.png", "fig_6_4.png"):
        assert (tmp_path / name).read_bytes()[:8] == PNG


def test_command_line_prints_both_tables(tmp_path, capsys):
    p = argparse.ArgumentParser()
    cli.add_arguments(p)
    args = p.parse_args(["--steps", "6", "--workers", "1", "--json", str(tmp_path / "e.json")])
    assert cli.run(args) == 1  # 6 steps, not the thesis' 1876: that check fails
    out = capsys.readouterr().out
    assert "Table 6.1" in out and "Table 6.2" in out and "claims of the thesis" in out
    import json

    data = json.loads((tmp_path / "e.json").read_text())
    for name in ("RHSC", "MPC"):
        r = data["runs"][name]
        assert len(r["u"]) == len(r["iterations"]) == len(r["statuses"]) == 6
        assert np.asarray(r["r"]).shape == (6, 3) and r["params"] == tuning.load()[name]["params"]
    assert scenario.STEPS == 1876
