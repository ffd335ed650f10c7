"""The error class :mod:`rhsc_linear` uses beyond :mod:`invsets.errors`: :class:`ConfigurationError`.

It lives in :mod:`rhsc_core.errors` (the controller platform both packages share) and is
re-exported here.  Everything else this package raises on purpose comes from
:mod:`invsets.errors` (``DimensionError``, ``ArgumentTypeError``, ``NonFiniteError``,
``AssumptionError``, ``EmptySetError``, ``UnboundedSetError``); all derive from
:class:`invsets.InvsetsError`.
"""

from __future__ import annotations

from rhsc_core.errors import ConfigurationError

__all__ = ["ConfigurationError"]
