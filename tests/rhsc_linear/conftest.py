"""Fixtures of the rhsc_linear tests: the thesis' examples (section 4.4) and their controllers.

Controllers compute their terminal sets (𝒮̄, 𝒯, the set for tracking of
(2.27)) at construction, so they are built once per module.
"""

from __future__ import annotations

import numpy as np
import pytest

from invsets import examples
from rhsc_linear import TrackingMPC, TrackingRHSC


@pytest.fixture(scope="module")
def siso():
    return examples.siso()


@pytest.fixture(scope="module")
def mimo():
    return examples.mimo()


@pytest.fixture(scope="module")
def siso_reduced(siso):
    return TrackingRHSC(siso.design, siso.X, siso.U, siso.N, "reduced")


@pytest.fixture(scope="module")
def siso_augmented(siso):
    return TrackingRHSC(siso.design, siso.X, siso.U, siso.N, "augmented")


@pytest.fixture(scope="module")
def mimo_reduced(mimo):
    return TrackingRHSC(mimo.design, mimo.X, mimo.U, mimo.N, "reduced")


@pytest.fixture(scope="module")
def mimo_augmented(mimo):
    return TrackingRHSC(mimo.design, mimo.X, mimo.U, mimo.N, "augmented")


@pytest.fixture(scope="module")
def siso_mpc(siso):
    return TrackingMPC(siso.A, siso.B, siso.C, siso.X, siso.U, siso.N, np.eye(2), np.eye(1), 100.0)


@pytest.fixture(scope="module")
def mimo_mpc(mimo):
    return TrackingMPC(mimo.A, mimo.B, mimo.C, mimo.X, mimo.U, mimo.N, np.eye(3), np.eye(2), 100.0)


def _piecewise(*segments) -> np.ndarray:
    return np.vstack(
        [np.tile(np.atleast_1d(np.asarray(v, dtype=float)), (k, 1)) for v, k in segments]
    )


@pytest.fixture(scope="session")
def piecewise():
    """``piecewise((value, length), ...)``: a reference with one row per step."""
    return _piecewise
