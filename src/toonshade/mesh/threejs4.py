"""three.js JSON format 4: ``BufferGeometry`` JSON and ``Object`` JSON (scenes).

``BufferGeometry``: ``data.attributes.{position, normal, uv, uv2, color}``
(typed arrays with ``itemSize``), ``data.index`` and ``data.groups``
(``drawcalls`` / ``offsets`` in older files). Group ``materialIndex`` gives
the triangles' material ids (r73's loader drops it; the file means it).
Without a ``normal`` attribute the triangles get flat normals, as format 3.

``Object``: ``geometries`` (BufferGeometry, or Geometry = a format-3 model
under ``data``), ``materials`` (MultiMaterial's sub-materials become
separate materials) and an ``object`` tree. Every visible ``Mesh`` node is
flattened into one Mesh: positions by its world matrix (column-major 4x4
``matrix``, or ``position``/``rotation``/``scale``), normals by the normal
matrix, winding reversed where the matrix mirrors (r73 then draws the back
faces as front faces).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .errors import ModelError
from .limits import check_triangles
from .jsonparse import FLOAT32_MAX, check_float32, finite_number, int_array, kind, number_array, short
from .mesh import Material, Mesh
from .threejs3 import _flat_normals, hex_to_rgb, is_format3, read_format3

TYPED_ARRAYS: dict[str, np.dtype] = {
    "Float32Array": np.dtype(np.float32),
    "Float64Array": np.dtype(np.float64),
    "Int8Array": np.dtype(np.int8),
    "Uint8Array": np.dtype(np.uint8),
    "Uint8ClampedArray": np.dtype(np.uint8),
    "Int16Array": np.dtype(np.int16),
    "Uint16Array": np.dtype(np.uint16),
    "Int32Array": np.dtype(np.int32),
    "Uint32Array": np.dtype(np.uint32),
}

#: Flattening refuses output bigger than this (bytes), before allocating it.
MAX_OUTPUT_BYTES = 2 * 2 ** 30       # intermediates (float64, copies) take a few times this


def _typed(entry: Any, name: str, place: str, default: str = "Float32Array") -> np.ndarray:
    """A ``{"type": "Float32Array", "array": [...]}`` entry as a 1-D array of that type."""
    if not isinstance(entry, dict):
        raise ModelError(name, place, f"expected an object with 'array', got {kind(entry)}")
    if "array" not in entry:
        raise ModelError(name, place, "missing key 'array'")
    tname = entry.get("type", default)
    if not isinstance(tname, str) or tname not in TYPED_ARRAYS:
        raise ModelError(name, f"{place}.type", f"unknown typed array {short(tname)} "
                                                f"(known: {', '.join(TYPED_ARRAYS)})")
    dtype = TYPED_ARRAYS[tname]
    if dtype.kind == "f":
        values = number_array(entry["array"], name, f"{place}.array")
        check_float32(values, name, f"{place}.array", f" ({tname})")
        return values.astype(dtype)
    values = int_array(entry["array"], name, f"{place}.array")
    info = np.iinfo(dtype)
    bad = (values < info.min) | (values > info.max)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ModelError(name, f"{place}.array[{i}]", f"{values[i]} does not fit {tname}")
    return values.astype(dtype)


def _items(entry: Any, name: str, place: str, sizes: tuple[int, ...]) -> np.ndarray:
    arr = _typed(entry, name, place)
    size = entry.get("itemSize")
    if isinstance(size, bool) or not isinstance(size, int) or size not in sizes:
        raise ModelError(name, f"{place}.itemSize", f"expected {' or '.join(map(str, sizes))}, got {short(size)}")
    if len(arr) % size:
        raise ModelError(name, f"{place}.array", f"{len(arr)} values is not a multiple of itemSize {size}")
    return arr.reshape(-1, size)


def read_buffer_geometry(js: dict, name: str, place: str = "") -> Mesh:
    """A BufferGeometry document (or Object JSON geometry entry) as a Mesh."""
    dplace = f"{place}.data" if place else "data"
    data = js.get("data")
    if not isinstance(data, dict):
        raise ModelError(name, dplace, f"expected an object, got {kind(data)}")
    attributes = data.get("attributes")
    aplace = f"{dplace}.attributes"
    if not isinstance(attributes, dict):
        raise ModelError(name, aplace, f"expected an object, got {kind(attributes)}")
    if "position" not in attributes:
        raise ModelError(name, aplace, "missing attribute 'position'")
    positions = _items(attributes["position"], name, f"{aplace}.position", (3,)).astype(np.float64)
    n = len(positions)

    def per_vertex(key: str, sizes: tuple[int, ...]) -> np.ndarray | None:
        if key not in attributes:
            return None
        arr = _items(attributes[key], name, f"{aplace}.{key}", sizes)
        if len(arr) != n:
            raise ModelError(name, f"{aplace}.{key}", f"{len(arr)} items for {n} positions")
        return arr

    normals = per_vertex("normal", (3,))
    uv_layers = [a for a in (per_vertex("uv", (2,)), per_vertex("uv2", (2,))) if a is not None]
    colors = per_vertex("color", (3, 4))
    if colors is not None:
        colors = colors[:, :3]
    extras: dict[str, Any] = {}
    for key, entry in attributes.items():
        if key not in ("position", "normal", "uv", "uv2", "color"):
            sizes = (entry.get("itemSize"),) if isinstance(entry, dict) and isinstance(entry.get("itemSize"), int) \
                and entry.get("itemSize") > 0 else (1,)
            extras[key] = per_vertex(key, sizes)

    if "index" in data and data["index"] is not None:
        index = _typed(data["index"], name, f"{dplace}.index", "Uint32Array").astype(np.int64)
        if len(index) % 3:
            raise ModelError(name, f"{dplace}.index", f"{len(index)} indices is not a multiple of 3")
        bad = (index < 0) | (index >= n)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ModelError(name, f"{dplace}.index.array[{i}]",
                             f"vertex index {index[i]} out of range ({n} vertices)")
        count_units = len(index)
    else:
        if n % 3:
            raise ModelError(name, f"{aplace}.position", f"{n} positions without an index is not a "
                                                        "multiple of 3 (triangles)")
        index = np.arange(n, dtype=np.int64)
        count_units = n
    triangles = index.reshape(-1, 3)
    if len(triangles) == 0:
        raise ModelError(name, dplace, "empty model: no triangles")

    material = np.zeros(len(triangles), dtype=np.int64)
    gkey = next((k for k in ("groups", "drawcalls", "offsets") if data.get(k) is not None), None)
    if gkey is not None:
        groups = data[gkey]
        gplace = f"{dplace}.{gkey}"
        if not isinstance(groups, list):
            raise ModelError(name, gplace, f"expected a list, got {kind(groups)}")
        for i, g in enumerate(groups):
            if not isinstance(g, dict):
                raise ModelError(name, f"{gplace}[{i}]", f"expected an object, got {kind(g)}")
            vals = {}
            for key in ("start", "count", "materialIndex"):
                v = g.get(key, 0)
                number = finite_number(v)
                if number is None or number != int(number) or not 0 <= number < 2 ** 31:
                    raise ModelError(name, f"{gplace}[{i}].{key}",
                                     f"expected an integer in 0 .. 2**31-1, got {short(v)}")
                vals[key] = int(v)
            if vals["start"] + vals["count"] > count_units:
                raise ModelError(name, f"{gplace}[{i}]", f"start {vals['start']} + count {vals['count']} "
                                                         f"is past the {count_units} indices")
            material[vals["start"] // 3:(vals["start"] + vals["count"]) // 3] = vals["materialIndex"]

    if normals is None:      # flat normals: every triangle gets its own corners
        corner = triangles.reshape(-1)
        flat = np.repeat(_flat_normals(positions, triangles), 3, axis=0)
        mesh = Mesh(positions=positions[corner], indices=np.arange(len(corner)).reshape(-1, 3),
                    normals=flat, uv_layers=[u[corner] for u in uv_layers],
                    colors=None if colors is None else colors[corner], material_ids=material,
                    extras={k: v[corner] for k, v in extras.items()} | {"source_vertex": corner},
                    normals_from_file=False)
    else:
        mesh = Mesh(positions=positions, indices=triangles, normals=normals, uv_layers=uv_layers,
                    colors=colors, material_ids=material, extras=extras)
    mesh.name = js["name"] if isinstance(js.get("name"), str) else ""
    mesh.source_format = "threejs4-buffergeometry"
    return mesh


# -- Object JSON ---------------------------------------------------------------

def _euler_matrix(x: float, y: float, z: float, order: str) -> np.ndarray:
    cx, sx, cy, sy, cz, sz = np.cos(x), np.sin(x), np.cos(y), np.sin(y), np.cos(z), np.sin(z)
    axes = {
        "X": np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]]),
        "Y": np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]]),
        "Z": np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]),
    }
    r = np.eye(3)
    for axis in order:            # three.js: 'XYZ' is Rx * Ry * Rz
        r = r @ axes[axis]
    return r


def _local_matrix(node: dict, name: str, place: str) -> np.ndarray:
    if node.get("matrix") is not None:
        m = number_array(node["matrix"], name, f"{place}.matrix")
        if len(m) != 16:
            raise ModelError(name, f"{place}.matrix", f"expected 16 numbers, got {len(m)}")
        return m.reshape(4, 4).T                        # column-major
    out = np.eye(4)
    pos = number_array(node.get("position", [0, 0, 0]), name, f"{place}.position")
    scale = number_array(node.get("scale", [1, 1, 1]), name, f"{place}.scale")
    rot = node.get("rotation", [0, 0, 0])
    if not isinstance(rot, list) or len(rot) not in (3, 4):
        raise ModelError(name, f"{place}.rotation", "expected [x, y, z] or [x, y, z, order]")
    order = rot[3] if len(rot) == 4 else "XYZ"
    if order not in ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"):
        raise ModelError(name, f"{place}.rotation[3]", f"unknown Euler order {short(order)}")
    angles = number_array(rot[:3], name, f"{place}.rotation")
    if len(pos) != 3 or len(scale) != 3:
        raise ModelError(name, place, "position and scale need 3 numbers each")
    out[:3, :3] = _euler_matrix(*angles, order) * scale[None, :]
    out[:3, 3] = pos
    return out


def _object_material(entry: dict, name: str, place: str, js: dict, folder: Path | None) -> Material:
    color = (1.0, 1.0, 1.0)
    if entry.get("color") is not None:
        c = entry["color"]
        if finite_number(c) is None:
            raise ModelError(name, f"{place}.color", f"expected a 0xRRGGBB number, got {short(c)}")
        color = tuple(float(x) for x in hex_to_rgb(np.array([c], dtype=np.float64))[0])
    mname = entry.get("name", "")
    from .threejs_maps import object_map
    return Material(name=mname if isinstance(mname, str) else str(mname), color=color,
                    texture=object_map(js, entry, name, place, folder),
                    extras={k: v for k, v in entry.items() if k not in ("name", "materials")})


def _by_uuid(js: dict, key: str, name: str) -> dict[str, tuple[dict, str]]:
    """The entries of the list ``js[key]`` by uuid, each with its place in the file."""
    entries = js.get(key, [])
    if not isinstance(entries, list):
        raise ModelError(name, key, f"expected a list, got {kind(entries)}")
    out: dict[str, tuple[dict, str]] = {}
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict) or not isinstance(entry.get("uuid"), str):
            raise ModelError(name, f"{key}[{i}]", "expected an object with a 'uuid'")
        out[entry["uuid"]] = (entry, f"{key}[{i}]")
    return out


def read_object(js: dict, name: str, folder: Path | None = None) -> Mesh:
    """Object JSON: flatten every visible Mesh node of ``object`` into one Mesh."""
    geometries = _by_uuid(js, "geometries", name)
    materials = _by_uuid(js, "materials", name)

    parsed: dict[str, Mesh] = {}

    def geometry(uuid: Any, place: str) -> Mesh:
        if not isinstance(uuid, str) or uuid not in geometries:
            raise ModelError(name, f"{place}.geometry", f"geometry {short(uuid)} is not in 'geometries'")
        if uuid not in parsed:
            g, gplace = geometries[uuid]
            gtype = g.get("type")
            if gtype == "BufferGeometry":
                parsed[uuid] = read_buffer_geometry(g, name, gplace)
            elif gtype == "Geometry" or (gtype is None and is_format3(g.get("data"))):
                if not isinstance(g.get("data"), dict):
                    raise ModelError(name, f"{gplace}.data", "expected a format-3 model object")
                parsed[uuid] = read_format3(g["data"], name, f"{gplace}.data", folder)
            else:
                raise ModelError(name, f"{gplace}.type", f"geometry type {short(gtype)} is not supported "
                                                         "(BufferGeometry and Geometry are)")
        return parsed[uuid]

    out_materials: list[Material] = []
    material_index: dict[tuple[str | None, int], int] = {}

    def material_ids(uuid: Any, ids: np.ndarray, place: str) -> np.ndarray:
        if uuid is None:
            key = (None, 0)
            if key not in material_index:
                material_index[key] = len(out_materials)
                out_materials.append(Material(name="default"))
            return np.full(len(ids), material_index[key], dtype=np.int64)
        if not isinstance(uuid, str) or uuid not in materials:
            raise ModelError(name, f"{place}.material", f"material {short(uuid)} is not in 'materials'")
        entry, mplace = materials[uuid]
        subs = entry.get("materials")
        if subs is None:
            if (uuid, 0) not in material_index:
                material_index[(uuid, 0)] = len(out_materials)
                out_materials.append(_object_material(entry, name, mplace, js, folder))
            return np.full(len(ids), material_index[(uuid, 0)], dtype=np.int64)
        if not isinstance(subs, list) or not all(isinstance(s, dict) for s in subs) or not subs:
            raise ModelError(name, f"{mplace}.materials", "expected a non-empty list of materials")
        if ids.max() >= len(subs):
            raise ModelError(name, f"{place}.material", f"material index {int(ids.max())} out of range "
                                                        f"({len(subs)} materials in {mplace})")
        table = np.empty(len(subs), dtype=np.int64)
        for k, sub in enumerate(subs):
            if (uuid, k) not in material_index:
                material_index[(uuid, k)] = len(out_materials)
                out_materials.append(_object_material(sub, name, f"{mplace}.materials[{k}]", js, folder))
            table[k] = material_index[(uuid, k)]
        return table[ids]

    root = js["object"]
    instances: list[tuple[Mesh, np.ndarray, Any, str]] = []
    total = 0                                            # triangles of the flattened model so far
    stack: list[tuple[Any, np.ndarray, str]] = [(root, np.eye(4), "object")]
    while stack:
        node, parent, place = stack.pop()
        if not isinstance(node, dict):
            raise ModelError(name, place, f"expected an object node, got {kind(node)}")
        if node.get("visible") is False:
            continue                                     # r73 draws nothing below it
        world = parent @ _local_matrix(node, name, place)
        if not np.isfinite(world).all():
            raise ModelError(name, place, "transform is not finite")
        if node.get("type") == "Mesh":
            instances.append((geometry(node.get("geometry"), place), world, node.get("material"), place))
            total += instances[-1][0].triangle_count     # refused before anything is flattened
            check_triangles(total, name, place, f"flattening {len(instances):,} mesh instances")
        children = node.get("children", [])
        if not isinstance(children, list):
            raise ModelError(name, f"{place}.children", f"expected a list, got {kind(children)}")
        for i in range(len(children) - 1, -1, -1):       # depth first, in file order
            stack.append((children[i], world, f"{place}.children[{i}]"))
    if not instances:
        raise ModelError(name, "object", "empty model: no visible Mesh in the object tree")

    n_layers = max(len(m.uv_layers) for m, *_ in instances)
    has_colors = any(m.colors is not None for m, *_ in instances)
    need = sum(m.vertex_count * (24 + 8 * n_layers + 12 * has_colors) + m.triangle_count * 16
               for m, *_ in instances)
    if need > MAX_OUTPUT_BYTES:
        raise ModelError(name, "object", f"flattening {len(instances)} mesh instances would need "
                                         f"{need / 2 ** 30:.1f} GiB (limit {MAX_OUTPUT_BYTES / 2 ** 30:.0f} GiB)")

    parts: dict[str, list] = {"p": [], "n": [], "i": [], "c": [], "m": [], "uv": []}
    info = []
    offset = tri = 0
    for mesh, world, material, place in instances:
        linear, shift = world[:3, :3], world[:3, 3]
        p = mesh.positions.astype(np.float64) @ linear.T + shift
        det = np.linalg.det(linear)
        normal_matrix = np.linalg.inv(linear).T if abs(det) > 0 else np.eye(3)
        nrm = mesh.normals.astype(np.float64) @ normal_matrix.T
        length = np.linalg.norm(nrm, axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            nrm = np.where(length > 0, nrm / length, 0.0)
        idx = mesh.indices.astype(np.int64)
        if det < 0:
            idx = idx[:, [0, 2, 1]]
        if not (np.abs(p) <= FLOAT32_MAX).all() or not np.isfinite(nrm).all():
            raise ModelError(name, place, "the transformed mesh does not fit 32-bit floats")
        parts["p"].append(p)
        parts["n"].append(nrm)
        parts["i"].append(idx + offset)
        parts["c"].append(mesh.colors if mesh.colors is not None else np.ones((mesh.vertex_count, 3)))
        parts["m"].append(material_ids(material, mesh.material_ids.astype(np.int64), place))
        parts["uv"].append([mesh.uv_layers[k] if k < len(mesh.uv_layers) else np.zeros((mesh.vertex_count, 2))
                            for k in range(n_layers)])
        info.append({"place": place, "first_triangle": tri, "triangles": mesh.triangle_count})
        offset += mesh.vertex_count
        tri += mesh.triangle_count

    extras: dict[str, Any] = {"instances": info}
    if js.get("animations") is not None:
        extras["animations"] = js["animations"]
    root_name = root.get("name") if isinstance(root, dict) else None
    return Mesh(
        positions=np.concatenate(parts["p"]),
        indices=np.concatenate(parts["i"]),
        normals=np.concatenate(parts["n"]),
        uv_layers=[np.concatenate([uv[k] for uv in parts["uv"]]) for k in range(n_layers)],
        colors=np.concatenate(parts["c"]) if has_colors else None,
        material_ids=np.concatenate(parts["m"]),
        materials=out_materials,
        normals_from_file=any(m.normals_from_file for m, *_ in instances),
        name=root_name if isinstance(root_name, str) else "",
        source_format="threejs4-object",
        extras=extras,
    )
