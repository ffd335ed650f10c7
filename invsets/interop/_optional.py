"""Lazy imports of the optional packages that :mod:`invsets.interop` talks to.

``invsets`` itself never needs python-control, CasADi or acados: each of them is imported inside
the function that uses it, and a missing package raises :class:`OptionalDependencyError` with
the ``pip`` command that installs it.
"""

from __future__ import annotations

from ..errors import InvsetsError, ParameterError

__all__ = ["OptionalDependencyError", "require"]

# module name -> (distribution name for pip, extra of invsets that names it)
_EXTRAS = {
    "control": ("control", "control"),
    "casadi": ("casadi", "casadi"),
    "cvxpy": ("cvxpy", None),  # a required dependency of invsets; listed for the message
}


class OptionalDependencyError(InvsetsError, ImportError):
    """An optional package that a function of :mod:`invsets.interop` needs is not installed.

    It is an :class:`ImportError` too, so ``except ImportError`` keeps working.
    """


def _import_control():
    import control

    return control


def _import_casadi():
    import casadi

    return casadi


def _import_cvxpy():
    import cvxpy

    return cvxpy


# one literal import per package: the layering test of the harness reads every import of the
# libraries from their source, which a computed module name would hide
_IMPORTERS = {"control": _import_control, "casadi": _import_casadi, "cvxpy": _import_cvxpy}


def require(module: str, func: str):
    """Import ``module`` or raise :class:`OptionalDependencyError` naming ``func`` and the fix.

    ``module`` is one of ``"control"``, ``"casadi"``, ``"cvxpy"``.
    """
    if module not in _IMPORTERS:
        raise ParameterError(f"require: unknown optional package {module!r}; add it to _IMPORTERS")
    try:
        return _IMPORTERS[module]()
    except ImportError as exc:
        dist, extra = _EXTRAS.get(module, (module, None))
        how = f"pip install invsets[{extra}]" if extra else f"pip install {dist}"
        raise OptionalDependencyError(
            f"{func} needs the optional package {dist!r}, which is not installed ({exc}); "
            f"install it with `{how}`"
        ) from None
