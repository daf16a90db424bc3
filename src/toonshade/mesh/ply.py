"""PLY reader: the header is checked here (counts are refused before anything
is allocated), the body is parsed by trimesh, and the raw element data is
turned into a :class:`Mesh` in file order (trimesh itself regroups faces)."""
from __future__ import annotations

import io
import warnings

import numpy as np

from .build import check_finite, check_indices, corner_mesh_arrays, triangulate
from .errors import ModelError
from .mesh import Mesh

_SIZES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2,
          "uint16": 2, "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4,
          "double": 8, "float64": 8}
_UV_NAMES = [("s", "t"), ("u", "v"), ("texture_u", "texture_v"), ("texture_s", "texture_t")]
_COLOR_NAMES = [("red", "green", "blue"), ("r", "g", "b"), ("diffuse_red", "diffuse_green", "diffuse_blue")]


def check_header(data: bytes, name: str) -> None:
    """Refuse a PLY header that is malformed or declares more records than
    the file could hold."""
    end = data.find(b"end_header")
    if end < 0:
        raise ModelError(name, "header", "no 'end_header' line")
    lines = data[:end].decode("ascii", errors="replace").splitlines()
    body_start = data.find(b"\n", end)
    body = len(data) - (body_start + 1 if body_start >= 0 else len(data))
    fmt = None
    elements: list[tuple[str, int, int, int]] = []   # name, count, min bytes per record, header line
    for lineno, line in enumerate(lines, 1):
        parts = line.split()
        if not parts or parts[0] in ("comment", "obj_info", "ply"):
            continue
        if parts[0] == "format":
            if len(parts) < 2 or parts[1] not in ("ascii", "binary_little_endian", "binary_big_endian"):
                raise ModelError(name, f"header line {lineno}", f"unknown PLY format {' '.join(parts[1:])!r}")
            fmt = parts[1]
        elif parts[0] == "element":
            if len(parts) != 3 or not parts[2].isdigit():
                raise ModelError(name, f"header line {lineno}", f"bad element line {line.strip()!r}")
            elements.append((parts[1], int(parts[2]), 0, lineno))
        elif parts[0] == "property":
            if not elements:
                raise ModelError(name, f"header line {lineno}", "property before any element")
            if len(parts) >= 5 and parts[1] == "list":
                size = _SIZES.get(parts[2])
                if size is None or parts[3] not in _SIZES:
                    raise ModelError(name, f"header line {lineno}", f"unknown list type in {line.strip()!r}")
            elif len(parts) == 3:
                size = _SIZES.get(parts[1])
                if size is None:
                    raise ModelError(name, f"header line {lineno}", f"unknown property type {parts[1]!r}")
            else:
                raise ModelError(name, f"header line {lineno}", f"bad property line {line.strip()!r}")
            e = elements[-1]
            elements[-1] = (e[0], e[1], e[2] + size, e[3])
        else:
            raise ModelError(name, f"header line {lineno}", f"unknown header keyword {parts[0]!r}")
    if fmt is None:
        raise ModelError(name, "header", "no 'format' line")
    if fmt == "ascii":
        available = data.count(b"\n", body_start) + 1 if body_start >= 0 else 0
        need = sum(count for _, count, _, _ in elements)
        unit = "lines"
    else:
        available = body
        need = sum(count * size for _, count, size, _ in elements)
        unit = "bytes"
    if need > available:
        element, count, _, lineno = max(elements, key=lambda e: e[1] * max(e[2], 1))
        raise ModelError(name, f"header line {lineno} (element {element})",
                         f"declares {count:,} records but the data after the header has only "
                         f"{available:,} {unit} (needs at least {need:,})")


def _fields(data) -> dict:
    """Element data as a dict of columns (trimesh gives ASCII data as a dict,
    binary data as a structured array)."""
    if isinstance(data, np.ndarray) and data.dtype.names:
        return {n: data[n] for n in data.dtype.names}
    return dict(data) if isinstance(data, dict) else {}


def _column(data: dict, names) -> np.ndarray | None:
    for group in names:
        if all(n in data for n in group):
            return np.concatenate([np.asarray(data[n], dtype=np.float64).reshape(-1, 1) for n in group], axis=1)
    return None


def read_ply(data: bytes, name: str) -> Mesh:
    check_header(data, name)
    from trimesh.exchange.ply import load_ply
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loaded = load_ply(io.BytesIO(data), prefer_color="vertex", fix_texture=False)
    except Exception as exc:   # trimesh raises ValueError, IndexError, KeyError, struct errors...
        raise ModelError(name, "body", f"PLY data cannot be read ({type(exc).__name__}: {exc})") from None
    raw = loaded.get("metadata", {}).get("_ply_raw", {})
    vertex = _fields(raw.get("vertex", {}).get("data", {}))
    if not all(k in vertex for k in "xyz"):
        raise ModelError(name, "element vertex", "no x, y, z properties")
    positions = _column(vertex, [("x", "y", "z")])
    check_finite(name, positions, "vertex", lambda r: f"vertex {r}")
    face = _fields(raw.get("face", {}).get("data", {}))
    key = next((k for k in ("vertex_indices", "vertex_index") if k in face), None)
    if key is None or len(face[key]) == 0:
        raise ModelError(name, "element face", "no faces (a point cloud is not a mesh)")
    lists = face[key]
    if isinstance(lists, np.ndarray) and lists.dtype.names and "f1" in lists.dtype.names:
        lists = lists["f1"]                          # binary: (count, indices) records
    if isinstance(lists, list) or lists.dtype == object:
        polys = [np.asarray(p, dtype=np.int64).reshape(-1) for p in lists]
        lengths = np.array([len(p) for p in polys], dtype=np.int64)
        flat = np.concatenate(polys) if polys else np.zeros(0, np.int64)
    else:
        lists = np.asarray(lists, dtype=np.int64).reshape(len(lists), -1)
        lengths = np.full(len(lists), lists.shape[1], dtype=np.int64)
        flat = lists.reshape(-1)
    short = np.flatnonzero(lengths < 3)
    if len(short):
        raise ModelError(name, f"face {int(short[0])}", f"face with {int(lengths[short[0]])} corners (needs at least 3)")
    corner_face = np.repeat(np.arange(len(lengths)), lengths)
    bad = np.flatnonzero((flat < 0) | (flat >= len(positions)))
    if len(bad):
        raise ModelError(name, f"face {int(corner_face[bad[0]])}",
                         f"vertex index {int(flat[bad[0]])} out of range ({len(positions)} vertices)")
    tri, _ = triangulate(lengths)
    faces = flat[tri]
    check_indices(name, faces, len(positions))

    normals = _column(vertex, [("nx", "ny", "nz")])
    if normals is not None:
        check_finite(name, normals, "normal", lambda r: f"vertex {r}")
    uvs = _column(vertex, _UV_NAMES)
    colors = _column(vertex, _COLOR_NAMES)
    if colors is not None:
        first = next(g for g in _COLOR_NAMES if g[0] in vertex)[0]
        if np.issubdtype(np.asarray(vertex[first]).dtype, np.integer) or colors.max(initial=0) > 1.0:
            colors = colors / 255.0
        colors = np.clip(colors, 0.0, 1.0)
    return Mesh(**corner_mesh_arrays(positions, faces, normals, uvs, colors), source_format="ply")
