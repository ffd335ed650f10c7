"""The thesis' three examples as data, and the sets of the oscillator (section 3.5).

* :func:`siso` -- section 4.4.1, eq. (4.29)-(4.34): ρ = 0.6, N = 5.
* :func:`mimo` -- section 4.4.2, eq. (4.35)-(4.41): ρ = 0.3, N = 10.
* :func:`oscillator` -- section 3.5, eq. (3.50)-(3.60): the nonlinear
  mass-spring-damper with ρ = 0.8, r = 0.8, N = 4, 0 <= u <= 5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .geometry.polytope import Polytope
from .invariance.mpi import max_positive_invariant
from .sliding.design import SlidingDesign
from .sliding.nonlinear import convex_inner_approximation, sliding_surface_set

__all__ = ["LinearExample", "Oscillator", "siso", "mimo", "oscillator", "oscillator_sets"]


@dataclass(frozen=True)
class LinearExample:
    """A linear example of chapter 4: system, constraints, surface design and horizon."""

    name: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    X: Polytope
    U: Polytope
    alphas: tuple
    rho: float
    N: int
    references: tuple = ()

    @property
    def design(self) -> SlidingDesign:
        return SlidingDesign(self.A, self.B, self.C, self.alphas)


def siso() -> LinearExample:
    """Section 4.4.1: (4.29)-(4.33), ``s = -ρ e_k + e_{k+1}`` with ρ = 0.6, N = 5, references 0, ±0.5."""
    rho = 0.6
    return LinearExample(
        "SISO (4.29)-(4.34)",
        np.array([[0.7, 0.5], [-0.8, 1.6]]),
        np.array([[0.0], [0.7]]),
        np.array([[1.0, 0.0]]),
        Polytope.box([-1, -1], [1, 1]),
        Polytope.box([-1], [1]),
        ((-rho, 1.0),),
        rho,
        5,
        (0.0, 0.5, -0.5),
    )


def mimo() -> LinearExample:
    """Section 4.4.2: (4.35)-(4.40), ρ = 0.3, N = 10."""
    rho = 0.3
    return LinearExample(
        "MIMO (4.35)-(4.41)",
        np.array([[0.0, 1.0, 0.0], [0.9, -1.6, 0.3], [0.4, -0.2, 1.5]]),
        np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]),
        np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
        Polytope.box([-1, -1, -1], [1, 1, 1]),
        Polytope.box([-1, -1], [1, 1]),
        ((-rho, 1.0), (1.0,)),
        rho,
        10,
    )


@dataclass(frozen=True)
class Oscillator:
    """The nonlinear oscillator (3.50)-(3.53) with the surface (3.54)-(3.55).

    ``x = [position, velocity]``; ``y = x1``; parameters m = 0.2, c = 3.2,
    d = 0.65, Ts = 0.1; ``s = ρ e_k - e_{k+1}`` with ρ = 0.8, r = 0.8; N = 4.
    """

    m: float = 0.2
    c: float = 3.2
    d: float = 0.65
    Ts: float = 0.1
    rho: float = 0.8
    r: float = 0.8
    N: int = 4
    X: Polytope = field(default_factory=lambda: Polytope.box([-1, -1], [1, 1]))
    U: Polytope = field(default_factory=lambda: Polytope.box([0.0], [5.0]))

    def f(self, x, u) -> np.ndarray:
        """State transition (3.50)."""
        x1, x2 = float(x[0]), float(x[1])
        u = float(np.asarray(u).ravel()[0])
        return np.array([x1 + self.Ts * x2,
                         x2 + self.Ts / self.m * (u - self.c * math.exp(-x1) * x1 - self.d * x2)])

    def h(self, x) -> float:
        """Output (3.51): the position."""
        return float(x[0])

    def psi(self, x) -> float:
        """Sliding variable as a function of the state (3.55), up to the sign convention of (3.54)."""
        return (1 - self.rho) * float(x[0]) + self.Ts * float(x[1]) - (1 - self.rho) * self.r

    @property
    def psi_row(self) -> np.ndarray:
        return np.array([1 - self.rho, self.Ts])

    @property
    def psi_offset(self) -> float:
        return (1 - self.rho) * self.r

    def u_eq(self, x) -> float:
        """Equivalent control (3.59): the input with ``s_{k+1} = 0``."""
        x1, x2 = float(x[0]), float(x[1])
        return (self.m / self.Ts * ((self.rho - 1) / self.Ts * (x1 - self.r) + (self.rho - 2) * x2)
                + self.c * math.exp(-x1) * x1 + self.d * x2)

    @property
    def A_eq(self) -> np.ndarray:
        """Linear part of the affine equivalent dynamics (3.60)."""
        return np.array([[1.0, self.Ts], [(self.rho - 1) / self.Ts, self.rho - 1]])

    @property
    def c_eq(self) -> np.ndarray:
        """Affine part of (3.60)."""
        return np.array([0.0, (1 - self.rho) * self.r / self.Ts])

    @property
    def equilibrium(self) -> np.ndarray:
        """Equilibrium of (3.60): ``[r, 0]``."""
        return np.array([self.r, 0.0])

    def in_Xeq(self, x) -> bool:
        """Exact indicator of 𝒳ᵉᵠ (3.16): ``x in X`` and ``u_eq(x) in U``."""
        return bool(self.X.contains(np.asarray(x, dtype=float)) and self.equivalent_control_feasible(x))

    def equivalent_control_feasible(self, x) -> bool:
        """``u_eq(x) in U`` (the red region of figure 3.5, not intersected with X)."""
        return bool(self.U.contains(np.array([self.u_eq(x)])))


def oscillator() -> Oscillator:
    """The oscillator of section 3.5 with the thesis' parameters."""
    return Oscillator()


