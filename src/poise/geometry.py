"""Planar geometry of support polygons (metres, world x-y plane)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def cross(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """a × b of two 3-vectors, as plain floats (for sums of a few of them; numpy's calls cost more)."""
    ax, ay, az = float(a[0]), float(a[1]), float(a[2])
    bx, by, bz = float(b[0]), float(b[1]), float(b[2])
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


def cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    """a × b of two 3-vectors (numpy's general ``cross`` costs ~50 µs a call; this ~2 µs)."""
    return np.array(cross(a, b))


def convex_hull(points: FloatArray) -> FloatArray:
    """Counter-clockwise convex hull of 2-D points (Andrew's monotone chain).

    Args:
        points: (n, 2).

    Returns:
        (k, 2) hull vertices, counter-clockwise, no repeated first vertex.
    """
    pts = sorted({(float(x), float(y)) for x, y in np.asarray(points, dtype=float)})
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def signed_distance(point: FloatArray, polygon: FloatArray) -> float:
    """Distance from ``point`` to the boundary of a convex CCW ``polygon``: > 0 inside, < 0 outside.

    Plain floats: it runs every control period for the log, and numpy's
    small-array calls cost more than the arithmetic.
    """
    n = len(polygon)
    if n == 0:
        return -math.inf
    px, py = float(point[0]), float(point[1])
    vertices = polygon.tolist()
    inside, best = n >= 3, math.inf
    for i in range(n):
        ax, ay = vertices[i]
        bx, by = vertices[(i + 1) % n]
        ex, ey, rx, ry = bx - ax, by - ay, px - ax, py - ay
        length_sq = ex * ex + ey * ey
        t = 0.0 if length_sq == 0.0 else min(1.0, max(0.0, (rx * ex + ry * ey) / length_sq))
        best = min(best, math.hypot(rx - t * ex, ry - t * ey))
        if ex * ry - ey * rx < 0.0:
            inside = False
    return best if inside else -best
