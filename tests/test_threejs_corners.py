"""Welding corners into vertices by integer keys (corners.py)."""
from __future__ import annotations

import numpy as np
import pytest

from toonshade.mesh import corners


def distinct_pairs(primary, other):
    return len(set(zip(primary.tolist(), map(tuple, np.atleast_2d(other.T).T.tolist()))))


@pytest.mark.parametrize("seed", range(3))
def test_weld_numbers_distinct_keys_and_keeps_them_apart(seed):
    rng = np.random.default_rng(seed)
    primary = rng.integers(0, 50, 2000)
    other = rng.integers(0, 3, 2000) * (rng.random(2000) < 0.3)     # mostly one key per position
    vertex, rep = corners.weld(primary, 50, (other, 3))
    assert len(rep) == distinct_pairs(primary, other)
    np.testing.assert_array_equal(primary[rep[vertex]], primary)
    np.testing.assert_array_equal(other[rep[vertex]], other)


def test_combine_keys_survives_ranges_beyond_int64():
    rng = np.random.default_rng(1)
    cols = [(rng.integers(0, 2 ** 40, 500), 2 ** 40) for _ in range(3)]
    key, _ = corners.combine_keys(cols)
    rows = np.stack([c for c, _ in cols], axis=1)
    assert len(np.unique(key)) == len(np.unique(rows, axis=0))


def test_row_ids_and_weld_rows_exact_even_when_hashes_collide(monkeypatch):
    rng = np.random.default_rng(2)
    rows = rng.integers(0, 4, (3000, 3))
    primary = rng.integers(0, 20, 3000)
    ids, k = corners.row_ids(rows)
    assert k == len(np.unique(rows, axis=0))
    np.testing.assert_array_equal(rows[np.unique(ids, return_index=True)[1]].shape, (k, 3))
    expected = distinct_pairs(primary, rows)
    monkeypatch.setattr(corners, "row_hash", lambda r: np.zeros(len(r), dtype=np.int64))   # every row collides
    ids2, k2 = corners.row_ids(rows)
    assert k2 == k
    vertex, rep = corners.weld_rows(primary, 20, rows)
    assert len(rep) == expected
    np.testing.assert_array_equal(rows[rep[vertex]], rows)
    np.testing.assert_array_equal(primary[rep[vertex]], primary)


def test_float_bits_equal_numbers_equal_keys():
    bits = corners.float_bits(np.array([[0.0, -0.0, 1.5]]))
    assert bits[0, 0] == bits[0, 1] != bits[0, 2]
