"""Points near each other on screen, for the line engine's neighbour queries
(ends across gaps, free ends): a few thousand points a frame, at radii of a
few pixels. The points are cut into bands as tall as the radius and sorted
by (band, x), so that the neighbours of a point within the radius are two
runs of that order (its band and the next one's), found by ``searchsorted``.
Plain numpy: as fast as a k-d tree at these sizes, and a frame imports no
SciPy (half a second of every process's start). Where every point lies on
the screen and a near miss may count, :class:`PixelSet` answers by pixels:
a mark per point, a disc looked up per query."""
from __future__ import annotations

import math

import numpy as np


class _Bands:
    """``points`` (N, 2) sorted by (band of height ``radius``, x), as one float key."""

    def __init__(self, points: np.ndarray, radius: float, lo: np.ndarray, span: float):
        self.x, self.y = points[:, 0], points[:, 1]
        self.radius, self.lo = radius, lo
        # one band's keys never reach the next's (a margin of the radius either side)
        self.stride = span + 4.0 * radius + 1.0
        key = self.keys(points)
        self.order = np.argsort(key, kind="stable")
        self.sorted = key.take(self.order)
        # the runs are found a little wide (the keys' rounding); the distance test is exact
        self.slack = radius * (1.0 + 1e-9) + 1e-12 * float(np.abs(key).max(initial=0.0) + self.stride)

    def keys(self, points: np.ndarray) -> np.ndarray:
        """The key of each of ``points`` (N, 2) on this grid."""
        band = np.floor((points[:, 1] - self.lo[1]) * (1.0 / self.radius))
        return band * self.stride + (points[:, 0] - self.lo[0])

    def run(self, key: np.ndarray, shift: float):
        """(start, count) of the sorted points with keys within the slack of ``key + shift``."""
        start = np.searchsorted(self.sorted, key + (shift - self.slack), "left")
        return start, np.searchsorted(self.sorted, key + (shift + self.slack), "right") - start


def _expand(start: np.ndarray, count: np.ndarray):
    """(owner, position): position runs over ``start[k] .. start[k] + count[k] - 1`` for each owner k."""
    owner = np.repeat(np.arange(len(count)), count)
    first = np.cumsum(count) - count
    return owner, np.arange(int(count.sum()), dtype=np.int64) - first.take(owner) + start.take(owner)


def _frame(*sets: np.ndarray):
    both = np.concatenate(sets) if len(sets) > 1 else sets[0]
    lo = both.min(axis=0)
    return lo, float(both[:, 0].max() - lo[0])


def close_pairs(points: np.ndarray, radius: float) -> np.ndarray:
    """(K, 2) int64: every pair ``i < j`` of ``points`` (N, 2) at most
    ``radius`` apart (``dx*dx + dy*dy <= radius*radius``), sorted by i, then j."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    n = len(points)
    if n < 2 or not radius > 0:
        return np.zeros((0, 2), np.int64)
    b = _Bands(points, radius, *_frame(points))
    sk, pos = b.sorted, np.arange(n)
    # in its own band: the points after it in the order, up to the radius to its right
    near = np.searchsorted(sk, sk + b.slack, "right") - pos - 1
    a1, p1 = _expand(pos + 1, near)
    # in the band below: up to the radius either side
    a2, p2 = _expand(*b.run(sk, b.stride))
    i = b.order.take(np.concatenate([a1, a2]))
    j = b.order.take(np.concatenate([p1, p2]))
    dx, dy = b.x.take(i) - b.x.take(j), b.y.take(i) - b.y.take(j)
    keep = dx * dx + dy * dy <= radius * radius
    i, j = i.compress(keep), j.compress(keep)
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    by = np.lexsort((hi, lo))
    pairs = np.empty((len(lo), 2), np.int64)
    pairs[:, 0], pairs[:, 1] = lo.take(by), hi.take(by)
    return pairs


def near_other(queries: np.ndarray, query_label: np.ndarray, points: np.ndarray, label: np.ndarray,
               radius: float) -> np.ndarray:
    """(Q,) bool: whether a point of ``points`` whose label is not the
    query's lies closer than ``radius`` (strictly) to each query point."""
    queries = np.asarray(queries, dtype=np.float64).reshape(-1, 2)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    out = np.zeros(len(queries), bool)
    if len(queries) == 0 or len(points) == 0 or not radius > 0:
        return out
    lo, span = _frame(points, queries)
    b = _Bands(points, radius, lo, span)
    qkey = b.keys(queries)                              # the queries on the points' grid
    label, query_label = np.asarray(label), np.asarray(query_label)
    for shift in (-b.stride, 0.0, b.stride):            # the band above, its own, the band below
        owner, at = _expand(*b.run(qkey, shift))
        if len(owner) == 0:
            continue
        p = b.order.take(at)
        dx, dy = queries[:, 0].take(owner) - b.x.take(p), queries[:, 1].take(owner) - b.y.take(p)
        hit = (dx * dx + dy * dy < radius * radius) & (label.take(p) != query_label.take(owner))
        out[owner.compress(hit)] = True
    return out


class PixelSet:
    """``points`` (N, 2, output pixels) marked on the pixel grid of an image
    of ``size`` (w, h), for queries of radius up to ``reach``: whether a
    point lies within about a radius of a query (the pixels of a disc of
    that radius around the query's pixel). Points and queries off the image
    by more than ``reach`` count as near nothing."""

    def __init__(self, points: np.ndarray, size: tuple[int, int], reach: float):
        self.margin = max(1, int(math.ceil(reach))) + 1
        self.w = int(size[0]) + 2 * self.margin
        self.h = int(size[1]) + 2 * self.margin
        self.grid = np.zeros(self.w * self.h, bool)
        self.empty = len(points) == 0
        if not self.empty:
            flat, ok = self._cells(points, 0)
            self.grid[flat.compress(ok)] = True

    def _cells(self, pts: np.ndarray, border: int):
        x = np.floor(pts[:, 0]).astype(np.int64) + self.margin
        y = np.floor(pts[:, 1]).astype(np.int64) + self.margin
        ok = (x >= border) & (x < self.w - border) & (y >= border) & (y < self.h - border)
        return y * self.w + x, ok

    def near(self, queries: np.ndarray, radius: float) -> np.ndarray:
        """(Q,) bool: a point lies within about ``radius`` (<= ``reach``) of each query."""
        out = np.zeros(len(queries), bool)
        if len(queries) == 0 or self.empty:
            return out
        r = max(1, int(round(radius)))
        flat, ok = self._cells(queries, r)
        at = np.flatnonzero(ok)
        flat = flat.take(at)
        hit = np.zeros(len(at), bool)
        for dy in range(-r, r + 1):
            for dx in range(-r, r + 1):
                if dx * dx + dy * dy <= (radius + 0.5) ** 2:
                    hit |= self.grid.take(flat + (dy * self.w + dx))
        out[at] = hit
        return out
