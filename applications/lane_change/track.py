"""Cone courses, the emulated LIDAR, gate detection and the piecewise-affine path (section 7.4).

* :func:`iso3888_2` -- the ISO 3888-2 severe double lane change (not in the thesis; geometry of
  ``/work/shared/applications.md`` 3.5: 61 m, sections 12 / 13.5 / 11 / 12.5 / 12 m, widths
  ``1.1 w + 0.25``, ``w + 1``, 3 m, five cones per side and straight section), optionally
  mirrored (offset lane at ``-Y``);
* :func:`load_cones` -- any user-given layout from a text file (one cone ``X Y`` per line);
* :func:`lidar_scan` -- the emulated LIDAR (G7.8): every cone within ``max_range`` of the COG,
  in the body frame (7.16), noise-free, no occlusion (six units cover 360°);
* :func:`detect_gates` -- gates from a map of landmarks (G7.9) and their mid-points (waypoints);
* :class:`PiecewiseAffinePath` -- the reference path through the waypoints, ``Y^des(X)`` and
  ``ψ^des(X)`` (7.18), held constant before the first and after the last waypoint;
* :func:`reference_window` -- the reference sequence (7.24) from the previous plan (G7.10).
"""

from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass

import numpy as np

from invsets.errors import DimensionError, FormatError, NonFiniteError, ParameterError

__all__ = [
    "VEHICLE_WIDTH",
    "Track",
    "iso3888_2",
    "load_cones",
    "save_cones",
    "lidar_scan",
    "landmark_from_measurement",
    "detect_gates",
    "PiecewiseAffinePath",
    "reference_window",
    "cone_hits",
]

VEHICLE_WIDTH = 1.859  # m, Hyundai Azera 5th generation (applications.md 3.5)
#: G7.9: a gate pairs two landmarks with |ΔX| below this and |ΔY| within GATE_DY
GATE_DX = 0.5
GATE_DY = (2.0, 4.0)


@dataclass(frozen=True)
class Track:
    """A cone course: ``cones`` (n × 2, metres), the course's end ``length`` along ``X`` and a "
    "name."""

    cones: np.ndarray
    name: str = "cones"
    length: float | None = None

    def __post_init__(self) -> None:
        c = np.array(self.cones, dtype=float)
        if c.ndim != 2 or c.shape[1] != 2:
            raise DimensionError(f"cones must be rows (X, Y), got shape {c.shape}")
        if len(c) < 2:
            raise ParameterError(f"a course needs at least two cones (one gate), got {len(c)}")
        if not np.all(np.isfinite(c)):
            raise NonFiniteError("the cone positions contain NaN or inf")
        d = np.linalg.norm(c[:, None, :] - c[None, :, :], axis=2) + np.eye(len(c)) * 1e9
        i, j = np.unravel_index(np.argmin(d), d.shape)
        if d[i, j] < 1e-6:
            raise ParameterError(
                f"cones {i} and {j} are at the same place {c[i].tolist()}: remove the duplicate"
            )
        c.setflags(write=False)
        object.__setattr__(self, "cones", c)
        if self.length is None:
            object.__setattr__(self, "length", float(c[:, 0].max()))

    @property
    def n_cones(self) -> int:
        return len(self.cones)

    def gates(self) -> tuple[list[tuple[int, int]], np.ndarray]:
        """Gates and waypoints of the exact cones (:func:`detect_gates`)."""
        return detect_gates(self.cones)

    def path(self) -> PiecewiseAffinePath:
        """The desired path through the waypoints of the exact cones (figure 7.7)."""
        return PiecewiseAffinePath(self.gates()[1])


