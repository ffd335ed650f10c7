"""Shared fixtures of the nonlinear RHSC tests.

References come from outside ``rhsc_nonlinear``: the oscillator's formulas in
:mod:`invsets.examples` (the thesis' (3.50), (3.55), (3.59), (3.60)), the sets
of figure 3.5 from :mod:`invsets`, and an independent vectorised rollout of
(3.50) in ``nl_helpers.py`` for feasibility certificates.
"""

from __future__ import annotations

import pytest

from invsets.examples import oscillator, oscillator_sets
from rhsc_nonlinear.examples import oscillator_rhsc


@pytest.fixture(scope="session")
def osc():
    return oscillator()


@pytest.fixture(scope="session")
def sets():
    return oscillator_sets()


@pytest.fixture(scope="session")
def ctrl_psi():
    return oscillator_rhsc(formulation="psi")


@pytest.fixture(scope="session")
def ctrl_diff():
    return oscillator_rhsc(formulation="difference")
