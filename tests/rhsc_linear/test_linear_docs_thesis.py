"""Docstring examples of rhsc_linear, and the best feasible setpoint (4.28) (rhsc_linear/steady.py).

The docstrings run as doctests here because pyproject's doctest paths cover invsets/ only.  The
main job's rows and figures of chapter 4 (formerly rhsc_linear/thesis.py) are tested in
tests/test_thesis.py, with the harness (thesis/linear.py).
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


def test_best_feasible_output():
    from invsets import examples
    from rhsc_linear import best_feasible_output

    ex = examples.mimo()
    # the helper's LP against the hand value ((1 + 0.3 * 0.3) / 1.7, 0.3) for r = (0.8, 0.3), T = H
    np.testing.assert_allclose(
        best_feasible_output(ex.design, ex.X, ex.U, [0.8, 0.3], np.diag([0.7, 1.0])),
        [1.09 / 1.7, 0.3],
        atol=1e-9,
    )
