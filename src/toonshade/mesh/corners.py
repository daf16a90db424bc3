"""Welding triangle corners into vertices by integer keys.

Each corner has a *primary* key (its position index in the file) and an
*other* key (everything else that makes corners differ: normal index, UV
indices, colour index, combined into one int64). Corners with equal keys
become one vertex. Most corners of a smooth mesh share their other key with
every corner of the same position, so those are welded with a table lookup;
only the rest go through a sort.
"""
from __future__ import annotations

import numpy as np

_LIMIT = 2 ** 62


def combine_keys(columns: list[tuple[np.ndarray, int]]) -> tuple[np.ndarray, int] | None:
    """Mixed-radix combination of non-negative integer columns ``(values, range)``.

    Returns ``(key, range)`` or None when there are no columns. When the
    product of ranges would overflow int64, the partial key is compressed
    to its distinct values first (a sort, only in that rare case).
    """
    key: np.ndarray | None = None
    span = 1
    for values, size in columns:
        size = max(int(size), 1)
        if key is None:
            key, span = values.astype(np.int64, copy=False), size
            continue
        if span * size >= _LIMIT:
            uniq, inverse = np.unique(key, return_inverse=True)
            key, span = inverse.reshape(-1).astype(np.int64), len(uniq)
        key = key * size + values
        span *= size
    if key is None:
        return None
    return key, span


def weld(primary: np.ndarray, primary_range: int,
         other: tuple[np.ndarray, int] | None) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(vertex_of_corner, representative_corner)``.

    ``vertex_of_corner`` (M,) numbers the distinct ``(primary, other)`` keys
    0..K-1; ``representative_corner`` (K,) gives one corner of each.
    """
    m = len(primary)
    primary = primary.astype(np.int64, copy=False)
    if other is None:
        ids, id_range = primary, primary_range
    else:
        okey, orange = other
        table = np.empty(primary_range, dtype=np.int64)
        table[primary] = okey                        # some corner's key per position
        same = table[primary] == okey
        if same.all():
            ids, id_range = primary, primary_range
        else:
            diff = np.flatnonzero(~same)
            pair = combine_keys([(primary[diff], primary_range), (okey[diff], orange)])
            assert pair is not None
            _, inverse = np.unique(pair[0], return_inverse=True)
            ids = primary.copy()
            ids[diff] = primary_range + inverse.reshape(-1)
            id_range = primary_range + int(inverse.max()) + 1
    present = np.zeros(id_range, dtype=bool)
    present[ids] = True
    renumber = np.cumsum(present, dtype=np.int64) - 1
    vertex = renumber[ids]
    count = int(renumber[-1]) + 1 if id_range else 0
    rep = np.empty(count, dtype=np.int64)
    rep[vertex] = np.arange(m, dtype=np.int64)
    return vertex, rep
