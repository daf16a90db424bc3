"""OFF reader (OFF, COFF, NOFF, CNOFF; optional per-vertex normals and
colours). trimesh's OFF loader regroups quads, so this one keeps the file's
face order and names bad records by line."""
from __future__ import annotations

import numpy as np

from .build import check_finite, corner_mesh_arrays, triangulate
from .errors import ModelError
from .limits import check_long_number, check_triangles
from .mesh import Mesh


def read_off(data: bytes, name: str) -> Mesh:
    text = data.decode("utf-8", errors="replace")
    records = []                                   # (line number, tokens)
    for lineno, raw in enumerate(text.splitlines(), 1):
        tokens = raw.split("#", 1)[0].split()
        if tokens:
            records.append((lineno, tokens))
    if not records:
        raise ModelError(name, None, "empty file")
    lineno, head = records[0]
    keyword = head[0].upper()
    if not keyword.endswith("OFF") or set(keyword[:-3]) - set("CN"):
        raise ModelError(name, f"line {lineno}", f"not an OFF file (starts with {head[0][:20]!r})")
    has_normals, has_colors = "N" in keyword[:-3], "C" in keyword[:-3]
    counts_tokens = head[1:] or (records[1][1] if len(records) > 1 else [])
    rest = records[1:] if head[1:] else records[2:]
    try:
        nv, nf = int(counts_tokens[0]), int(counts_tokens[1])
    except (IndexError, ValueError):
        raise ModelError(name, f"line {records[min(1, len(records) - 1)][0]}",
                         "expected the vertex and face counts") from None
    if nv < 0 or nf < 0 or nv + nf > len(rest):
        raise ModelError(name, "counts line",
                         f"declares {nv:,} vertices and {nf:,} faces but the file has only {len(rest):,} more records")
    check_triangles(nf, name, "counts line", f"{nf:,} faces")
    check_long_number(data, name)
    width = 3 + 3 * has_normals
    values = []
    colors = []
    for lineno, tokens in rest[:nv]:
        try:
            row = [float(t) for t in tokens]
        except ValueError:
            raise ModelError(name, f"line {lineno}", "bad number in vertex record") from None
        if len(row) < width + 3 * has_colors:
            raise ModelError(name, f"line {lineno}", f"vertex record needs {width + 3 * has_colors} numbers, has {len(row)}")
        values.append(row[:width])
        if has_colors:
            colors.append(row[width:width + 3])
    vertex = np.asarray(values, dtype=np.float64).reshape(-1, width)
    positions = vertex[:, :3]
    check_finite(name, positions, "vertex", lambda r: f"line {rest[r][0]}")
    lengths, flat = [], []
    for lineno, tokens in rest[nv:nv + nf]:
        try:
            n = int(tokens[0])
            corners = [int(t) for t in tokens[1:n + 1]]
        except ValueError:
            raise ModelError(name, f"line {lineno}", "bad number in face record") from None
        if n < 3 or len(corners) != n:
            raise ModelError(name, f"line {lineno}", f"face with {len(corners)} of {n} corners (needs at least 3)")
        for c in corners:
            if not 0 <= c < nv:
                raise ModelError(name, f"line {lineno}", f"vertex index {c} out of range ({nv} vertices)")
        lengths.append(n)
        flat.extend(corners)
    if not lengths:
        raise ModelError(name, None, "no faces (empty model)")
    check_triangles(sum(lengths) - 2 * len(lengths), name, None, f"{len(lengths):,} faces")
    tri, _ = triangulate(np.asarray(lengths))
    faces = np.asarray(flat, dtype=np.int64)[tri]
    normals = vertex[:, 3:6] if has_normals else None
    rgb = None
    if has_colors:
        rgb = np.asarray(colors, dtype=np.float64)
        rgb = np.clip(rgb / 255.0 if rgb.max(initial=0) > 1.0 else rgb, 0.0, 1.0)
    return Mesh(**corner_mesh_arrays(positions, faces, normals, None, rgb, defer_normals=True), source_format="off")
