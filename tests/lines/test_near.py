"""Neighbour queries on screen (lines.near) against brute force: every pair,
ties at exactly the radius, duplicates, points far apart, and empty input."""
from __future__ import annotations

import numpy as np
import pytest

from toonshade.lines.near import close_pairs, near_other


def _points(rng, n, r):
    pts = rng.uniform(-50, rng.choice([20.0, 400.0]), (n, 2))
    if n > 20:
        pts[: n // 4] = np.round(pts[: n // 4])                   # duplicates and lattice ties
        k = n // 10                                              # points at exactly the radius
        pts[n // 4:n // 4 + k] = pts[:k] + rng.choice([[r, 0], [0, r], [r * 0.6, r * 0.8], [-r, 0]])
    return pts


def _brute_pairs(pts, r):
    d2 = ((pts[:, None, :] - pts[None, :, :]) ** 2).sum(-1)
    i, j = np.nonzero(np.triu(d2 <= r * r, 1))
    return np.stack([i, j], 1)


@pytest.mark.parametrize("seed", range(40))
def test_close_pairs_are_every_pair_within_the_radius(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(0, 600))
    r = float(rng.choice([0.5, 1.0, 2.5, 7.0]))
    pts = _points(rng, n, r)
    got = close_pairs(pts, r)
    want = _brute_pairs(pts, r) if n else np.zeros((0, 2), np.int64)
    np.testing.assert_array_equal(got, want.reshape(-1, 2))


@pytest.mark.parametrize("seed", range(40))
def test_near_other_finds_another_label_strictly_within_the_radius(seed):
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 500)), int(rng.integers(1, 80))
    r = float(rng.choice([0.5, 2.0, 6.0]))
    pts = _points(rng, n, r)
    queries = pts[rng.integers(0, n, m)]
    label, query_label = rng.integers(0, 4, n), rng.integers(0, 4, m)
    d2 = ((queries[:, None, :] - pts[None, :, :]) ** 2).sum(-1)
    want = ((d2 < r * r) & (label[None, :] != query_label[:, None])).any(1)
    np.testing.assert_array_equal(near_other(queries, query_label, pts, label, r), want)


def test_near_other_is_not_limited_to_the_nearest_few():
    # 40 points of the query's own line lie nearer than the other line's one: it still counts
    own = np.c_[np.linspace(0.0, 3.9, 40), np.zeros(40)]
    pts = np.concatenate([own, [[0.0, 4.5]]])
    label = np.r_[np.zeros(40, int), 1]
    assert near_other(np.zeros((1, 2)), np.zeros(1, int), pts, label, 5.0).tolist() == [True]
    assert near_other(np.zeros((1, 2)), np.zeros(1, int), pts, label, 4.5).tolist() == [False]   # strictly


def test_empty_and_degenerate_input():
    assert close_pairs(np.zeros((0, 2)), 1.0).shape == (0, 2)
    assert close_pairs(np.zeros((1, 2)), 1.0).shape == (0, 2)
    assert close_pairs(np.zeros((5, 2)), 0.0).shape == (0, 2)
    assert close_pairs(np.zeros((3, 2)), 1.0).tolist() == [[0, 1], [0, 2], [1, 2]]       # one spot
    assert near_other(np.zeros((0, 2)), np.zeros(0), np.zeros((3, 2)), np.zeros(3), 1.0).shape == (0,)
    assert near_other(np.zeros((2, 2)), np.zeros(2), np.zeros((0, 2)), np.zeros(0), 1.0).tolist() == [False, False]


def test_pixel_set_finds_points_within_about_the_radius():
    from toonshade.lines.near import PixelSet
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 100, (300, 2))
    queries = rng.uniform(-5, 105, (2000, 2))
    d = np.sqrt(((queries[:, None, :] - pts[None, :, :]) ** 2).sum(-1)).min(axis=1)
    got = PixelSet(pts, (100, 100), 2.0).near(queries, 2.0)
    on = (queries >= 0).all(axis=1) & (queries < 100).all(axis=1)
    assert got[on & (d <= 1.0)].all()                 # a point within radius - 1 is always found
    assert not got[d > 2.0 + 2.0].any()               # nothing beyond radius + 2 (the pixels' rounding)
    assert not PixelSet(np.zeros((0, 2)), (10, 10), 2.0).near(queries, 2.0).any()