def iso3888_2(vehicle_width: float = VEHICLE_WIDTH, mirrored: bool = False) -> Track:
    """The ISO 3888-2 course (applications.md 3.5): 30 cones, 15 gates, 61 m.

    >>> t = iso3888_2()
    >>> t.n_cones, t.length, len(t.gates()[0])
    (30, 61.0, 15)
    >>> [round(float(y), 4) for y in sorted(set(t.gates()[1][:, 1]))]
    [0.0, 0.3525, 3.577]
    """
    w = float(vehicle_width)
    if not (math.isfinite(w) and 0.5 < w < 3.0):
        raise ParameterError(
            f"vehicle_width must be a car's width in metres (0.5 .. 3), got {vehicle_width}"
        )
    w1, w3, w5 = 1.1 * w + 0.25, w + 1.0, 3.0
    y1, y3, y5 = 0.0, w1 / 2 + 1.0 + w3 / 2, (w5 - w1) / 2
    sections = [
        (np.linspace(0.0, 12.0, 5), y1, w1),
        (np.linspace(25.5, 36.5, 5), y3, w3),
        (np.linspace(49.0, 61.0, 5), y5, w5),
    ]
    sign = -1.0 if mirrored else 1.0
    cones = []
    for xs, yc, width in sections:
        for x in xs:
            cones.append((x, sign * (yc + width / 2)))
            cones.append((x, sign * (yc - width / 2)))
    return Track(np.array(cones), "ISO 3888-2" + (" (mirrored)" if mirrored else ""), 61.0)


def load_cones(path) -> Track:
    """Read a course from a text file: one cone per line, ``X Y`` (metres) separated by blanks or
    a comma; ``#`` starts a comment; blank lines are ignored.

    Raises :class:`invsets.errors.FormatError` (file name and line) for a line that is not two
    numbers, and the errors of :class:`Track` for NaN, duplicates or fewer than two cones.
    """
    p = pathlib.Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise FormatError(f"cannot read the cone file {p}: {exc.strerror or exc}") from None
    rows = []
    for no, line in enumerate(text.splitlines(), 1):
        body = line.split("#", 1)[0].replace(",", " ").split()
        if not body:
            continue
        if len(body) != 2:
            raise FormatError(
                f"{p}:{no}: expected two numbers 'X Y' (metres) per line, got {len(body)} fields: "
                f"{line.strip()!r}"
            )
        try:
            xy = (float(body[0]), float(body[1]))
        except ValueError:
            raise FormatError(
                f"{p}:{no}: not a number in {line.strip()!r}; write 'X Y' in metres"
            ) from None
        if not all(map(math.isfinite, xy)):
            raise FormatError(f"{p}:{no}: NaN or inf in {line.strip()!r}")
        rows.append(xy)
    if len(rows) < 2:
        raise FormatError(f"{p}: {len(rows)} cone(s) found; a course needs at least two (one gate)")
    try:
        return Track(np.array(rows), p.name)
    except ParameterError as exc:
        raise FormatError(f"{p}: {exc}") from None


def save_cones(track: Track, path) -> pathlib.Path:
    """Write ``track`` in the format of :func:`load_cones`."""
    p = pathlib.Path(path)
    lines = [f"# {track.name}: one cone per line, X Y in metres"]
    lines += [f"{x:.6f} {y:.6f}" for x, y in track.cones]
    p.write_text("\n".join(lines) + "\n")
    return p


def lidar_scan(x, cones, max_range: float = 200.0) -> tuple[np.ndarray, np.ndarray]:
    """(7.16), noise-free (G7.8): the cones within ``max_range`` of the COG in the body frame.

    Returns ``(z, index)``: rows ``[Δx, Δy]`` and the indices of the cones seen (the index is
    for diagnostics only; the SLAM does not use it).

    >>> z, i = lidar_scan([0.0, 0.0, math.pi / 2, 0, 10, 0], [[0.0, 5.0], [100.0, 0.0]], 50)
    >>> np.round(z, 12).tolist(), i.tolist()
    ([[5.0, 0.0]], [0])
    """
    if not (max_range > 0):
        raise ParameterError(f"the LIDAR range must be > 0 m, got {max_range}")
    cones = np.asarray(cones, dtype=float).reshape(-1, 2)
    X, Y, psi = float(x[0]), float(x[1]), float(x[2])
    d = cones - [X, Y]
    seen = np.flatnonzero(np.hypot(d[:, 0], d[:, 1]) <= max_range)
    c, s = math.cos(psi), math.sin(psi)
    z = np.column_stack([c * d[seen, 0] + s * d[seen, 1], -s * d[seen, 0] + c * d[seen, 1]])
    return z, seen