def _max_ueq_on_box(osc: Oscillator) -> float:
    """Max of u_eq over X = [-1, 1]^2 (concave in x1, linear in x2, so x2 = -1 and a 1-D search)."""
    from scipy.optimize import minimize_scalar

    res = minimize_scalar(lambda t: -osc.u_eq([t, -1.0]), bounds=(-1.0, 1.0), method="bounded",
                          options={"xatol": 1e-12})
    return max(-res.fun, osc.u_eq([-1.0, -1.0]), osc.u_eq([1.0, -1.0]))


def oscillator_sets(n_directions: int = 256) -> dict[str, Polytope]:
    """The sets of figure 3.5: ``"X"``, ``"Xeq_inner"``, ``"S"``, ``"Sbar"``.

    ``Xeq_inner`` is a polyhedral inner approximation of 𝒳ᵉᵠ by
    :func:`invsets.sliding.nonlinear.convex_inner_approximation`.  Its
    guarantee rests on the convexity of 𝒳ᵉᵠ, which holds here: with the
    thesis' numbers ``u_eq(x) = 3.2 - 4 x1 + 3.2 x1 exp(-x1) - 1.75 x2`` is
    concave on ``x1 < 2`` (second derivative ``3.2 exp(-x1) (x1 - 2) < 0``), so
    ``{u_eq >= 0}`` is convex; and ``u_eq <= 5`` holds on all of X (its maximum
    over X, about 4.997, is checked at run time), so
    ``𝒳ᵉᵠ = X ∩ {u_eq >= 0}`` is convex.  ``S`` is the MPI set of the affine
    equivalent dynamics (3.60) in ``Xeq_inner`` (finitely determined: the
    eigenvalues are 0 and ρ), and ``Sbar = S ∩ {Ψ = 0}`` (3.18), a segment.
    """
    osc = oscillator()
    umax = _max_ueq_on_box(osc)
    if not umax < float(osc.U.b[0]):
        raise RuntimeError(f"u_eq reaches {umax} on X: the convexity argument for 𝒳ᵉᵠ does not apply")
    Xeq_inner = convex_inner_approximation(osc.in_Xeq, osc.X, osc.equilibrium, n_directions=n_directions)
    S = max_positive_invariant(osc.A_eq, Xeq_inner, osc.c_eq)
    Sbar = sliding_surface_set(S, osc.psi_row, osc.psi_offset)
    return {"X": osc.X, "Xeq_inner": Xeq_inner.minimal(), "S": S, "Sbar": Sbar}
