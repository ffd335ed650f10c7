"""Docstring examples of rhsc_linear, and the main job's rows and figures (rhsc_linear/thesis.py).

The docstrings run as doctests here because pyproject's doctest paths cover invsets/ only.
"""

import doctest
import importlib

import numpy as np
import pytest


@pytest.mark.parametrize(
    "module",
    ["rhsc_linear.settings", "rhsc_linear.tracking", "rhsc_linear.mpc", "rhsc_linear.simulate"],
)
def test_docstring_examples(module):
    result = doctest.testmod(
        importlib.import_module(module), optionflags=doctest.NORMALIZE_WHITESPACE
    )
    assert result.attempted > 0
    assert result.failed == 0


def test_thesis_rows_and_figures(tmp_path):
    from invsets.report import Row
    from rhsc_linear.thesis import best_feasible_output, thesis_rows

    rows = thesis_rows(tmp_path)
    assert rows and all(isinstance(r, Row) for r in rows)
    bad = [r for r in rows if not r.ok]
    assert not bad, bad
    for name in ("fig_4_3", "fig_4_4", "fig_4_6", "fig_4_7"):
        png = tmp_path / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    quantities = " ".join(r.quantity for r in rows)
    for needle in ("(4.22) vs (4.23)", "infeasible", "QP variables/constraints", "max violation"):
        assert needle in quantities
    from invsets import examples

    ex = examples.mimo()
    # the helper's LP against the hand value ((1 + 0.3 * 0.3) / 1.7, 0.3) for r = (0.8, 0.3), T = H
    np.testing.assert_allclose(
        best_feasible_output(ex.design, ex.X, ex.U, [0.8, 0.3], np.diag([0.7, 1.0])),
        [1.09 / 1.7, 0.3],
        atol=1e-9,
    )


def test_figure_script_missing_is_a_clear_error():
    from rhsc_linear.thesis import figure_script

    with pytest.raises(FileNotFoundError, match="figure script"):
        figure_script("fig_does_not_exist")