def landmark_from_measurement(x, z) -> np.ndarray:
    """The inverse of (7.16): the landmark ``[X_m, Y_m]`` that the body-frame ``z`` points at."""
    X, Y, psi = x[0], x[1], x[2]
    c, s = np.cos(psi), np.sin(psi)
    return np.array([X + c * z[0] - s * z[1], Y + s * z[0] + c * z[1]])


def detect_gates(
    landmarks, dx: float = GATE_DX, dy: tuple = GATE_DY
) -> tuple[list[tuple[int, int]], np.ndarray]:
    """G7.9: pair landmarks into gates and return ``(pairs, waypoints)``.

    Two landmarks form a gate when ``|ΔX| < dx`` and ``dy[0] < |ΔY| < dy[1]``.  Candidate pairs
    are taken greedily by increasing ``|ΔX|`` (then ``|ΔY|``), each landmark in at most one gate.
    Waypoints are the gates' mid-points sorted by increasing ``X`` (section 7.4.3); ``pairs`` are
    in the same order.
    """
    L = np.asarray(landmarks, dtype=float).reshape(-1, 2)
    cand = []
    for i in range(len(L)):
        for j in range(i + 1, len(L)):
            ddx, ddy = abs(L[i, 0] - L[j, 0]), abs(L[i, 1] - L[j, 1])
            if ddx < dx and dy[0] < ddy < dy[1]:
                cand.append((ddx, ddy, i, j))
    cand.sort()
    used, pairs = set(), []
    for _, _, i, j in cand:
        if i not in used and j not in used:
            used.update((i, j))
            pairs.append((i, j))
    mids = np.array([(L[i] + L[j]) / 2 for i, j in pairs]).reshape(-1, 2)
    order = np.argsort(mids[:, 0], kind="stable")
    return [pairs[o] for o in order], mids[order]


class PiecewiseAffinePath:
    """The piecewise-affine path through waypoints sorted by ``X`` (section 7.4.3).

    ``Y^des(X)`` interpolates linearly between waypoints and is held constant outside them;
    ``ψ^des(X) = atan(slope)`` of the piece containing ``X`` (0 outside).  At a waypoint the
    piece to its right is used (the discontinuities of figure 7.8).  Waypoints closer than 1 mm
    in ``X`` are merged (mean ``Y``) so that no piece is vertical.

    >>> p = PiecewiseAffinePath([[0, 0], [10, 1], [20, 1]])
    >>> p.y(5.0), round(p.psi(5.0), 6), p.y(-3.0), p.psi(25.0)
    (0.5, 0.099669, 0.0, 0.0)
    """

    def __init__(self, waypoints) -> None:
        W = np.asarray(waypoints, dtype=float).reshape(-1, 2)
        if len(W) == 0:
            raise ParameterError("a path needs at least one waypoint")
        W = W[np.argsort(W[:, 0], kind="stable")]
        merged = [W[0].copy()]
        count = [1]
        for w in W[1:]:
            if w[0] - merged[-1][0] < 1e-3:
                count[-1] += 1
                merged[-1][1] += (w[1] - merged[-1][1]) / count[-1]
            else:
                merged.append(w.copy())
                count.append(1)
        self.waypoints = np.array(merged)
        self._x = self.waypoints[:, 0]
        self._y = self.waypoints[:, 1]
        slope = np.diff(self._y) / np.diff(self._x) if len(self._x) > 1 else np.zeros(0)
        self._psi = np.concatenate([[0.0], np.arctan(slope), [0.0]])

    def y(self, X):
        """``Y^des`` at ``X`` (scalar or array)."""
        out = np.interp(X, self._x, self._y)
        return float(out) if np.ndim(out) == 0 else out

    def psi(self, X):
        """``ψ^des`` at ``X``: the heading of the piece containing ``X`` (right-continuous)."""
        idx = np.searchsorted(self._x, X, side="right")
        out = self._psi[idx]
        return float(out) if np.ndim(out) == 0 else out

    def reference(self, X, eta: float):
        """The scalar reference ``Y^des + η ψ^des`` of the output ``Y + η ψ`` (7.19), (G7.10)."""
        return self.y(X) + eta * self.psi(X)


