"""Matplotlib drawing of 2-D and 3-D sets (``ax=`` convention).

* ``n == 2``: a filled polygon; a segment or a point for flat sets.
* ``n == 3``: shaded faces (one polygon per facet) with ``Poly3DCollection``;
  a flat polygon, a segment or a point for lower-dimensional sets.
* ``n == 1``: a thick segment on the x axis.

Unbounded sets are drawn after intersection with ``clip`` (a bounded
:class:`Polytope`); without ``clip`` they raise
:class:`~invsets.errors.UnboundedSetError`.  Sets in more than 3 dimensions
raise :class:`~invsets.errors.DimensionError`: project or slice them first.
"""

from __future__ import annotations

import numpy as np

from ..errors import DimensionError, UnboundedSetError
from .polytope import Polytope

__all__ = ["plot"]

_DEFAULT = {"facecolor": "tab:cyan", "edgecolor": "black", "alpha": 1.0, "linewidth": 0.8}


def _order_polygon(V: np.ndarray, normal: np.ndarray | None = None) -> np.ndarray:
    """Order the vertices of a convex polygon (in R^2, or in a plane of R^3) by angle."""
    c = V.mean(axis=0)
    if V.shape[1] == 2:
        ang = np.arctan2(V[:, 1] - c[1], V[:, 0] - c[0])
        return V[np.argsort(ang)]
    u = V[np.argmax(np.linalg.norm(V - c, axis=1))] - c
    u /= np.linalg.norm(u)
    w = np.cross(normal, u)
    ang = np.arctan2((V - c) @ w, (V - c) @ u)
    return V[np.argsort(ang)]


def plot(P: Polytope, ax=None, clip: Polytope | None = None, *, return_artist: bool = False, **style):
    """Draw ``P`` on the matplotlib axes ``ax`` (created when ``None``) and return ``ax`` or the artist.

    Parameters
    ----------
    P : Polytope
        A set in ``R^1``, ``R^2`` or ``R^3``.
    ax : matplotlib Axes, optional
        For 3-D sets an ``Axes3D`` (``projection="3d"``).
    clip : Polytope, optional
        Bounded set to intersect unbounded sets with before drawing.
    return_artist : bool, optional
        Return the matplotlib artist that was added instead of ``ax``, e.g. as a legend
        handle that has exactly the drawn colours (default ``False``: return ``ax``).
    **style
        ``facecolor`` (or ``color``), ``edgecolor``, ``alpha``, ``linewidth``,
        ``label``, ``zorder``; other keywords go to the matplotlib artist.

    Returns
    -------
    matplotlib Axes or Artist
        ``ax`` (the one created when ``ax`` was ``None``); with ``return_artist=True`` the
        artist added: a ``Polygon`` (filled 2-D set), a ``Poly3DCollection`` (3-D set), a
        ``Line2D`` (segment, point or set in ``R^1``), or ``None`` for the empty set.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from invsets import Polytope
    >>> ax = Polytope.box([-1, -1], [1, 1]).plot(facecolor="tab:blue", alpha=0.5)
    >>> len(ax.patches)
    1
    >>> h = Polytope.box([0, 0], [2, 1]).plot(ax, return_artist=True)   # e.g. a legend handle
    >>> type(h).__name__, h.axes is ax
    ('Polygon', True)
    """
    import matplotlib.pyplot as plt

    if P.n > 3:
        raise DimensionError(f"plot draws sets in R^1, R^2 or R^3; this one is in R^{P.n}: project or slice it first")
    if clip is not None:
        P = P & clip
    if P.is_empty:
        if ax is None:
            ax = plt.figure().add_subplot(projection="3d" if P.n == 3 else None)
        return None if return_artist else ax
    if not P.is_bounded:
        raise UnboundedSetError("plot: the set is unbounded; pass clip=Polytope.box(lo, hi) to draw a window of it")
    st = dict(_DEFAULT)
    if "color" in style:
        st["facecolor"] = style.pop("color")
    st.update(style)
    V = P.vertices
    if ax is None:
        fig = plt.figure()
        ax = fig.add_subplot(projection="3d" if P.n == 3 else None)
    if P.n == 3 and not hasattr(ax, "zaxis"):
        raise DimensionError("plot: a set in R^3 needs a 3-D axes, e.g. fig.add_subplot(projection='3d')")
    line_kw = {k: st[k] for k in ("linewidth", "label", "zorder", "alpha") if k in st}
    dim = P.dim
    if P.n == 1:
        (line,) = ax.plot([V.min(), V.max()], [0, 0], color=st["facecolor"], solid_capstyle="butt",
                          **{**line_kw, "linewidth": max(3.0, st.get("linewidth", 1))})
        return line if return_artist else ax
    if dim == 0:
        (line,) = ax.plot(*V.T, marker="o", linestyle="none", color=st["facecolor"],
                          **{k: v for k, v in line_kw.items() if k != "linewidth"})
        return line if return_artist else ax
    if dim == 1:
        i, j = np.argmin(V @ (V[1] - V[0])), np.argmax(V @ (V[1] - V[0]))
        (line,) = ax.plot(*np.vstack([V[i], V[j]]).T, color=st["facecolor"], **line_kw)
        return line if return_artist else ax
    if P.n == 2:
        from matplotlib.patches import Polygon

        extra = {k: v for k, v in st.items() if k not in ("facecolor", "edgecolor", "alpha", "linewidth")}
        patch = Polygon(_order_polygon(V), closed=True, facecolor=st["facecolor"],
                        edgecolor=st["edgecolor"], alpha=st["alpha"], linewidth=st["linewidth"], **extra)
        ax.add_patch(patch)
        ax.update_datalim(V)
        ax.autoscale_view()
        return patch if return_artist else ax
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    can = P.minimal()
    faces = []
    if dim == 2:
        faces.append(_order_polygon(V, can.Ae[0]))
    else:
        eps = 1e-7 * (1.0 + np.abs(V).max())
        for a, bi in zip(can.A, can.b):
            F = V[np.abs(V @ a - bi) <= eps]
            if F.shape[0] >= 3:
                faces.append(_order_polygon(F, a))
    extra = {k: v for k, v in st.items() if k not in ("facecolor", "edgecolor", "alpha", "linewidth")}
    coll = Poly3DCollection(faces, facecolor=st["facecolor"], edgecolor=st["edgecolor"],
                            alpha=st["alpha"], linewidth=st["linewidth"], **extra)
    ax.add_collection3d(coll)
    lo, hi = V.min(axis=0), V.max(axis=0)
    # a flat set has a zero-width range along some axis: widen it (matplotlib rejects lo == hi)
    thin = hi - lo <= 1e-9 * (1.0 + np.abs(V).max())
    lo, hi = np.where(thin, lo - 0.5, lo), np.where(thin, hi + 0.5, hi)
    for setter, axis in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), range(3)):
        cur = (ax.get_xlim, ax.get_ylim, ax.get_zlim)[axis]()
        if getattr(ax, "_invsets_limits", False):
            setter(min(cur[0], lo[axis]), max(cur[1], hi[axis]))
        else:
            setter(lo[axis], hi[axis])
    ax._invsets_limits = True
    return coll if return_artist else ax
