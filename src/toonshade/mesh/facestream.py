"""The format-3 face stream: variable-length records, found without a per-face loop.

A record is a type integer followed by a number of indices that the type's
bits fix (see :func:`record_layout`). Finding where each record starts is a
sequential problem (each start depends on the previous record's type); it is
solved in numpy:

* along *runs* of records of equal type, the starts are an arithmetic
  progression, checked a chunk at a time (real files are one long run, or a
  few: quads and triangles);
* when a stream switches type often, by pointer doubling over all positions
  (``next[i] = i + length(type at i)``): log2(records) numpy passes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ModelError

QUAD, MATERIAL, FACE_UV, FACE_VERTEX_UV, FACE_NORMAL, FACE_VERTEX_NORMAL, FACE_COLOR, FACE_VERTEX_COLOR = (
    1 << b for b in range(8))

#: After this many runs of equal type, switch to pointer doubling.
MAX_RUNS = 48


@dataclass(frozen=True)
class Layout:
    """Where the fields of one record type sit, as offsets from the type integer."""

    type: int
    length: int                       # type integer included
    vertices: tuple[int, ...]
    material: int | None
    uvs: tuple[tuple[int, ...], ...]  # one tuple of offsets per UV layer read
    face_normal: int | None
    vertex_normals: tuple[int, ...] | None
    face_color: int | None
    vertex_colors: tuple[int, ...] | None

    @property
    def quad(self) -> bool:
        return len(self.vertices) == 4


def record_layout(t: int, n_uv_layers: int) -> Layout:
    """The fields of a record of type ``t`` in r73's order (bit 2 reads nothing)."""
    nv = 4 if t & QUAD else 3
    off = 1

    def take(n: int) -> tuple[int, ...]:
        nonlocal off
        out = tuple(range(off, off + n))
        off += n
        return out

    vertices = take(nv)
    material = take(1)[0] if t & MATERIAL else None
    uvs = tuple(take(nv) for _ in range(n_uv_layers)) if t & FACE_VERTEX_UV else ()
    face_normal = take(1)[0] if t & FACE_NORMAL else None
    vertex_normals = take(nv) if t & FACE_VERTEX_NORMAL else None
    face_color = take(1)[0] if t & FACE_COLOR else None
    vertex_colors = take(nv) if t & FACE_VERTEX_COLOR else None
    return Layout(t, off, vertices, material, uvs, face_normal, vertex_normals, face_color, vertex_colors)


def length_table(n_uv_layers: int) -> np.ndarray:
    """Record length (type integer included) for every type 0..255."""
    return np.array([record_layout(t, n_uv_layers).length for t in range(256)], dtype=np.int64)


def _type_problem(value: int) -> str:
    if value < 0:
        return f"face type {value} is negative"
    return f"face type {value} has unknown bits {value & ~0xFF:#x} (three.js r73 reads bits 0-7)"


def record_starts(faces: np.ndarray, n_uv_layers: int, name: str,
                  place: str = "faces") -> np.ndarray:
    """Start offset of every record of ``faces`` (int64 array), in order.

    Raises ModelError at the first record whose type is invalid or that runs
    past the end of the stream.
    """
    n = len(faces)
    lengths = length_table(n_uv_layers)
    pieces: list[np.ndarray] = []
    records = 0
    p = 0
    runs = 0
    while p < n:
        t = int(faces[p])
        if t < 0 or t > 255:
            raise ModelError(name, f"{place}[{p}] (record {records})", _type_problem(t))
        step = int(lengths[t])
        if p + step > n:
            raise ModelError(name, f"{place}[{p}] (record {records})",
                             f"truncated face stream: a type-{t} record needs {step} values, "
                             f"{n - p} left")
        if runs >= MAX_RUNS:
            rest = _starts_by_doubling(faces, p, lengths, name, place, records)
            pieces.append(rest)
            return np.concatenate(pieces)
        runs += 1
        # records of type t at p, p+step, ...: extend chunk by chunk
        chunk = 1024
        while True:
            k_max = (n - p) // step
            k = min(chunk, k_max)
            cand = p + step * np.arange(k, dtype=np.int64)
            same = faces[cand] == t
            if same.all():
                pieces.append(cand)
                records += k
                p += step * k
                if k == k_max:
                    break
                chunk *= 4
            else:
                j = int(np.argmin(same))
                pieces.append(cand[:j])
                records += j
                p += step * j
                break
    return np.concatenate(pieces) if pieces else np.zeros(0, dtype=np.int64)


def _starts_by_doubling(faces: np.ndarray, p0: int, lengths: np.ndarray, name: str,
                        place: str, records_before: int) -> np.ndarray:
    """Record starts from ``p0`` to the end by pointer doubling.

    Node ``i`` (offset from p0) points to the next record's start; the end of
    the stream and every invalid record point to themselves, so the chain
    from 0 stops there.
    """
    sub = faces[p0:]
    m = len(sub)
    idx_t = np.int32 if m < 2 ** 31 - 1 else np.int64
    pos = np.arange(m + 1, dtype=idx_t)
    valid = (sub >= 0) & (sub <= 255)
    step = np.where(valid, lengths[np.clip(sub, 0, 255)], 0)
    nxt = pos.copy()
    target = pos[:m] + step
    fits = valid & (target <= m)
    nxt[:m] = np.where(fits, target, pos[:m])
    chain = np.zeros(1, dtype=idx_t)
    jump = nxt
    while True:
        last = chain[-1]
        if nxt[last] == last:       # the chain has stopped: complete
            break
        more = jump[chain]
        more = more[more > last]            # non-decreasing; repeats where it stopped
        if len(more) > 1:
            more = more[np.r_[True, more[1:] != more[:-1]]]
        chain = np.concatenate([chain, more])
        jump = jump[jump]
    last = int(chain[-1])
    if last != m:
        at = p0 + last
        t = int(faces[at])
        where = f"{place}[{at}] (record {records_before + len(chain) - 1})"
        if t < 0 or t > 255:
            raise ModelError(name, where, _type_problem(t))
        raise ModelError(name, where, f"truncated face stream: a type-{t} record needs "
                                      f"{int(lengths[t])} values, {len(faces) - at} left")
    return chain[:-1].astype(np.int64) + p0
