"""The command line: the compute subcommand on the thesis' SISO file, errors, and the main job's rows."""

from __future__ import annotations

from pathlib import Path

from invsets import Polytope
from invsets.__main__ import main
from invsets.report import Row, format_table

ROOT = Path(__file__).resolve().parent.parent


def test_compute_writes_the_thesis_sets(tmp_path, capsys):
    assert main(["compute", str(ROOT / "docs/examples/siso.toml"), "--out", str(tmp_path)]) == 0
    T = Polytope.load(tmp_path / "T.json")
    Sb = Polytope.load(tmp_path / "Sbar.json")
    assert (T.n_facets, T.n_vertices, Sb.n_facets, Sb.n_vertices) == (12, 20, 6, 6)
    summary = (tmp_path / "summary.txt").read_text()
    assert "exactly invariant: True" in summary and "tolerance" in summary
    assert (tmp_path / "sets.png").stat().st_size > 10_000


def test_compute_reports_bad_files(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('A = [[1.0]]\nB = [[1.0]]\nC = [[1.0]]\nalphas = [[1.0]]\n[X]\nlo=[-1.0]\n')
    assert main(["compute", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "missing key 'U'" in capsys.readouterr().err
    bad.write_text('A = [[0.5]]\nB = [[1.0]]\nC = [[1.0]]\nalphas = [[2.0]]\n[X]\nlo=[-1.0]\nhi=[1.0]\n'
                   '[U]\nlo=[-1.0]\nhi=[1.0]\n')
    assert main(["compute", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "last (highest-power) coefficient 1" in capsys.readouterr().err


def test_format_table():
    txt = format_table([Row("a", "1", "1", True), Row("bb", "2", "3", False)])
    assert txt.splitlines()[2].endswith("✓") and txt.splitlines()[3].endswith("✗")


def test_thesis_rows_all_agree():
    from invsets.thesis import thesis_rows

    rows = thesis_rows(None)
    assert rows and all(r.ok for r in rows), format_table([r for r in rows if not r.ok])
