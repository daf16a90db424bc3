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


# -- records -> triangle corners ----------------------------------------------------

_TRI = np.array([0, 1, 2])
_QUAD_A = np.array([0, 1, 3])        # a quad a,b,c,d -> (a,b,d) ...
_QUAD_B = np.array([1, 2, 3])        # ... then (b,c,d)


@dataclass(frozen=True)
class Limits:
    """How many of each thing the indices of the stream may refer to."""

    vertices: int
    normals: int
    colors: int
    materials: int                   # 0: the file has no materials (any index >= 0)
    uvs: tuple[int, ...]             # UVs per layer read


@dataclass
class Corners:
    """File indices per triangle corner, triangles in file order; -1 = absent."""

    vertex: np.ndarray               # (T, 3)
    normal: np.ndarray               # (T, 3) face-vertex normal, -1 = flat
    uv: list[np.ndarray]             # per layer (T, 3), -1 = (0, 0)
    color: np.ndarray                # (T, 3) face-vertex or face colour, -1 = white
    material: np.ndarray             # (T,)
    any_uv: bool
    any_color: bool


class _FirstError:
    """Collects candidate problems; the earliest in the stream is raised."""

    def __init__(self, name: str, place: str):
        self.name, self.place = name, place
        self.found: list[tuple[int, str, str]] = []

    def check(self, values: np.ndarray, pos: np.ndarray, rec: np.ndarray, offsets, limit: int,
              what: str, of: str) -> None:
        """values (n, k) read at record starts ``pos`` + ``offsets`` must be in [0, limit)."""
        bad = (values < 0) | (values >= limit)
        if bad.any():
            r, c = np.unravel_index(int(np.argmax(bad.reshape(-1))), bad.shape)
            p = int(pos[r]) + offsets[c]
            self.found.append((p, f"{self.place}[{p}] (record {int(rec[r])})",
                               f"{what} {int(values[r, c])} out of range ({of})"))

    def raise_first(self) -> None:
        if self.found:
            _, place, message = min(self.found, key=lambda f: f[0])
            raise ModelError(self.name, place, message)


def decode_faces(faces: np.ndarray, limits: Limits, name: str, place: str = "faces",
                 uvs_place: str = "uvs") -> Corners:
    """Decode a whole face stream into per-corner indices, one numpy pass per
    record type present; every index is range-checked (the earliest bad one
    in the stream is reported)."""
    n_uv = len(limits.uvs)
    starts = record_starts(faces, n_uv, name, place)
    types = faces[starts]
    per_record = 1 + (types & QUAD)
    tri_end = np.cumsum(per_record)
    tri_start = tri_end - per_record
    n_tri = int(tri_end[-1]) if len(tri_end) else 0

    out = Corners(vertex=np.empty((n_tri, 3), dtype=np.int64),
                  normal=np.full((n_tri, 3), -1, dtype=np.int64),
                  uv=[np.full((n_tri, 3), -1, dtype=np.int64) for _ in range(n_uv)],
                  color=np.full((n_tri, 3), -1, dtype=np.int64),
                  material=np.zeros(n_tri, dtype=np.int64), any_uv=False, any_color=False)
    errors = _FirstError(name, place)
    material_limit = limits.materials or 2 ** 31             # Mesh.material_ids are int32
    material_of = f"{limits.materials} materials" if limits.materials else "must be in 0 .. 2**31-1"

    for t in np.flatnonzero(np.bincount(types, minlength=256)).tolist():
        lay = record_layout(t, n_uv)
        rec = np.flatnonzero(types == t)
        pos = starts[rec]
        fields = faces[pos[:, None] + np.arange(lay.length)]
        first = tri_start[rec]

        def put(dst: np.ndarray, cols: np.ndarray) -> None:
            if lay.quad:
                dst[first] = cols[:, _QUAD_A]
                dst[first + 1] = cols[:, _QUAD_B]
            else:
                dst[first] = cols[:, _TRI]

        def take(offsets, limit: int, what: str, of: str) -> np.ndarray:
            cols = fields[:, list(offsets)]
            errors.check(cols, pos, rec, list(offsets), limit, what, of)
            return cols

        put(out.vertex, take(lay.vertices, limits.vertices, "vertex index", f"{limits.vertices} vertices"))
        if lay.material is not None:
            m = take((lay.material,), material_limit, "material index", material_of)[:, 0]
            out.material[first] = m
            if lay.quad:
                out.material[first + 1] = m
        for layer, offsets in enumerate(lay.uvs):
            out.any_uv = True
            put(out.uv[layer], take(offsets, limits.uvs[layer], "uv index",
                                    f"{limits.uvs[layer]} UVs in {uvs_place}[{layer}]"))
        if lay.face_normal is not None:       # read, then replaced by computeFaceNormals()
            take((lay.face_normal,), limits.normals, "face normal index", f"{limits.normals} normals")
        if lay.vertex_normals is not None:
            put(out.normal, take(lay.vertex_normals, limits.normals, "normal index",
                                 f"{limits.normals} normals"))
        if lay.face_color is not None:
            fc = take((lay.face_color,), limits.colors, "face colour index", f"{limits.colors} colours")
            if lay.vertex_colors is None:
                put(out.color, np.repeat(fc, len(lay.vertices), axis=1))
                out.any_color = True
        if lay.vertex_colors is not None:
            put(out.color, take(lay.vertex_colors, limits.colors, "colour index", f"{limits.colors} colours"))
            out.any_color = True
    errors.raise_first()
    return out
