"""three.js JSON model format 3, read exactly as three.js r73's JSONLoader reads it.

What r73 renders, per triangle corner (``THREE.DirectGeometry.fromGeometry``):

* position: ``vertices / scale``;
* normal: the face-vertex normal (bit 5), else the flat face normal that
  ``geometry.computeFaceNormals()`` computes (a file face normal, bit 4, is
  read and then overwritten by that computation);
* colour: the face-vertex colour (bit 7), else the face colour (bit 6), else
  white; ``colors`` holds 0xRRGGBB integers;
* UVs: face-vertex UVs (bit 3) read one index per corner for each of the
  first n entries of ``uvs``, n = the number of non-empty layers (as r73:
  an empty layer before a full one is read, and its indices are out of
  range); faces without bit 3 get (0, 0) once any face has UVs;
* material: the face material index (bit 1), else 0.

A quad a,b,c,d becomes (a,b,d) then (b,c,d) with fields from corners 0,1,3
and 1,2,3. Corners are welded into vertices by integer keys. Where r73 would
read past an array (an index out of range, a truncated stream) or produce
NaN, a ModelError names the place instead.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from . import facestream as fs
from .corners import combine_keys, weld
from .errors import ModelError
from .jsonparse import check_float32, finite_number, int_array, kind, number_array, short
from .mesh import Material, Mesh


def hex_to_rgb(values: np.ndarray) -> np.ndarray:
    """0xRRGGBB numbers -> (N, 3) float64 in 0..1, as ``THREE.Color.setHex``."""
    # ToInt32 keeps the integer modulo 2**32; the low 24 bits are the integer
    # modulo 2**24, which fmod computes exactly for any double
    h = np.fmod(np.floor(values), 2.0 ** 24)
    h = np.where(h < 0, h + 2.0 ** 24, h).astype(np.int64)
    return np.stack([(h >> 16) & 255, (h >> 8) & 255, h & 255], axis=1) / 255.0


def is_format3(js: Any) -> bool:
    return isinstance(js, dict) and "faces" in js and "vertices" in js


def read_format3(js: dict, name: str, place: str = "", folder: Path | None = None) -> Mesh:
    """Read a format-3 model (a dict with ``vertices`` and ``faces``); material
    textures (``mapDiffuse``) are looked for in ``folder``."""

    def at(key: str) -> str:
        return f"{place}.{key}" if place else key

    if not isinstance(js, dict):
        raise ModelError(name, place or None, f"expected a three.js model object, got {kind(js)}")
    for key in ("vertices", "faces"):
        if key not in js:
            raise ModelError(name, place or None, f"missing key {short(key)}")

    # -- scale and positions ------------------------------------------------
    scale = js.get("scale", 1.0)
    if scale is None:
        scale = 1.0
    if not finite_number(scale):
        raise ModelError(name, at("scale"), f"expected a finite non-zero number, got {short(scale)}")
    factor = 1.0 / float(scale)

    flat = number_array(js["vertices"], name, at("vertices"))
    if len(flat) % 3:
        raise ModelError(name, at("vertices"), f"{len(flat)} numbers is not a multiple of 3")
    with np.errstate(over="ignore", invalid="ignore"):
        positions = flat.reshape(-1, 3) * factor
    if not np.isfinite(positions).all():
        i = int(np.flatnonzero(~np.isfinite(positions).reshape(-1))[0])
        raise ModelError(name, f"{at('vertices')}[{i}]", f"coordinate / scale {short(scale)} is not finite")
    check_float32(positions, name, at("vertices"), f" (coordinate / scale {short(scale)})")
    n_vertices = len(positions)

    normals = _triples(js.get("normals"), name, at("normals"))
    color_values = number_array(js.get("colors") or [], name, at("colors"))
    colors_rgb = hex_to_rgb(color_values) if len(color_values) else np.zeros((0, 3))
    uv_layers = _uv_layers(js.get("uvs"), name, at("uvs"))

    faces = int_array(js["faces"], name, at("faces"))
    if len(faces) == 0:
        raise ModelError(name, at("faces"), "empty model: no faces")

    n_materials = len(js["materials"]) if isinstance(js.get("materials"), list) else 0
    limits = fs.Limits(vertices=n_vertices, normals=len(normals), colors=len(colors_rgb),
                       materials=n_materials, uvs=tuple(len(layer) for layer in uv_layers))
    corners = fs.decode_faces(faces, limits, name, at("faces"), at("uvs"))
    vertex, rep, attributes = _weld(corners, positions, normals, uv_layers, colors_rgb)
    source_vertex = corners.vertex.reshape(-1)[rep]
    mesh = Mesh(
        positions=attributes["positions"],
        indices=vertex.reshape(-1, 3),
        normals=attributes["normals"],
        uv_layers=attributes["uv_layers"],
        colors=attributes["colors"],
        material_ids=corners.material,
        materials=read_materials(js.get("materials"), name, at("materials"), folder),
        name=js["name"] if isinstance(js.get("name"), str) else "",
        source_format="threejs3",
        normals_from_file=not bool((corners.normal[:, 0] < 0).all()),
        extras=_extras(js, name, place, factor, n_vertices, source_vertex),
    )
    return mesh


def _weld(corners: fs.Corners, positions: np.ndarray, normals: np.ndarray,
          uv_layers: list[np.ndarray], colors_rgb: np.ndarray):
    """Weld corners with equal (vertex, normal, UVs, colour) indices into one
    vertex; returns (vertex of each corner, a corner per vertex, attributes)."""
    n_tri = len(corners.vertex)
    # flat normals (computeFaceNormals) where the file gives none; each such
    # triangle's normal is its own key
    flat_rows = np.flatnonzero(corners.normal[:, 0] < 0)
    flat_normals = _flat_normals(positions, corners.vertex[flat_rows])
    flat_of_tri = np.full(n_tri, -1, dtype=np.int64)
    flat_of_tri[flat_rows] = np.arange(len(flat_rows))
    normal_key = corners.normal.copy()
    normal_key[flat_rows] = (len(normals) + np.arange(len(flat_rows)))[:, None]
    columns = [(normal_key.reshape(-1), len(normals) + len(flat_rows))]
    if corners.any_uv:
        columns += [(c.reshape(-1) + 1, len(layer) + 1) for c, layer in zip(corners.uv, uv_layers)]
    if corners.any_color:
        columns.append((corners.color.reshape(-1) + 1, len(colors_rgb) + 1))
    vertex, rep = weld(corners.vertex.reshape(-1), len(positions), combine_keys(columns))

    def gather(index: np.ndarray, table: np.ndarray, absent) -> np.ndarray:
        """Values of the representative corners; ``absent`` (a constant, or a
        function of those corners) where the index is -1."""
        idx = index.reshape(-1)[rep]
        out = np.empty((len(rep), table.shape[1]))
        ok = idx >= 0
        out[ok] = table[idx[ok]]
        out[~ok] = absent(rep[~ok]) if callable(absent) else absent
        return out

    attributes = {
        "positions": positions[corners.vertex.reshape(-1)[rep]],
        "normals": gather(corners.normal, normals, lambda corner: flat_normals[flat_of_tri[corner // 3]]),
        "uv_layers": [gather(c, layer, np.zeros(2)) for c, layer in zip(corners.uv, uv_layers)]
        if corners.any_uv else [],
        "colors": gather(corners.color, colors_rgb, np.ones(3)) if corners.any_color else None,
    }
    return vertex, rep, attributes


def _triples(value: Any, name: str, place: str) -> np.ndarray:
    flat = number_array(value if value is not None else [], name, place)
    check_float32(flat, name, place)
    if len(flat) % 3:
        raise ModelError(name, place, f"{len(flat)} numbers is not a multiple of 3")
    return flat.reshape(-1, 3)


def _uv_layers(value: Any, name: str, place: str) -> list[np.ndarray]:
    """The UV layers r73 reads: json.uvs[0 .. n-1], n = number of non-empty layers."""
    if value is None:
        return []
    if not isinstance(value, list):
        raise ModelError(name, place, f"expected a list of UV layers, got {kind(value)}")
    layers = []
    for i, layer in enumerate(value):
        if not isinstance(layer, list):
            raise ModelError(name, f"{place}[{i}]", f"expected a list of numbers, got {kind(layer)}")
    n_used = sum(1 for layer in value if len(layer))
    for i in range(n_used):
        flat = number_array(value[i], name, f"{place}[{i}]")
        check_float32(flat, name, f"{place}[{i}]")
        if len(flat) % 2:
            raise ModelError(name, f"{place}[{i}]", f"{len(flat)} numbers is not a multiple of 2")
        layers.append(flat.reshape(-1, 2))
    return layers


def _flat_normals(positions: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """``Geometry.computeFaceNormals``: normalize((C - B) x (A - B)); 0 when degenerate."""
    if len(tri) == 0:
        return np.zeros((0, 3))
    a, b, c = positions[tri[:, 0]], positions[tri[:, 1]], positions[tri[:, 2]]
    n = np.cross(c - b, a - b)
    length = np.sqrt((n * n).sum(axis=1))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv = 1.0 / length
        out = n * inv[:, None]
    out[~np.isfinite(inv)] = 0.0
    return out


def read_materials(value: Any, name: str, place: str, folder: Path | None = None) -> list[Material]:
    """Format-3 materials: DbgName -> name; colorDiffuse / DbgColor -> colour (the
    later key wins, as in r73's createMaterial); mapDiffuse -> texture (from
    ``folder``); every field kept in ``extras``."""
    if value is None:
        return []
    if not isinstance(value, list):
        raise ModelError(name, place, f"expected a list of materials, got {kind(value)}")
    out = []
    for i, m in enumerate(value):
        if not isinstance(m, dict):
            raise ModelError(name, f"{place}[{i}]", f"expected a material object, got {kind(m)}")
        color = (1.0, 1.0, 1.0)
        for key, v in m.items():
            if key == "DbgColor":
                if finite_number(v) is None:
                    raise ModelError(name, f"{place}[{i}].DbgColor", f"expected a 0xRRGGBB number, got {short(v)}")
                color = tuple(float(x) for x in hex_to_rgb(np.array([v], dtype=np.float64))[0])
            elif key == "colorDiffuse":
                rgb = number_array(v, name, f"{place}[{i}].colorDiffuse")
                if len(rgb) != 3:
                    raise ModelError(name, f"{place}[{i}].colorDiffuse", f"expected 3 numbers, got {len(rgb)}")
                color = tuple(float(x) for x in rgb)
        mname = m.get("DbgName", "")
        out.append(Material(name=str(mname) if mname is not None else "", color=color,
                            extras={k: v for k, v in m.items() if k != "DbgName"}))
    from .threejs_maps import attach_format3_maps
    attach_format3_maps(out, name, place, folder)
    return out


def _extras(js: dict, name: str, place: str, factor: float, n_vertices: int,
            source_vertex: np.ndarray) -> dict:
    """morphTargets, skin, bones and animations; per-vertex data also remapped
    onto the mesh's (split) vertices."""

    def at(key: str) -> str:
        return f"{place}.{key}" if place else key

    extras: dict[str, Any] = {"source_vertex": source_vertex.astype(np.int64)}
    targets = js.get("morphTargets")
    if targets:
        if not isinstance(targets, list):
            raise ModelError(name, at("morphTargets"), f"expected a list, got {kind(targets)}")
        morphs = []
        for i, target in enumerate(targets):
            if not isinstance(target, dict) or "vertices" not in target:
                raise ModelError(name, f"{at('morphTargets')}[{i}]", "expected an object with 'vertices'")
            flat = number_array(target["vertices"], name, f"{at('morphTargets')}[{i}].vertices")
            check_float32(flat * factor, name, f"{at('morphTargets')}[{i}].vertices", " (after scale)")
            if len(flat) != 3 * n_vertices:
                raise ModelError(name, f"{at('morphTargets')}[{i}].vertices",
                                 f"{len(flat)} numbers for {n_vertices} vertices")
            morphs.append({"name": str(target.get("name", "")),
                           "positions": (flat.reshape(-1, 3) * factor)[source_vertex].astype(np.float32)})
        extras["morph_targets"] = morphs
    if js.get("morphColors"):
        extras["morphColors"] = js["morphColors"]
    ipv = js.get("influencesPerVertex", 2)
    if isinstance(ipv, bool) or not isinstance(ipv, int) or not 1 <= ipv <= 64:
        raise ModelError(name, at("influencesPerVertex"), f"expected an integer from 1 to 64, got {short(ipv)}")
    extras["influencesPerVertex"] = ipv
    for key, out_key in (("skinIndices", "skin_indices"), ("skinWeights", "skin_weights")):
        if js.get(key):
            flat = number_array(js[key], name, at(key))
            check_float32(flat, name, at(key))
            extras[key] = flat
            if len(flat) == ipv * n_vertices:          # r73 uses them only when counts match
                four = np.zeros((n_vertices, 4))           # and keeps the first 4 influences
                four[:, :min(ipv, 4)] = flat.reshape(-1, ipv)[:, :4]
                extras[out_key] = four[source_vertex].astype(np.float32)
    if js.get("bones") is not None:
        extras["bones"] = js["bones"]
    animations = []
    if js.get("animation") is not None:
        animations.append(js["animation"])
    if js.get("animations") is not None:
        a = js["animations"]
        animations.extend(a if isinstance(a, list) else [a])
    if animations:
        extras["animations"] = animations
    if isinstance(js.get("metadata"), dict):
        extras["metadata"] = js["metadata"]
    return extras
