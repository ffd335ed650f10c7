"""The command line: the compute subcommand on the thesis' SISO file, errors, the moved thesis command.

The main job's rows and table are tested in tests/test_thesis.py (the ``thesis/`` harness).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from invsets import Polytope
from invsets.__main__ import main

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


@pytest.mark.parametrize("argv", [["thesis"], ["thesis", "--figdir", "somewhere"], ["thesis", "-h"]])
def test_thesis_command_moved_to_python_m_thesis(tmp_path, capsys, monkeypatch, argv):
    # the harness sits above the libraries: invsets only points to it (exit status 2)
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert "python -m thesis" in err and "./run.sh" in err
    assert not list(tmp_path.iterdir())  # nothing computed, nothing written


SYSTEM = """A = [[0.7, 0.5], [-0.8, 1.6]]
B = [[0.0], [0.7]]
C = [[1.0, 0.0]]
alphas = [[-0.6, 1.0]]
[X]
lo = [-1.0, -1.0]
hi = [1.0, 1.0]
[U]
lo = [-1.0]
hi = [1.0]
"""


@pytest.mark.parametrize(
    "options, expected",
    [
        ('tol = "abc"', "[options] tol must be a finite number >= 0, got 'abc'"),
        ("tol = -1.0", "[options] tol must be a finite number >= 0, got -1.0"),
        ("tol = nan", "[options] tol must be a finite number >= 0, got nan"),
        ("tol = true", "[options] tol must be a finite number >= 0, got True"),
        ('contraction = "x"', "[options] contraction must be a number strictly between 0 and 1"),
        ("contraction = 1.5", "[options] contraction must be a number strictly between 0 and 1, got 1.5"),
        ("contraction = 0", "[options] contraction must be a number strictly between 0 and 1, got 0"),
        ("max_iter = 0", "[options] max_iter must be an integer >= 1, got 0"),
        ("max_iter = 2.5", "[options] max_iter must be an integer >= 1, got 2.5"),
        ('max_iter = "500"', "[options] max_iter must be an integer >= 1, got '500'"),
        ("tolerance = 1e-6", "unknown option(s) 'tolerance' under [options]"),
    ],
)
def test_bad_options_give_one_line_and_exit_status_2(tmp_path, capsys, options, expected):
    # these used to end in a raw traceback with exit status 1 (or, for max_iter = 2.5 and an
    # unknown key, to be silently truncated / ignored)
    f = tmp_path / "sys.toml"
    f.write_text(SYSTEM + "[options]\n" + options + "\n")
    out = tmp_path / "o"
    assert main(["compute", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ") and "Traceback" not in err
    assert expected in err and str(f) in err
    assert not out.exists()  # nothing written for a rejected file


def test_options_must_be_a_table(tmp_path, capsys):
    f = tmp_path / "sys.json"
    f.write_text('{"A": [[0.5]], "B": [[1.0]], "C": [[1.0]], "alphas": [[1.0]],'
                 ' "X": {"lo": [-1], "hi": [1]}, "U": {"lo": [-1], "hi": [1]}, "options": 5}')
    assert main(["compute", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "[options] must be a table" in err


def test_non_utf8_file_is_a_format_error(tmp_path, capsys):
    f = tmp_path / "sys.toml"
    f.write_bytes(b"A = [[0.5]]\n# \xff\xfe\n")
    assert main(["compute", str(f), "--out", str(tmp_path / "o")]) == 2
    assert "cannot parse" in capsys.readouterr().err


def test_good_options_are_used(tmp_path, capsys):
    from invsets.cli import load_system

    f = tmp_path / "sys.toml"
    f.write_text(SYSTEM + "[options]\ntol = 1e-5\nmax_iter = 7\ncontraction = 0.9\n")
    assert load_system(f)[3] == {"tol": 1e-5, "max_iter": 7, "contraction": 0.9}
    # max_iter = 7 is too few steps for the tolerance stop: reported, exit status 0
    assert main(["compute", str(f), "--out", str(tmp_path / "o")]) == 0
    summary = (tmp_path / "o" / "summary.txt").read_text()
    assert "T: max_iter after 7 steps" in summary and "exactly invariant: True" in summary


@pytest.mark.parametrize(
    "edit, expected",
    [
        (lambda s: "tol = 1e-2\n" + s, "unknown key(s) 'tol'"),  # an option outside [options]
        (lambda s: s.replace("alphas = [[-0.6, 1.0]]", "alphas = [[-0.6, 1.0]]\npoles = [[0.6]]"),
         "either 'alphas' or 'poles', not both"),
        (lambda s: s.replace("lo = [-1.0, -1.0]", 'lo = ["a", "b"]'), "[X] lo must hold numbers only"),
        (lambda s: s.replace("hi = [1.0]\n", "hi = [1.0]\nA = [[1.0]]\n"), "[U] needs exactly lo and hi"),
        (lambda s: s.replace("alphas = [[-0.6, 1.0]]", "poles = 0.6"), "poles must be a list of lists"),
        (lambda s: s.replace("B = [[0.0], [0.7]]", "B = [[false], [0.7]]"), "B must hold numbers only"),
    ],
)
def test_ambiguous_or_mistyped_files_are_refused_in_one_line(tmp_path, capsys, edit, expected):
    # each of these was silently ignored, taken as numbers, or ended in a traceback (audit)
    f = tmp_path / "sys.toml"
    f.write_text(edit(SYSTEM))
    assert main(["compute", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ") and expected in err and str(f) in err


def test_file_type_output_directory_and_the_list_of_written_files(tmp_path, capsys):
    txt = tmp_path / "sys.txt"
    txt.write_text(SYSTEM)
    assert main(["compute", str(txt), "--out", str(tmp_path / "o")]) == 2
    assert "name the file *.toml or *.json" in capsys.readouterr().err
    upper = tmp_path / "sys.TOML"  # the suffix is read case-insensitively
    upper.write_text(SYSTEM)
    blocker = tmp_path / "afile"
    blocker.write_text("")
    assert main(["compute", str(upper), "--out", str(blocker)]) == 2  # --out names a file
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot create the output directory" in err
    out = tmp_path / "o2"
    out.mkdir()
    (out / "T_contractive.json").write_text("stale")  # from an earlier run with contraction
    assert main(["compute", str(upper), "--out", str(out)]) == 0
    wrote = [line for line in capsys.readouterr().out.splitlines() if line.startswith("wrote ")][0]
    assert "T_contractive" not in wrote and "T.json" in wrote and "summary.txt" in wrote


MIMO = ROOT / "docs/examples/mimo.toml"


def _counts(out):
    """(inequalities of T, of Sbar) from the printout."""
    rows = {line.split(":")[0]: line for line in out.splitlines() if " inequalities=" in line}
    return tuple(int(rows[k].split("inequalities=")[1].split()[0]) for k in ("T", "Sbar"))


def test_mimo_example_file_gives_the_thesis_counts(tmp_path, capsys):
    # thesis 4.4.2: G = [[-0.3, 1, 0], [0, 0, 1]], H = diag(0.7, 1), 𝒯 16 constraints, 𝒮̄ 8
    assert main(["compute", str(MIMO), "--out", str(tmp_path), "--quiet"]) == 0
    out, err = capsys.readouterr()
    assert _counts(out) == (16, 8)
    assert "relative_degrees=(2, 1)" in out and "G = [[-0.3, 1.0, 0.0], [0.0, 0.0, 1.0]]" in out
    assert "H = [[0.7, 0.0], [0.0, 1.0]]" in out
    assert err == ""  # --quiet: no progress lines
    assert Polytope.load(tmp_path / "T.json").n == 5 and (tmp_path / "sets.png").exists()


def test_ragged_poles_give_the_same_design_as_ragged_alphas(tmp_path):
    # the two spellings of the MIMO design: alphas [[-0.3, 1], [1]] (eq. 4.37) and its poles
    from invsets.cli import load_system

    text = MIMO.read_text()
    assert "alphas = [[-0.3, 1.0], [1.0]]" in text
    f = tmp_path / "poles.toml"
    f.write_text(text.replace("alphas = [[-0.3, 1.0], [1.0]]", "poles = [[0.3], []]"))
    d_alphas, d_poles = load_system(MIMO)[0], load_system(f)[0]
    assert d_poles.alphas == d_alphas.alphas == ((-0.3, 1.0), (1.0,))
    g = tmp_path / "sys.json"  # JSON too, and a flat list of poles for one output
    g.write_text('{"A": [[0.7, 0.5], [-0.8, 1.6]], "B": [[0.0], [0.7]], "C": [[1.0, 0.0]], "poles": [0.6],'
                 ' "X": {"lo": [-1, -1], "hi": [1, 1]}, "U": {"lo": [-1], "hi": [1]}}')
    assert load_system(g)[0].alphas == ((-0.6, 1.0),)


@pytest.mark.parametrize(
    "alphas, expected",
    [
        ('[[-0.3, 1.0], 1.0]', "entry 1 is 1.0, not a list"),
        ('[[-0.3, 1.0], [[1.0]]]', "alphas[1] must be a flat list of numbers"),
        ('[[-0.3, 1.0], ["a"]]', "alphas[1] must hold numbers only"),
    ],
)
def test_ragged_lists_are_checked_per_output(tmp_path, capsys, alphas, expected):
    f = tmp_path / "sys.toml"
    f.write_text(MIMO.read_text().replace("[[-0.3, 1.0], [1.0]]", alphas))
    assert main(["compute", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expected in err and "inhomogeneous" not in err


def test_progress_on_stderr_by_default_and_quiet_flags(tmp_path, capsys):
    siso = tmp_path / "siso.toml"
    siso.write_text(SYSTEM)
    siso = str(siso)
    assert main(["compute", siso, "--out", str(tmp_path / "a")]) == 0
    out_a, err = capsys.readouterr()
    assert "T (4.11)" in err and "Sbar (4.16)" in err  # one line per set
    assert "T (4.11)" not in out_a
    for flag in ("--no-progress",):  # --quiet: test_mimo_example_file_gives_the_thesis_counts
        assert main(["compute", siso, "--out", str(tmp_path / flag), flag]) == 0
        out_q, err = capsys.readouterr()
        assert err == ""
        strip = [line for line in out_q.splitlines() if not line.startswith("wrote ")]
        assert strip == [line for line in out_a.splitlines() if not line.startswith("wrote ")]


def test_sets_png_has_axis_labels_and_a_legend(tmp_path, monkeypatch):
    # the figure object is inspected as it is saved (the PNG itself was looked at)
    from matplotlib.figure import Figure

    from invsets.cli import compute_from_file

    saved = []
    real = Figure.savefig

    def spy(self, *a, **k):
        saved.append(self)
        return real(self, *a, **k)

    monkeypatch.setattr(Figure, "savefig", spy)
    f = tmp_path / "siso.toml"
    f.write_text(SYSTEM)
    assert compute_from_file(f, tmp_path / "o") == 0
    (fig,) = saved
    ax = fig.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("$x_1$", "$x_2$")
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    assert len(labels) == 4 and labels[0].startswith(r"$\mathcal{X}$") and "(4.16)" in labels[2]
