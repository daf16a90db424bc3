"""PLY reader (ASCII, binary little and big endian).

The header is checked first, so counts that would need more data than the
file holds are refused before anything is allocated. The body is read with
numpy, vectorised when every list of an element has the same length (the
usual all-triangles or all-quads file) and record by record otherwise;
trimesh's PLY loader is not used because it regroups faces and cannot read
binary files mixing triangles and quads. Polygons are triangulated in file
order, a quad a,b,c,d as (a,b,d), (b,c,d).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .build import check_finite, corner_mesh_arrays, triangulate
from .corners import first_appearance
from .errors import ModelError
from .limits import check_long_number, check_triangles
from .mesh import Mesh

_TYPES = {"char": "i1", "uchar": "u1", "int8": "i1", "uint8": "u1", "short": "i2", "ushort": "u2",
          "int16": "i2", "uint16": "u2", "int": "i4", "uint": "u4", "int32": "i4", "uint32": "u4",
          "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}
_UV_NAMES = [("s", "t"), ("u", "v"), ("texture_u", "texture_v"), ("texture_s", "texture_t")]
_COLOR_NAMES = [("red", "green", "blue"), ("r", "g", "b"), ("diffuse_red", "diffuse_green", "diffuse_blue")]


@dataclass
class _Property:
    name: str
    type: str                      # numpy code of the value (of the items, for a list)
    count_type: str | None = None  # numpy code of a list's length; None for a scalar


@dataclass
class _Element:
    name: str
    count: int
    line: int
    properties: list[_Property] = field(default_factory=list)

    def min_bytes(self) -> int:
        return sum(np.dtype(p.count_type or p.type).itemsize for p in self.properties)


def parse_header(data: bytes, name: str) -> tuple[str, list[_Element], int]:
    """(format, elements, offset of the body); refuses a malformed header or
    one that declares more records than the file could hold."""
    if not data.startswith(b"ply"):
        raise ModelError(name, "header", "not a PLY file (no 'ply' magic)")
    end = data.find(b"end_header")
    if end < 0:
        raise ModelError(name, "header", "no 'end_header' line")
    newline = data.find(b"\n", end)
    body = newline + 1 if newline >= 0 else len(data)
    fmt = None
    elements: list[_Element] = []
    for lineno, line in enumerate(data[:end].decode("ascii", errors="replace").splitlines(), 1):
        parts = line.split()
        if not parts or parts[0] in ("comment", "obj_info", "ply"):
            continue
        where = f"header line {lineno}"
        if parts[0] == "format":
            if len(parts) < 2 or parts[1] not in ("ascii", "binary_little_endian", "binary_big_endian"):
                raise ModelError(name, where, f"unknown PLY format {' '.join(parts[1:])!r}")
            fmt = parts[1]
        elif parts[0] == "element":
            if len(parts) != 3 or not parts[2].isdigit():
                raise ModelError(name, where, f"bad element line {line.strip()!r}")
            elements.append(_Element(parts[1], int(parts[2]), lineno))
        elif parts[0] == "property":
            if not elements:
                raise ModelError(name, where, "property before any element")
            if len(parts) == 5 and parts[1] == "list":
                if parts[2] not in _TYPES or parts[3] not in _TYPES:
                    raise ModelError(name, where, f"unknown list type in {line.strip()!r}")
                elements[-1].properties.append(_Property(parts[4], _TYPES[parts[3]], _TYPES[parts[2]]))
            elif len(parts) == 3 and parts[1] in _TYPES:
                elements[-1].properties.append(_Property(parts[2], _TYPES[parts[1]]))
            else:
                raise ModelError(name, where, f"bad property line {line.strip()!r}")
        else:
            raise ModelError(name, where, f"unknown header keyword {parts[0]!r}")
    if fmt is None:
        raise ModelError(name, "header", "no 'format' line")
    for element in elements:
        if not element.properties and element.count:
            raise ModelError(name, f"header line {element.line} (element {element.name})", "element without properties")
    size = len(data) - body
    if fmt == "ascii":
        available, unit = data.count(b"\n", body) + 1, "lines"
        need = sum(e.count for e in elements)
    else:
        available, unit = size, "bytes"
        need = sum(e.count * e.min_bytes() for e in elements)
    if need > available:
        worst = max(elements, key=lambda e: e.count * max(e.min_bytes(), 1))
        raise ModelError(name, f"header line {worst.line} (element {worst.name})",
                         f"declares {worst.count:,} records but the data after the header has only "
                         f"{available:,} {unit} (needs at least {need:,})")
    return fmt, elements, body


# -- body ------------------------------------------------------------------------

def _read_binary(data: bytes, offset: int, elements: list[_Element], endian: str, name: str) -> dict:
    out = {}
    for el in elements:
        where = f"element {el.name}"
        if all(p.count_type is None for p in el.properties):
            dtype = np.dtype([(p.name, endian + p.type) for p in el.properties])
            if offset + el.count * dtype.itemsize > len(data):
                raise ModelError(name, f"{where} record {(len(data) - offset) // dtype.itemsize}", "file truncated")
            arr = np.frombuffer(data, dtype, el.count, offset)
            offset += el.count * dtype.itemsize
            out[el.name] = {p.name: arr[p.name] for p in el.properties}
            continue
        # lists: try "every record like the first", fall back to record by record
        fixed, pos, n = [], offset, 0
        for p in el.properties:
            if p.count_type is None:
                fixed.append((p.name, endian + p.type))
                pos += np.dtype(p.type).itemsize
            else:
                if pos + np.dtype(p.count_type).itemsize > len(data):
                    raise ModelError(name, f"{where} record 0", "file truncated")
                n = int(np.frombuffer(data, endian + p.count_type, 1, pos)[0]) if el.count else 0
                if n < 0 or pos + n * np.dtype(p.type).itemsize > len(data):
                    n = -1                             # cannot be: the record-by-record path says where
                    break
                fixed += [(p.name + "#n", endian + p.count_type), (p.name, endian + p.type, (n,))]
                pos += np.dtype(p.count_type).itemsize + n * np.dtype(p.type).itemsize
        dtype = np.dtype(fixed) if n >= 0 else None
        if dtype is not None and el.count and offset + el.count * dtype.itemsize <= len(data):
            arr = np.frombuffer(data, dtype, el.count, offset)
            lengths = {p.name: dtype[p.name].shape[0] for p in el.properties if p.count_type}
            if all((arr[n + "#n"] == lengths[n]).all() for n in lengths):
                out[el.name] = {p.name: arr[p.name] for p in el.properties}
                offset += el.count * dtype.itemsize
                continue
        columns = {p.name: [] for p in el.properties}
        for record in range(el.count):
            for p in el.properties:
                try:
                    if p.count_type is None:
                        value = np.frombuffer(data, endian + p.type, 1, offset)[0]
                        offset += np.dtype(p.type).itemsize
                    else:
                        n = int(np.frombuffer(data, endian + p.count_type, 1, offset)[0])
                        offset += np.dtype(p.count_type).itemsize
                        if n < 0 or offset + n * np.dtype(p.type).itemsize > len(data):
                            raise ModelError(name, f"{where} record {record}",
                                             f"list of {n:,} items runs past the end of the file")
                        value = np.frombuffer(data, endian + p.type, n, offset)
                        offset += n * np.dtype(p.type).itemsize
                except ModelError:
                    raise
                except ValueError:
                    raise ModelError(name, f"{where} record {record}", "file truncated") from None
                columns[p.name].append(value)
        out[el.name] = {k: (np.asarray(v) if not any(pp.count_type for pp in el.properties if pp.name == k)
                            else v) for k, v in columns.items()}
    return out


def _read_ascii(data: bytes, offset: int, elements: list[_Element], name: str) -> dict:
    check_long_number(data[offset:], name, "body")
    tokens = data[offset:].split()
    pos = 0
    out = {}
    for el in elements:
        where = f"element {el.name}"
        scalars = [p for p in el.properties if p.count_type is None]
        if len(scalars) == len(el.properties):
            width = len(scalars)
            block = tokens[pos:pos + el.count * width]
            if len(block) < el.count * width:
                raise ModelError(name, f"{where} record {len(block) // max(width, 1)}", "file truncated")
            values = _to_float(block, name, where, width).reshape(el.count, width)
            out[el.name] = {p.name: values[:, i] for i, p in enumerate(el.properties)}
            pos += el.count * width
            continue
        # list elements: vectorised when all records have the first one's lengths
        layout, probe = [], pos
        try:
            for p in el.properties:
                if p.count_type is None:
                    layout.append((p, None))
                    probe += 1
                else:
                    n = int(float(tokens[probe]))
                    if not 0 <= n <= len(tokens):
                        raise ValueError
                    layout.append((p, n))
                    probe += 1 + n
        except (IndexError, ValueError, OverflowError):
            raise ModelError(name, f"{where} record 0", "bad or missing list length") from None
        stride = probe - pos
        block = tokens[pos:pos + el.count * stride]
        if el.count and len(block) == el.count * stride:
            arr = _to_float(block, name, where, stride, strict=False)
            if arr is not None:
                arr = arr.reshape(el.count, stride)
                columns, col, ok = {}, 0, True
                for p, n in layout:
                    if n is None:
                        columns[p.name] = arr[:, col]
                        col += 1
                    else:
                        ok &= bool((arr[:, col] == n).all())
                        columns[p.name] = arr[:, col + 1:col + 1 + n]
                        col += 1 + n
                if ok:
                    out[el.name] = columns
                    pos += el.count * stride
                    continue
        columns = {p.name: [] for p in el.properties}
        for record in range(el.count):
            try:
                for p in el.properties:
                    if p.count_type is None:
                        columns[p.name].append(float(tokens[pos]))
                        pos += 1
                    else:
                        n = int(float(tokens[pos]))
                        if not 0 <= n <= len(tokens):
                            raise ValueError
                        columns[p.name].append(np.array([float(t) for t in tokens[pos + 1:pos + 1 + n]]))
                        if len(columns[p.name][-1]) != n:
                            raise IndexError
                        pos += 1 + n
            except IndexError:
                raise ModelError(name, f"{where} record {record}", "file truncated") from None
            except (ValueError, OverflowError):
                raise ModelError(name, f"{where} record {record}", "bad number") from None
        out[el.name] = {p.name: (np.asarray(v) if p.count_type is None else v)
                        for p, v in ((p, columns[p.name]) for p in el.properties)}
    return out


def _to_float(block, name, where, width, strict=True):
    try:
        return np.array(block, dtype=object).astype(np.float64)
    except ValueError:
        if not strict:
            return None
        for i, token in enumerate(block):
            try:
                float(token)
            except ValueError:
                raise ModelError(name, f"{where} record {i // width}",
                                 f"bad number {token.decode(errors='replace')!r}") from None
        raise


# -- mesh --------------------------------------------------------------------------

def _column(data: dict, names) -> np.ndarray | None:
    for group in names:
        if all(n in data for n in group):
            return np.stack([np.asarray(data[n], dtype=np.float64).reshape(-1) for n in group], axis=1)
    return None


def read_ply(data: bytes, name: str) -> Mesh:
    fmt, elements, body = parse_header(data, name)
    for element in elements:                     # every face is at least one triangle
        if element.name == "face":
            check_triangles(element.count, name, f"header line {element.line} (element face)",
                            f"{element.count:,} faces")
    if fmt == "ascii":
        raw = _read_ascii(data, body, elements, name)
    else:
        raw = _read_binary(data, body, elements, "<" if fmt == "binary_little_endian" else ">", name)
    vertex = raw.get("vertex", {})
    positions = _column(vertex, [("x", "y", "z")])
    if positions is None:
        raise ModelError(name, "element vertex", "no x, y, z properties")
    check_finite(name, positions, "vertex", lambda r: f"vertex {r}")
    face = raw.get("face", {})
    key = next((k for k in ("vertex_indices", "vertex_index") if k in face), None)
    if key is None or len(face[key]) == 0:
        raise ModelError(name, "element face", "no faces (a point cloud is not a mesh)")
    lists = face[key]
    if isinstance(lists, list):
        lengths = np.array([len(p) for p in lists], dtype=np.int64)
        flat = np.concatenate([np.asarray(p).reshape(-1) for p in lists])
    else:
        lists = np.asarray(lists).reshape(len(lists), -1)
        lengths = np.full(len(lists), lists.shape[1], dtype=np.int64)
        flat = lists.reshape(-1)
    short = np.flatnonzero(lengths < 3)
    if len(short):
        raise ModelError(name, f"face {int(short[0])}", f"face with {int(lengths[short[0]])} corners (needs at least 3)")
    check_triangles(int(lengths.sum()) - 2 * len(lengths), name, "element face", f"{len(lengths):,} faces")
    corner_face = np.repeat(np.arange(len(lengths)), lengths)
    bad = np.flatnonzero((flat < 0) | (flat >= len(positions)) | (flat != np.floor(flat)))
    if len(bad):
        raise ModelError(name, f"face {int(corner_face[bad[0]])}",
                         f"vertex index {flat[bad[0]]:g} out of range ({len(positions)} vertices)")
    flat = flat.astype(np.int64)
    tri, tri_face = triangulate(lengths)
    faces = flat[tri]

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
    corner_uv = face.get("texcoord")
    if corner_uv is not None and uvs is None:
        return _with_corner_uvs(name, positions, faces, tri, normals, colors, corner_uv, lengths)
    return Mesh(**corner_mesh_arrays(positions, faces, normals, uvs, colors, defer_normals=True), source_format="ply")


def _with_corner_uvs(name, positions, faces, tri, normals, colors, corner_uv, lengths) -> Mesh:
    """Faces with a ``texcoord`` list (u, v per corner, as MeshLab writes):
    vertices are split where corners differ in uv."""
    if isinstance(corner_uv, list):
        uv_lengths = np.array([len(c) for c in corner_uv])
        flat_uv = np.concatenate([np.asarray(c, dtype=np.float64).reshape(-1) for c in corner_uv])
    else:
        corner_uv = np.asarray(corner_uv, dtype=np.float64).reshape(len(corner_uv), -1)
        uv_lengths = np.full(len(corner_uv), corner_uv.shape[1])
        flat_uv = corner_uv.reshape(-1)
    wrong = np.flatnonzero(uv_lengths != 2 * lengths)
    if len(wrong):
        raise ModelError(name, f"face {int(wrong[0])}", f"texcoord has {int(uv_lengths[wrong[0]])} values for "
                                                         f"{int(lengths[wrong[0]])} corners")
    uv = flat_uv.reshape(-1, 2)[tri].reshape(-1, 2)               # per triangle corner
    check_finite(name, uv, "texture", lambda r: f"face corner {r}")
    corner = faces.reshape(-1)
    vertex, src = first_appearance(np.concatenate([corner[:, None].astype(np.float64), uv], axis=1))
    # without normals in the file, load() gives it the normals asked for (as corner_mesh_arrays(defer_normals))
    return Mesh(positions=positions[corner[src]], indices=vertex.reshape(-1, 3),
                normals=normals[corner[src]] if normals is not None else None, normals_from_file=normals is not None,
                uv_layers=[uv[src]],
                colors=colors[corner[src]] if colors is not None else None, source_format="ply")
