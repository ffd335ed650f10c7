"""The thesis harness (``thesis/``, ``python -m thesis``): its rows, figures, command line and
the layering it sits on top of.

The rows tests were in tests/test_cli.py (sets), tests/rhsc_linear/test_linear_docs_thesis.py
(closed loops of chapter 4) and tests/rhsc_nonlinear/test_nl_simulate.py (section 3.5).  The
``thesis`` and ``figures`` packages are imported from the repository root, as
``python -m pytest`` (``./test.sh``) run there puts it on the path.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from thesis.report import Row, format_table

ROOT = Path(__file__).resolve().parent.parent
PNG = b"\x89PNG\r\n\x1a\n"


# -- the table -------------------------------------------------------------------------------------
def test_format_table():
    txt = format_table([Row("a", "1", "1", True), Row("bb", "2", "3", False)])
    assert txt.splitlines()[2].endswith("✓") and txt.splitlines()[3].endswith("✗")


# -- the three parts -------------------------------------------------------------------------------
def test_sets_rows_all_agree():
    from thesis.sets import thesis_rows

    rows = thesis_rows(None)
    assert rows and all(r.ok for r in rows), format_table([r for r in rows if not r.ok])


def test_linear_rows_and_figures(tmp_path):
    from thesis.linear import thesis_rows

    rows = thesis_rows(tmp_path)
    assert rows and all(isinstance(r, Row) for r in rows)
    bad = [r for r in rows if not r.ok]
    assert not bad, bad
    for name in ("fig_4_3", "fig_4_4", "fig_4_6", "fig_4_7"):
        png = tmp_path / f"{name}.png"
        assert png.read_bytes()[:8] == PNG and png.stat().st_size > 20_000
    quantities = " ".join(r.quantity for r in rows)
    for needle in ("(4.22) vs (4.23)", "infeasible", "QP variables/constraints", "max violation"):
        assert needle in quantities


def test_nonlinear_rows_and_figure(tmp_path):
    from thesis.nonlinear import STEPS, thesis_rows

    t0 = time.perf_counter()
    rows = thesis_rows(tmp_path)
    elapsed = time.perf_counter() - t0
    assert elapsed < 60.0
    assert all(isinstance(r, Row) for r in rows) and len(rows) >= 10
    bad = [r for r in rows if not r.ok]
    assert not bad, bad
    by = {r.quantity: r for r in rows}
    err = float(by[f"3.5 closed loop |y - r| at end (k = {STEPS})"].computed)
    assert 0 < err < 1e-3
    png = tmp_path / "fig_3_6.png"
    assert png.read_bytes()[:8] == PNG and png.stat().st_size > 20_000


def test_closed_loop_figures_draw_a_given_loop_without_simulating(tmp_path, monkeypatch):
    """The harness simulates once: make(outdir, loops) draws the loops it is given."""
    from figures import fig_3_6, fig_4_3_4_4, fig_4_6_4_7

    loops, loop, sim = fig_4_3_4_4.run(N=3), fig_4_6_4_7.run(N=5), fig_3_6.run()
    for mod in (fig_3_6, fig_4_3_4_4, fig_4_6_4_7):
        monkeypatch.setattr(mod, "run", lambda *a, **k: pytest.fail("simulated a second time"))
    written = [*fig_4_3_4_4.make(tmp_path, loops), *fig_4_6_4_7.make(tmp_path, loop),
               fig_3_6.make(tmp_path, sim)]
    assert sorted(p.name for p in written) == [
        "fig_3_6.png", "fig_4_3.png", "fig_4_4.png", "fig_4_6.png", "fig_4_7.png"]
    assert all(p.parent == tmp_path and p.read_bytes()[:8] == PNG for p in written)


# -- the figure modules ----------------------------------------------------------------------------
FIGURE_MODULES = sorted(p.stem for p in (ROOT / "figures").glob("fig_*.py"))


def test_figure_modules_share_one_convention():
    """Each script: ``from figures import _style``, no sys.path edit, ``make``, ``main(make)``."""
    assert (ROOT / "figures" / "__init__.py").is_file() and len(FIGURE_MODULES) >= 8
    for name in FIGURE_MODULES:
        src = (ROOT / "figures" / f"{name}.py").read_text()
        tree = ast.parse(src)
        assert "sys.path" not in src, name
        imports = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        assert imports & {"figures", "figures._style"}, name
        assert "matplotlib.use" not in src, name  # the set-up is _style's
        funcs = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
        assert "make" in funcs, name
        assert src.rstrip().endswith('if __name__ == "__main__":\n    _style.main(make)'), name


def test_figure_modules_import_without_work():
    """Importing a figure module draws nothing and writes nothing (the harness imports them)."""
    code = ("import importlib, matplotlib.figure\n"
            "def refuse(*a, **k):\n"
            "    raise AssertionError('a figure was saved at import')\n"
            "matplotlib.figure.Figure.savefig = refuse\n"
            f"for m in {FIGURE_MODULES!r}:\n"
            "    mod = importlib.import_module('figures.' + m)\n"
            "    assert callable(mod.make), m\n"
            "import matplotlib.pyplot as plt\n"
            "assert not plt.get_fignums()\n")
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         timeout=120, env={**os.environ, "MPLBACKEND": "Agg"})
    assert res.returncode == 0, res.stderr


def test_figure_module_command_line_writes_into_outdir(tmp_path):
    res = subprocess.run([sys.executable, "-m", "figures.fig_4_2", str(tmp_path / "out")], cwd=ROOT,
                         capture_output=True, text=True, timeout=300,
                         env={**os.environ, "MPLBACKEND": "Agg"})
    assert res.returncode == 0, res.stderr
    png = tmp_path / "out" / "fig_4_2.png"
    assert res.stdout.strip() == f"wrote {png}" and png.read_bytes()[:8] == PNG


# -- python -m thesis ------------------------------------------------------------------------------
def _thesis_cli(*args, timeout=60):
    t0 = time.perf_counter()
    res = subprocess.run([sys.executable, "-m", "thesis", *args], cwd=ROOT, capture_output=True,
                         text=True, timeout=timeout, env={**os.environ, "MPLBACKEND": "Agg"})
    return res, time.perf_counter() - t0


def test_figdir_under_a_regular_file_is_refused_at_once(tmp_path):
    blocker = tmp_path / "afile"
    blocker.write_text("")
    for figdir in (blocker / "x", blocker / "x" / "y", blocker):
        res, elapsed = _thesis_cli("--figdir", str(figdir))
        assert res.returncode == 2, (res.stdout, res.stderr)
        assert elapsed < 2.0, elapsed
        assert res.stdout == "" and res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
        assert res.stderr.startswith(f"thesis: cannot write figures to {figdir}: ")
    assert blocker.read_text() == "" and list(tmp_path.iterdir()) == [blocker]


def test_read_only_figdir_is_refused_at_once(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        if _writable(ro):  # root writes anyway: use a directory even root cannot write
            ro = Path("/sys")
            if not ro.is_dir() or _writable(ro):
                pytest.skip("no read-only directory available to this user")
        res, elapsed = _thesis_cli("--figdir", str(ro))
        assert res.returncode == 2 and elapsed < 2.0, (res.stdout, res.stderr, elapsed)
        assert res.stderr.count("\n") == 1
        assert res.stderr.startswith(f"thesis: cannot write figures to {ro}: ")
    finally:
        (tmp_path / "ro").chmod(0o755)


def _writable(d: Path) -> bool:
    try:
        (d / ".thesis-probe").touch()
    except OSError:
        return False
    (d / ".thesis-probe").unlink()
    return True


def test_exit_status_is_1_iff_a_row_disagrees(tmp_path, capsys):
    from thesis.__main__ import main

    def good(figdir):
        return [Row("q1", "1", "1", True)]

    def bad(figdir):
        return [Row("q2", "2", "3", False)]

    assert main(["--figdir", str(tmp_path)], parts=[("good", good)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].startswith("good: ") and "1 of 1 rows agree" in out
    assert main(["--figdir", str(tmp_path)], parts=[("good", good), ("bad", bad)]) == 1
    out = capsys.readouterr().out
    assert "q2" in out and "✗" in out and "1 of 2 rows agree" in out
    # an unwritable figdir is 2 (not 1), before any part runs
    blocker = tmp_path / "afile"
    blocker.write_text("")
    assert main(["--figdir", str(blocker / "x")], parts=[("bad", pytest.fail)]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_claims_of_the_applications_are_counted_but_do_not_fail_the_job(tmp_path, capsys):
    from thesis.__main__ import main

    def part(figdir):
        return [Row("q1", "1", "1", True), Row("c1", "less", "more", False, claim=True),
                Row("c2", "less", "less", True, claim=True)]

    assert main(["--figdir", str(tmp_path)], parts=[("part", part)]) == 0
    out = capsys.readouterr().out
    assert "≠" in out and "✗" not in out
    assert "1 of 1 rows agree; 1 of 2 claims of the application chapters reproduced" in out
    assert Row("c", "a", "b", False, claim=True).mark == "≠" and Row("c", "a", "b", False).mark == "✗"


def test_invsets_thesis_points_to_the_new_command():
    res = subprocess.run([sys.executable, "-m", "invsets", "thesis", "--figdir", "x"], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.count("\n") == 1 and "python -m thesis" in res.stderr
    assert not (ROOT / "x").exists()


def test_run_sh_calls_python_m_thesis():
    lines = (ROOT / "run.sh").read_text().splitlines()
    assert 'exec .venv/bin/python -m thesis "$@"' in lines


# -- layering --------------------------------------------------------------------------------------
# geometry <- invariance <- sliding sets <- controllers <- applications <- thesis harness, figures:
# nothing imports, loads or runs a layer above itself.
LIBRARIES = ("invsets", "rhsc_core", "rhsc_linear", "rhsc_nonlinear")
ABOVE_ALL = {"thesis", "figures", "applications"}
FORBIDDEN = {
    "invsets": ABOVE_ALL | {"rhsc_core", "rhsc_linear", "rhsc_nonlinear"},
    "rhsc_core": ABOVE_ALL | {"rhsc_linear", "rhsc_nonlinear"},
    "rhsc_linear": ABOVE_ALL | {"rhsc_nonlinear"},
    "rhsc_nonlinear": ABOVE_ALL | {"rhsc_linear"},
}
# inside invsets: geometry <- invariance <- sliding
INVSETS_LAYERS = {"geometry": {"invariance", "sliding"}, "invariance": {"sliding"}}
FILE_LOADERS = {"runpy", "importlib.util", "importlib.machinery", "imp"}
LOADER_CALLS = {"run_path", "run_module", "spec_from_file_location", "module_from_spec",
                "SourceFileLoader", "exec_module", "load_source", "exec", "execfile"}


def _modules(package):
    for path in sorted((ROOT / package).rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        yield path, ".".join(parts), is_pkg


def _imports(path, modname, is_pkg):
    """(line, absolute module name) of every import in a file, relative imports resolved."""
    tree = ast.parse(path.read_text(), str(path))
    package = modname if is_pkg else modname.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            yield node.lineno, mod
            for alias in node.names:  # `from invsets import sliding`: the submodule counts too
                yield node.lineno, f"{mod}.{alias.name}"
        elif isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", None)
            if name in ("import_module", "__import__") and node.args and isinstance(
                node.args[0], ast.Constant) and isinstance(node.args[0].value, str):
                yield node.lineno, node.args[0].value


def _loader_uses(path):
    tree = ast.parse(path.read_text(), str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name in FILE_LOADERS:
                    yield node.lineno, f"import {alias.name}"
        elif isinstance(node, ast.ImportFrom) and node.module in FILE_LOADERS | {"importlib"}:
            names = {a.name for a in node.names}
            if node.module in FILE_LOADERS or names & {"util", "machinery"}:
                yield node.lineno, f"from {node.module} import {', '.join(sorted(names))}"
        elif isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", None)
            if name in LOADER_CALLS:
                yield node.lineno, f"{name}(...)"
            elif name in ("import_module", "__import__") and not (
                    node.args and isinstance(node.args[0], ast.Constant)):
                yield node.lineno, f"{name}(<computed name>)"  # cannot be checked statically


def _library_files():
    return [m for lib in LIBRARIES if (ROOT / lib).is_dir() for m in _modules(lib)]


def test_libraries_import_no_layer_above_themselves():
    files = _library_files()
    assert {m for _, m, _ in files} >= {"invsets", "rhsc_linear", "rhsc_nonlinear"}
    bad = []
    for path, modname, is_pkg in files:
        lib = modname.split(".")[0]
        for line, mod in _imports(path, modname, is_pkg):
            top = mod.split(".")[0]
            if top in FORBIDDEN[lib]:
                bad.append(f"{path.relative_to(ROOT)}:{line}: imports {mod}")
            layer = modname.split(".")[1] if lib == "invsets" and "." in modname else None
            target = mod.split(".")
            if layer in INVSETS_LAYERS and target[0] == "invsets" and len(target) > 1 and (
                    target[1] in INVSETS_LAYERS[layer]):
                bad.append(f"{path.relative_to(ROOT)}:{line}: invsets.{layer} imports {mod}")
    assert not bad, "\n".join(bad)


def test_libraries_load_no_files_by_path():
    bad = [f"{path.relative_to(ROOT)}:{line}: {what}"
           for path, _, _ in _library_files() for line, what in _loader_uses(path)]
    assert not bad, "\n".join(bad)


def test_the_layering_check_sees_violations(tmp_path):
    """The scanners flag the patterns the harness used to have in the libraries."""
    src = tmp_path / "mod.py"
    src.write_text("import runpy\nimport importlib.util\nfrom ..report import Row\n"
                   "from figures import fig_4_1\nimportlib.import_module('thesis.sets')\n"
                   "spec = importlib.util.spec_from_file_location('x', 'x.py')\n"
                   "for mod in ('rhsc_linear.thesis',):\n    importlib.import_module(mod)\n")
    imports = {m for _, m in _imports(src, "invsets.sliding.mod", False)}
    assert {"invsets.report", "figures", "thesis.sets"} <= imports
    uses = {w for _, w in _loader_uses(src)}
    assert {"import runpy", "import importlib.util", "spec_from_file_location(...)",
            "import_module(<computed name>)"} <= uses
