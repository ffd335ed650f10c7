"""SolverSettings (rhsc_linear/settings.py) and the error class of rhsc_linear/errors.py."""

import math

import pytest

from invsets.errors import InvsetsError
from rhsc_linear import BACKENDS, ConfigurationError, SolverSettings


def test_defaults_are_clarabel_defaults():
    s = SolverSettings()
    assert s.backend == "clarabel"
    assert (s.max_iter, s.tol_gap_abs, s.tol_gap_rel, s.tol_feas) == (
        200,
        1e-8,
        1e-8,
        1e-8,
    )  # Clarabel's defaults
    cs = s.clarabel()
    assert cs.presolve_enable is False  # required by DefaultSolver.update
    assert cs.verbose is False
    assert cs.max_iter == 200


def test_frozen_and_replace():
    s = SolverSettings()
    with pytest.raises(AttributeError):
        s.max_iter = 3
    t = s.replace(max_iter=1, backend="cvxpy")
    assert (t.max_iter, t.backend, s.max_iter) == (1, "cvxpy", 200)
    assert t.cvxpy_options() == {
        "max_iter": 1,
        "tol_gap_abs": 1e-8,
        "tol_gap_rel": 1e-8,
        "tol_feas": 1e-8,
    }
    assert SolverSettings(time_limit=0.5).cvxpy_options()["time_limit"] == 0.5


@pytest.mark.parametrize(
    "kw, exc",
    [
        ({"backend": "osqp"}, ConfigurationError),
        ({"max_iter": 0}, ConfigurationError),
        ({"max_iter": 2.5}, ConfigurationError),
        ({"max_iter": True}, ConfigurationError),
        ({"tol_feas": -1e-8}, ConfigurationError),
        ({"tol_gap_abs": "small"}, ConfigurationError),
        ({"check_tol": math.nan}, ConfigurationError),  # a ParameterError, like every bad option
        ({"time_limit": 0.0}, ConfigurationError),
    ],
)
def test_bad_settings(kw, exc):
    with pytest.raises(exc):
        SolverSettings(**kw)


def test_error_hierarchy():
    assert issubclass(ConfigurationError, InvsetsError) and issubclass(
        ConfigurationError, ValueError
    )
    assert BACKENDS == ("clarabel", "daqp", "cvxpy", "cvxpy-rebuild")


def test_bad_options_are_parameter_errors_and_numbers_are_normalised():
    from invsets import ParameterError
    from rhsc_core.validate import horizon

    assert issubclass(ConfigurationError, ParameterError)
    for kw in ({"check_tol": math.nan}, {"tol_feas": math.inf}, {"max_iter": 0}, {"time_limit": True}):
        with pytest.raises(ParameterError, match="SolverSettings"):
            SolverSettings(**kw)
    with pytest.raises(ParameterError, match=r"the horizon N must be an integer >= 1, got 0"):
        horizon(0)
    import numpy as np

    s = SolverSettings(max_iter=np.int64(7), tol_feas=np.float32(1e-7))
    assert type(s.max_iter) is int and type(s.tol_feas) is float and s.max_iter == 7
    assert s.clarabel().max_iter == 7


def test_time_limit_accepts_any_real_number_type():
    import math

    import numpy as np

    from rhsc_linear import SolverSettings

    for v in (np.float32(1), np.int32(2), 3, math.inf):
        tl = SolverSettings(time_limit=v).time_limit
        assert isinstance(tl, float) and tl == float(v)
