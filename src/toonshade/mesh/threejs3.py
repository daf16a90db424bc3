"""three.js JSON model format 3, read exactly as three.js r73's JSONLoader reads it.

What r73 renders, per triangle corner (``THREE.DirectGeometry.fromGeometry``):

* position: ``vertices / scale``;
* normal: the face-vertex normal (bit 5), else the flat face normal that
  ``geometry.computeFaceNormals()`` computes (a file face normal, bit 4, is
  read and then overwritten by that computation);
* colour: the face-vertex colour (bit 7), else the face colour (bit 6), else
  white; ``colors`` holds 0xRRGGBB integers;
* UVs: for each of the first n UV layers, n = the number of non-empty layers
  (bit 8 reads one index per corner per layer); faces without bit 3 get (0, 0)
  once any face has UVs;
* material: the face material index (bit 1), else 0.

A quad a,b,c,d becomes (a,b,d) then (b,c,d) with fields from corners 0,1,3
and 1,2,3. Corners are welded into vertices by integer keys.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from . import facestream as fs
from .corners import combine_keys, weld
from .errors import ModelError
from .jsonparse import int_array, kind, number_array
from .mesh import Material, Mesh

_TRI = np.array([0, 1, 2])
_QUAD_A = np.array([0, 1, 3])
_QUAD_B = np.array([1, 2, 3])


def hex_to_rgb(values: np.ndarray) -> np.ndarray:
    """0xRRGGBB numbers -> (N, 3) float64 in 0..1, as ``THREE.Color.setHex``."""
    # ToInt32 keeps the integer modulo 2**32; the low 24 bits are the integer
    # modulo 2**24, which fmod computes exactly for any double
    h = np.fmod(np.floor(values), 2.0 ** 24)
    h = np.where(h < 0, h + 2.0 ** 24, h).astype(np.int64)
    return np.stack([(h >> 16) & 255, (h >> 8) & 255, h & 255], axis=1) / 255.0


def is_format3(js: Any) -> bool:
    return isinstance(js, dict) and "faces" in js and "vertices" in js


class _Errors:
    """Collects candidate problems; the earliest in the file is raised."""

    def __init__(self, name: str):
        self.name = name
        self.found: list[tuple[int, str, str]] = []

    def add(self, position: int, place: str, message: str) -> None:
        self.found.append((position, place, message))

    def raise_first(self) -> None:
        if self.found:
            _, place, message = min(self.found, key=lambda f: f[0])
            raise ModelError(self.name, place, message)


def read_format3(js: dict, name: str, place: str = "") -> Mesh:
    """Read a format-3 model (a dict with ``vertices`` and ``faces``)."""

    def at(key: str) -> str:
        return f"{place}.{key}" if place else key

    if not isinstance(js, dict):
        raise ModelError(name, place or None, f"expected a three.js model object, got {kind(js)}")
    for key in ("vertices", "faces"):
        if key not in js:
            raise ModelError(name, place or None, f"missing key {key!r}")

    # -- scale and positions ------------------------------------------------
    scale = js.get("scale", 1.0)
    if scale is None:
        scale = 1.0
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not np.isfinite(scale) or scale == 0:
        raise ModelError(name, at("scale"), f"expected a finite non-zero number, got {scale!r}")
    factor = 1.0 / float(scale)

    flat = number_array(js["vertices"], name, at("vertices"))
    if len(flat) % 3:
        raise ModelError(name, at("vertices"), f"{len(flat)} numbers is not a multiple of 3")
    with np.errstate(over="ignore", invalid="ignore"):
        positions = flat.reshape(-1, 3) * factor
    if not np.isfinite(positions).all():
        i = int(np.flatnonzero(~np.isfinite(positions).reshape(-1))[0])
        raise ModelError(name, f"{at('vertices')}[{i}]", f"coordinate / scale {scale!r} is not finite")
    n_vertices = len(positions)

    normals = _triples(js.get("normals"), name, at("normals"))
    color_values = number_array(js.get("colors") or [], name, at("colors"))
    colors_rgb = hex_to_rgb(color_values) if len(color_values) else np.zeros((0, 3))
    uv_layers = _uv_layers(js.get("uvs"), name, at("uvs"))
    n_uv = len(uv_layers)

    faces = int_array(js["faces"], name, at("faces"))
    if len(faces) == 0:
        raise ModelError(name, at("faces"), "empty model: no faces")

    # -- records ----------------------------------------------------------
    starts = fs.record_starts(faces, n_uv, name, at("faces"))
    types = faces[starts]
    per_record = 1 + (types & fs.QUAD)
    tri_end = np.cumsum(per_record)
    tri_start = tri_end - per_record
    n_tri = int(tri_end[-1])

    corner_v = np.empty((n_tri, 3), dtype=np.int64)
    corner_n = np.full((n_tri, 3), -1, dtype=np.int64)
    corner_uv = [np.full((n_tri, 3), -1, dtype=np.int64) for _ in range(n_uv)]
    corner_c = np.full((n_tri, 3), -1, dtype=np.int64)
    material = np.zeros(n_tri, dtype=np.int64)
    errors = _Errors(name)
    faces_place = at("faces")
    n_materials = len(js["materials"]) if isinstance(js.get("materials"), list) else 0

    def check(values: np.ndarray, pos: np.ndarray, rec: np.ndarray, offsets, limit: int,
              what: str, of: str) -> None:
        bad = (values < 0) | (values >= limit)
        if bad.any():
            r, c = np.unravel_index(int(np.argmax(bad.reshape(-1))), bad.shape)
            p = int(pos[r]) + offsets[c]
            errors.add(p, f"{faces_place}[{p}] (record {int(rec[r])})",
                       f"{what} {int(values[r, c])} out of range ({of})")

    any_uv = False
    any_color = False
    for t in np.flatnonzero(np.bincount(types, minlength=256)).tolist():
        lay = fs.record_layout(t, n_uv)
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

        def cols(offsets) -> np.ndarray:
            return fields[:, list(offsets)]

        v = cols(lay.vertices)
        check(v, pos, rec, lay.vertices, n_vertices, "vertex index", f"{n_vertices} vertices")
        put(corner_v, v)
        if lay.material is not None:
            m = fields[:, lay.material]
            check(m[:, None], pos, rec, (lay.material,),
                  n_materials if n_materials else np.iinfo(np.int32).max, "material index",
                  f"{n_materials} materials" if n_materials else "must be >= 0")
            material[first] = m
            if lay.quad:
                material[first + 1] = m
        for layer, offsets in enumerate(lay.uvs):
            any_uv = True
            u = cols(offsets)
            check(u, pos, rec, offsets, len(uv_layers[layer]), "uv index",
                  f"{len(uv_layers[layer])} UVs in {at('uvs')}[{layer}]")
            put(corner_uv[layer], u)
        if lay.face_normal is not None:   # read, then replaced by computeFaceNormals()
            check(fields[:, [lay.face_normal]], pos, rec, (lay.face_normal,), len(normals),
                  "face normal index", f"{len(normals)} normals")
        if lay.vertex_normals is not None:
            nrm = cols(lay.vertex_normals)
            check(nrm, pos, rec, lay.vertex_normals, len(normals), "normal index",
                  f"{len(normals)} normals")
            put(corner_n, nrm)
        if lay.face_color is not None:
            fc = fields[:, [lay.face_color]]
            check(fc, pos, rec, (lay.face_color,), len(colors_rgb), "face colour index",
                  f"{len(colors_rgb)} colours")
            if lay.vertex_colors is None:
                put(corner_c, np.repeat(fc, len(lay.vertices), axis=1))
                any_color = True
        if lay.vertex_colors is not None:
            vc = cols(lay.vertex_colors)
            check(vc, pos, rec, lay.vertex_colors, len(colors_rgb), "colour index",
                  f"{len(colors_rgb)} colours")
            put(corner_c, vc)
            any_color = True
    errors.raise_first()

    # -- flat normals where the file has none ---------------------------------
    flat_rows = np.flatnonzero(corner_n[:, 0] < 0)
    flat_normals = _flat_normals(positions, corner_v[flat_rows])

    # -- weld corners into vertices ---------------------------------------------
    n_normals = len(normals)
    flat_of_tri = np.full(n_tri, -1, dtype=np.int64)
    flat_of_tri[flat_rows] = np.arange(len(flat_rows))
    normal_key = corner_n.copy()
    if len(flat_rows):
        normal_key[flat_rows] = (n_normals + np.arange(len(flat_rows)))[:, None]
    columns = [(normal_key.reshape(-1), n_normals + len(flat_rows))]
    if any_uv:
        columns += [(c.reshape(-1) + 1, len(layer) + 1) for c, layer in zip(corner_uv, uv_layers)]
    if any_color:
        columns.append((corner_c.reshape(-1) + 1, len(colors_rgb) + 1))
    vertex, rep = weld(corner_v.reshape(-1), n_vertices, combine_keys(columns))

    rep_tri = rep // 3
    out_positions = positions[corner_v.reshape(-1)[rep]]
    rep_n = corner_n.reshape(-1)[rep]
    out_normals = np.empty((len(rep), 3))
    from_file = rep_n >= 0
    out_normals[from_file] = normals[rep_n[from_file]]
    out_normals[~from_file] = flat_normals[flat_of_tri[rep_tri[~from_file]]]
    out_uvs = []
    if any_uv:
        for c, layer in zip(corner_uv, uv_layers):
            idx = c.reshape(-1)[rep]
            values = np.zeros((len(rep), 2))
            ok = idx >= 0
            values[ok] = layer[idx[ok]]
            out_uvs.append(values)
    out_colors = None
    if any_color:
        idx = corner_c.reshape(-1)[rep]
        out_colors = np.ones((len(rep), 3))
        ok = idx >= 0
        out_colors[ok] = colors_rgb[idx[ok]]

    source_vertex = corner_v.reshape(-1)[rep]
    mesh = Mesh(
        positions=out_positions,
        indices=vertex.reshape(-1, 3),
        normals=out_normals,
        uv_layers=out_uvs,
        colors=out_colors,
        material_ids=material,
        materials=read_materials(js.get("materials"), name, at("materials")),
        name=js["name"] if isinstance(js.get("name"), str) else "",
        source_format="threejs3",
        extras=_extras(js, name, place, factor, n_vertices, source_vertex),
    )
    return mesh


def _triples(value: Any, name: str, place: str) -> np.ndarray:
    flat = number_array(value if value is not None else [], name, place)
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


def read_materials(value: Any, name: str, place: str) -> list[Material]:
    """Format-3 materials: DbgName -> name; colorDiffuse / DbgColor -> colour (the
    later key wins, as in r73's createMaterial); every field kept in ``extras``."""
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
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
                    raise ModelError(name, f"{place}[{i}].DbgColor", f"expected a 0xRRGGBB number, got {v!r}")
                color = tuple(float(x) for x in hex_to_rgb(np.array([v], dtype=np.float64))[0])
            elif key == "colorDiffuse":
                rgb = number_array(v, name, f"{place}[{i}].colorDiffuse")
                if len(rgb) != 3:
                    raise ModelError(name, f"{place}[{i}].colorDiffuse", f"expected 3 numbers, got {len(rgb)}")
                color = tuple(float(x) for x in rgb)
        mname = m.get("DbgName", "")
        out.append(Material(name=str(mname) if mname is not None else "", color=color,
                            extras={k: v for k, v in m.items() if k != "DbgName"}))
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
        raise ModelError(name, at("influencesPerVertex"), f"expected an integer from 1 to 64, got {ipv!r}")
    extras["influencesPerVertex"] = ipv
    for key, out_key in (("skinIndices", "skin_indices"), ("skinWeights", "skin_weights")):
        if js.get(key):
            flat = number_array(js[key], name, at(key))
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
