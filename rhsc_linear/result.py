"""Sizes of a controller's QP; the step result is :class:`rhsc_core.StepResult` (re-exported)."""

from __future__ import annotations

from dataclasses import dataclass

from rhsc_core.result import StepResult  # the one step-result type, re-exported

__all__ = ["StepResult", "QPSize"]


@dataclass(frozen=True)
class QPSize:
    """Size of a controller's QP as handed to Clarabel.

    ``variables`` counts the decision variables (the measured state is data,
    not a variable); ``constraints = equalities + inequalities`` counts rows
    of ``A z + s = b``; ``nnz_P``, ``nnz_A`` the stored nonzeros (``P`` upper
    triangle).
    """

    variables: int
    equalities: int
    inequalities: int
    nnz_P: int
    nnz_A: int

    @property
    def constraints(self) -> int:
        return self.equalities + self.inequalities

    def __str__(self) -> str:
        return (
            f"{self.variables} variables, {self.constraints} constraints "
            f"({self.equalities} eq + {self.inequalities} ineq)"
        )
