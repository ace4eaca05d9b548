"""Independent geometry for the safety tests: exact distances from segments to voxel cubes."""

import numpy as np

from pierguard.world.grid import OccupancyGrid


def segment_box_distance(a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Exact distance from segment ``a -> b`` (3,) to each box ``[lo, hi]`` (m, 3), shape (m,).

    The squared distance is convex and piecewise quadratic in the segment parameter,
    with breaks where a coordinate crosses a box face; each piece is minimised in
    closed form.
    """
    d = b - a
    with np.errstate(divide="ignore", invalid="ignore"):
        cross = np.concatenate([(lo - a) / d, (hi - a) / d], axis=1)
    cross = np.where(np.isfinite(cross) & (cross > 0) & (cross < 1), cross, 0.0)
    breaks = np.sort(np.concatenate([np.zeros((len(lo), 1)), cross, np.ones((len(lo), 1))], axis=1), axis=1)
    best = np.full(len(lo), np.inf)
    for piece in range(breaks.shape[1] - 1):
        t0, t1 = breaks[:, piece], breaks[:, piece + 1]
        mid = a + 0.5 * (t0 + t1)[:, None] * d
        # On this piece each axis gap is 0, lo - p(t) or p(t) - hi: alpha + beta t.
        below, above = mid < lo, mid > hi
        alpha = np.where(below, lo - a, np.where(above, a - hi, 0.0))
        beta = np.where(below, -d, np.where(above, d, 0.0))
        bb = (beta * beta).sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(bb > 0, -(alpha * beta).sum(axis=1) / bb, t0)
        t = np.clip(t, t0, t1)
        gap = alpha + beta * t[:, None]
        best = np.minimum(best, (gap * gap).sum(axis=1))
    return np.sqrt(best)


def border_distance(points: np.ndarray, grid: OccupancyGrid) -> float:
    """Smallest distance from points (k, 3) to the map's outside, 0 for a point outside; metres.

    Inside the box it is ``min(p - lo, hi - p)``, a minimum of linear functions, so over a
    segment it is smallest at an end: the points of a polyline are enough.
    """
    lo, hi = grid.bounds
    points = np.atleast_2d(points)
    return float(max(np.minimum(points - lo, hi - points).min(), 0.0))


def clearance_of(path: np.ndarray, grid: OccupancyGrid) -> float:
    """Smallest distance from a polyline (k, 3) to any blocked cube of ``grid`` or to the map's outside, metres."""
    border = border_distance(path, grid)
    cubes = np.argwhere(grid.occupancy)
    if not len(cubes):
        return border
    lo = grid.origin + grid.resolution * cubes
    hi = lo + grid.resolution
    if len(path) == 1:
        return min(border, float(segment_box_distance(path[0], path[0], lo, hi).min()))
    return min(border, min(float(segment_box_distance(p, q, lo, hi).min()) for p, q in zip(path[:-1], path[1:])))