def reference_window(
    path: PiecewiseAffinePath,
    x_hat,
    previous,
    rows: int,
    Ts: float,
    eta: float,
    alignment: str = "previous",
) -> np.ndarray:
    """The reference rows ``r_k .. r_{k+rows-1}`` of (7.24) (G7.10), ``r = Y^des + η ψ^des``.

    "Based on the planned control sequence from the previous time-step, future vehicle locations
    are computed and used together with the reference path" (section 7.4.3).  The previous
    step's plan lists the predicted states ``x_{k-1}, x_k, x_{k+1}, ...``; row ``i`` is
    evaluated at the ``X`` of

    * ``alignment="previous"`` (default): the plan's row ``i`` as it stands, ``X_{k-1+i}``
      (the reference of ``x_{k+i}`` is looked up one sample, about 1 m, behind it);
    * ``alignment="shifted"``: the plan shifted by one, ``X_{k+i}`` (what G7.10 writes).

    Beyond the end of the previous plan ``X`` is extrapolated at ``ẋ Ts`` per row; at the first
    step (``previous is None``) row ``i`` is at ``X_k + i ẋ_k Ts``.  Only ``"previous"``
    reproduces the prototype of applications.md 3.9 (RMS 0.106 m, clearance 0.066 m); with
    ``"shifted"`` the car cuts the first corner and its left side passes 8 cm over the cone at
    ``X = 12 m`` (``applications/lane_change/NOTES.md``).
    """
    if alignment not in ("previous", "shifted"):
        raise ParameterError(f"alignment must be 'previous' or 'shifted', got {alignment!r}")
    X0, vx = float(x_hat[0]), float(x_hat[4])
    Xs = X0 + np.arange(rows) * vx * Ts
    if previous is not None and previous.x_pred is not None:
        P = np.asarray(previous.x_pred)  # rows x_{k-1}, x_k, ... of the previous step
        pred = P[:, 0] if alignment == "previous" else P[1:, 0]
        n = min(len(pred), rows)
        Xs[1:n] = pred[1:n]
        last, last_v = pred[n - 1], P[-1, 4]
        for i in range(n, rows):
            Xs[i] = last + (i - n + 1) * last_v * Ts
    return np.asarray(path.reference(Xs, eta), dtype=float).reshape(rows, 1)


def cone_hits(states, cones, prm=None) -> tuple[list[tuple[int, int]], float]:
    """G7.11: ``(hits, clearance)``, the ``(row, cone)`` pairs with the cone centre inside the
    vehicle rectangle at the pose of ``states[row]`` and the smallest signed distance of any
    cone centre to the rectangle over all rows (negative inside)."""
    from .model import VehicleParameters

    prm = VehicleParameters() if prm is None else prm
    S = np.asarray(states, dtype=float)
    C = np.asarray(cones, dtype=float)
    dX = C[None, :, 0] - S[:, None, 0]
    dY = C[None, :, 1] - S[:, None, 1]
    c, s = np.cos(S[:, 2])[:, None], np.sin(S[:, 2])[:, None]
    lon = c * dX + s * dY
    lat = -s * dX + c * dY
    hw = 0.5 * prm.width
    # signed distance to the rectangle [-rear, front] × [-hw, hw]
    ox = np.maximum(lon - prm.front_overhang, -prm.rear_overhang - lon)
    oy = np.abs(lat) - hw
    outside = np.hypot(np.maximum(ox, 0), np.maximum(oy, 0))
    inside = np.minimum(np.maximum(ox, oy), 0)
    dist = outside + inside
    rows, cols = np.nonzero(dist < 0)
    return list(zip(rows.tolist(), cols.tolist(), strict=True)), float(dist.min())
