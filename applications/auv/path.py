"""The waypoint path of chapter 5: tangents (5.7), cross-track error (5.8), closest segment.

Segment ``l_j`` joins ``w_j`` and ``w_{j+1}``; (5.7) ``t_j = (w_{j+1} - w_j) / ||w_{j+1} - w_j||``;
(5.8) ``e_j = ||(p - w_j) × t_j||``, the distance of ``p`` from the *line* through ``l_j``.
The active segment ``j`` is the one closest to ``p`` (Euclidean distance to the finite segment,
ties to the lower index; substitute G5.8).  For the NLP the error is smoothed,
``sqrt(||(p - w_j) × t_j||² + ε²)`` with ``ε = 1e-4 m`` (G5.9); the reported RMS uses the exact norm.
"""

from __future__ import annotations

import numpy as np

from invsets.errors import DimensionError, ParameterError

__all__ = ["WaypointPath", "TABLE_5_1"]

#: Waypoints A..E of table 5.1 (m)
TABLE_5_1 = np.array(
    [[1.0, 1.0, 0.0], [9.0, 9.0, 0.0], [10.0, 10.0, 4.0], [17.0, 10.0, 5.0], [18.0, 9.0, 8.0]]
)


def _cross(a, b) -> np.ndarray:
    """``a × b`` for 3-vectors (``np.cross`` costs ~0.5 ms per call in the NLP's inner loop)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


class WaypointPath:
    """Straight segments through ``waypoints`` (rows, at least two, consecutive ones distinct)."""

    def __init__(self, waypoints=TABLE_5_1, smoothing: float = 1e-4) -> None:
        W = np.array(waypoints, dtype=float)
        if W.ndim != 2 or W.shape[1] != 3 or W.shape[0] < 2:
            raise DimensionError(f"waypoints must be rows of 3 coordinates, at least two; got {W.shape}")
        d = np.diff(W, axis=0)
        lengths = np.linalg.norm(d, axis=1)
        if np.any(lengths <= 0):
            raise ParameterError(f"consecutive waypoints must differ; segment lengths {lengths.tolist()}")
        if not smoothing >= 0:
            raise ParameterError(f"smoothing must be >= 0, got {smoothing}")
        W.setflags(write=False)
        self.waypoints = W
        self.lengths = lengths
        self.tangents = d / lengths[:, None]  # (5.7)
        self.tangents.setflags(write=False)
        self.smoothing = float(smoothing)

    @property
    def n_segments(self) -> int:
        return self.waypoints.shape[0] - 1

    def cross_track(self, p, j: int) -> float:
        """``e_j = ||(p - w_j) × t_j||`` (5.8), exact."""
        return float(np.linalg.norm(_cross(np.asarray(p, dtype=float) - self.waypoints[j], self.tangents[j])))

    def smooth_cross_track(self, p, j: int) -> float:
        """``sqrt(e_j² + ε²)`` (G5.9), the output of the controller's model."""
        c = _cross(np.asarray(p, dtype=float) - self.waypoints[j], self.tangents[j])
        return float(np.sqrt(c @ c + self.smoothing**2))

    def smooth_cross_track_gradient(self, p, j: int) -> np.ndarray:
        """``∂/∂p sqrt(e_j² + ε²)``: with ``c = (p - w_j) × t_j = -S(t_j)(p - w_j)``, ``-cᵀ S(t_j) / e``."""
        t = self.tangents[j]
        c = _cross(np.asarray(p, dtype=float) - self.waypoints[j], t)
        e = np.sqrt(c @ c + self.smoothing**2)
        return _cross(t, c) / e  # -S(t)ᵀ c = -(c × t) = t × c

    def segment_distance(self, p, j: int) -> float:
        """Euclidean distance from ``p`` to the finite segment ``l_j``."""
        p = np.asarray(p, dtype=float)
        a = self.waypoints[j]
        s = np.clip((p - a) @ self.tangents[j], 0.0, self.lengths[j])
        return float(np.linalg.norm(p - a - s * self.tangents[j]))

    def closest_segment(self, p) -> int:
        """The index ``j`` of the segment closest to ``p`` (ties: the lower index; G5.8)."""
        d = [self.segment_distance(p, j) for j in range(self.n_segments)]
        return int(np.argmin(d))
