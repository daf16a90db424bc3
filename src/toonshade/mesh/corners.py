"""Welding triangle corners into vertices by integer keys.

Each corner has a *primary* key (its position index in the file) and an
*other* key (everything else that makes corners differ: normal index, UV
indices, colour index, combined into one int64). Corners with equal keys
become one vertex. Most corners of a smooth mesh share their other key with
every corner of the same position, so those are welded with a table lookup;
only the rest go through a sort. Rows of integers (float bit patterns, when
smoothing normals) are keyed by a 64-bit hash that is checked exactly.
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
            key, span = _compress(key)
        if span * size >= _LIMIT:
            values, size = _compress(values)
        key = key * size + values
        span *= size
    if key is None:
        return None
    return key, span


def first_appearance(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Number equal keys (M,) as one, or equal rows of (M, k), 0..K-1 in the
    order each first appears: ``(number of each (M,), its first place (K,))``
    (the readers keep the file's vertex order so)."""
    _, first, inverse = np.unique(keys, axis=0 if keys.ndim == 2 else None, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return rank[inverse.reshape(-1)], first[order]


def _compress(values: np.ndarray) -> tuple[np.ndarray, int]:
    uniq, inverse = np.unique(values, return_inverse=True)
    return inverse.reshape(-1).astype(np.int64), len(uniq)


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


def row_ids(rows: np.ndarray) -> tuple[np.ndarray, int]:
    """Number the distinct rows of an integer array (M, k): ``(ids (M,), K)``,
    in the order of a 64-bit hash of the rows (:func:`_number`: one plain
    sort, checked exactly)."""
    rows = np.ascontiguousarray(rows)
    if rows.ndim != 2:
        raise ValueError("row_ids takes a 2-D array")
    if len(rows) == 0:
        return np.zeros(0, dtype=np.int64), 0
    return _number(_hash(rows), rows)


def row_hash(rows: np.ndarray) -> np.ndarray:
    """A 64-bit hash (as int64) of each row of an integer array (M, k)."""
    return _hash(np.ascontiguousarray(rows).astype(np.int64, copy=False)).view(np.int64)


def weld_rows(primary: np.ndarray, primary_range: int, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`weld` with the other key given as integer rows (M, k): welded by
    a hash of the rows, checked exactly afterwards (and redone exactly with
    :func:`row_ids` should two different rows ever share a hash)."""
    vertex, rep = weld(primary, primary_range, (row_hash(rows), 2 ** 64))
    if not (rows[rep[vertex]] == rows).all():
        vertex, rep = weld(primary, primary_range, row_ids(rows))
    return vertex, rep


def value_ids(values: np.ndarray) -> tuple[np.ndarray, int]:
    """Number the distinct rows of a float array (M, k) by value: ``(ids (M,),
    K)``, -0.0 equal to +0.0: :func:`row_ids` of :func:`float_bits`, with
    the rows' bits hashed as stored (no 64-bit copy of every number)."""
    bits = (np.ascontiguousarray(values, dtype=np.float32) + np.float32(0.0)).view(np.uint32)
    if bits.ndim != 2:
        raise ValueError("value_ids takes a 2-D array")
    if len(bits) == 0:
        return np.zeros(0, dtype=np.int64), 0
    return _number(_hash(bits), bits)


def _number(h: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, int]:
    """Number rows (M, k) of integers by their hashes ``h`` (uint64, M;
    overwritten). The hash's top bits and the row number are packed into one
    integer so that a plain sort (SIMD, much faster than an argsort) brings
    equal rows together; neighbours are then compared exactly,
    and a run of equal hashes holding different rows (rare) is ordered by
    the rows themselves."""
    m = len(h)
    shift = np.uint64(max(1, (m - 1).bit_length()))
    h ^= np.uint64(1 << 63)                          # ordered as signed numbers (as ever: ids stay put)
    h >>= shift                                      # the hash's top bits, then the row
    h <<= shift
    h |= np.arange(m, dtype=np.uint64)
    h.sort()
    row = (h & ((np.uint64(1) << shift) - np.uint64(1))).astype(np.int64)
    h >>= shift
    new_hash = h[1:] != h[:-1]
    cols = [c[row] for c in _words(rows)]            # the rows in sorted order, column-wise
    differ = _differ(cols)
    clash = differ & ~new_hash
    if clash.any():
        run = np.concatenate([[0], np.cumsum(new_hash)])
        sel = np.flatnonzero(np.isin(run, run[1:][clash]))
        order = np.lexsort([c[sel] for c in reversed(cols)] + [run[sel]])
        row[sel] = row[sel][order]
        for c in cols:
            c[sel] = c[sel][order]
        differ = _differ(cols)
    start = np.empty(m, dtype=np.int64)
    start[0] = 0
    np.cumsum(differ, out=start[1:])
    ids = np.empty(m, dtype=np.int64)
    ids[row] = start
    return ids, int(start[-1]) + 1


def _words(rows: np.ndarray) -> list[np.ndarray]:
    """The columns of integer rows (M, k) for an exact comparison, two 32-bit
    columns packed in one 64-bit word (fewer random gathers)."""
    if rows.dtype.itemsize != 4 or rows.shape[1] < 2:
        return [rows[:, j] for j in range(rows.shape[1])]
    pairs = rows.shape[1] // 2
    packed = np.ascontiguousarray(rows[:, :2 * pairs]).view(np.uint64)
    words = [packed[:, j] for j in range(pairs)]
    return words + ([rows[:, -1]] if rows.shape[1] % 2 else [])


def _differ(cols: list[np.ndarray]) -> np.ndarray:
    """Where each row differs from the row before it (rows given column-wise)."""
    out = cols[0][1:] != cols[0][:-1]
    for c in cols[1:]:
        out |= c[1:] != c[:-1]
    return out


def _hash(rows: np.ndarray) -> np.ndarray:
    """A 64-bit hash (uint64) of each row of an integer array (M, k) of 32- or
    64-bit words: equal words, equal hashes, whichever width holds them."""
    h = np.full(len(rows), 0x243F6A8885A308D3, dtype=np.uint64)
    with np.errstate(over="ignore"):
        for j in range(rows.shape[1]):
            col = rows[:, j]
            h ^= col.view(np.uint64) if col.dtype.itemsize == 8 else col.astype(np.uint64)
            h *= np.uint64(0x9E3779B97F4A7C15)
            h ^= h >> np.uint64(29)
    return h


def float_bits(values: np.ndarray) -> np.ndarray:
    """float32 values as their bit patterns (int64), -0.0 made +0.0: equal
    numbers get equal integers."""
    v = np.ascontiguousarray(values, dtype=np.float32) + np.float32(0.0)
    return v.view(np.uint32).astype(np.int64)
