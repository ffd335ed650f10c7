"""Helpers of the nonlinear RHSC tests that are independent of ``rhsc_nonlinear`` where they serve as references."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from invsets.examples import oscillator_sets
from rhsc_nonlinear import NonlinearModel


def rollout_350(osc, x0, U):
    """Vectorised (3.50): ``U`` of shape (K, N) input sequences from ``x0``; states (K, N+1, 2)."""
    K, N = U.shape
    X = np.empty((K, N + 1, 2))
    X[:, 0] = x0
    for i in range(N):
        x1, x2 = X[:, i, 0], X[:, i, 1]
        X[:, i + 1, 0] = x1 + osc.Ts * x2
        X[:, i + 1, 1] = x2 + osc.Ts / osc.m * (U[:, i] - osc.c * np.exp(-x1) * x1 - osc.d * x2)
    return X


def certified_feasible(osc, S, x0, N=4, samples=4000, seed=0):
    """True when some random input sequence in [0, 5]^N is feasible for (3.22) from ``x0``.

    Independent of the NLP: rollout of (3.50) here, membership by invsets.
    """
    rng = np.random.default_rng(seed)
    U = rng.uniform(0.0, 5.0, (samples, N))
    X = rollout_350(osc, np.asarray(x0, dtype=float), U)
    ok = np.all(np.abs(X[:, 1:N]) <= 1.0, axis=(1, 2)) & S.contains(X[:, N])
    return bool(ok.any())


def mimo_model(analytic: bool = False) -> NonlinearModel:
    """A 3-state, 2-input test system with relative degrees (2, 1) and no zero dynamics.

    x1+ = x1 + Ts x2
    x2+ = x2 + Ts (-sin x1 - 0.5 x2 + u1 + 0.2 x3)
    x3+ = x3 + Ts (-x3 + 0.5 x1 x2 + u2 + 0.1 u1),   y = (x1, x3)
    """
    Ts = 0.1

    def f(x, u):
        return np.array(
            [
                x[0] + Ts * x[1],
                x[1] + Ts * (-math.sin(x[0]) - 0.5 * x[1] + u[0] + 0.2 * x[2]),
                x[2] + Ts * (-x[2] + 0.5 * x[0] * x[1] + u[1] + 0.1 * u[0]),
            ]
        )

    def h(x):
        return np.array([x[0], x[2]])

    def f_jac(x, u):
        A = np.array(
            [
                [1.0, Ts, 0.0],
                [-Ts * math.cos(x[0]), 1 - 0.5 * Ts, 0.2 * Ts],
                [0.5 * Ts * x[1], 0.5 * Ts * x[0], 1 - Ts],
            ]
        )
        B = np.array([[0.0, 0.0], [Ts, 0.0], [0.1 * Ts, Ts]])
        return A, B

    def h_jac(x):
        return np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])

    if analytic:
        return NonlinearModel(f, h, 3, 2, 2, f_jac=f_jac, h_jac=h_jac, name="mimo test")
    return NonlinearModel(f, h, 3, 2, 2, name="mimo test")


@lru_cache(maxsize=1)
def oscillator_S():
    """𝒮 of figure 3.5 from :func:`invsets.examples.oscillator_sets` (cached)."""
    return oscillator_sets()["S"]
