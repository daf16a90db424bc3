"""Every model format but three.js JSON: OBJ, PLY, STL, OFF, glTF/GLB, 3MF, COLLADA, STEP, IGES.

OBJ, OFF, PLY and 3MF have readers of their own (``obj.py``, ``off.py``,
``ply.py``: trimesh reorders their faces; ``threemf.py``: trimesh's is
quadratic in the placements and holds the whole XML), STEP and IGES are
tessellated by OpenCASCADE (``brep.py``), all dispatched from here, and
binary STL is read here (:func:`_read_stl`: one numpy view, no trimesh
import); ASCII STL, glTF/GLB and COLLADA (its XML through ``xmlguard``
first) are parsed by trimesh with ``process=False``, after their counts and
structure are checked against the limits (:mod:`toonshade.mesh.limits`);
every exception trimesh raises on a bad file comes out as a
:class:`ModelError` naming the file and the most precise place known.
"""
from __future__ import annotations

import contextlib
import io
import json
import logging
import struct
import warnings
from pathlib import Path

import numpy as np

from .build import check_finite, check_indices, color_to_unit, corner_mesh_arrays, image_to_rgba
from . import sidefiles
from .errors import ModelError
from .jsonparse import FLOAT32_MAX, short
from .limits import MAX_PLACEMENTS, check_json_depth, check_long_number, check_triangles
from .mesh import Material, Mesh


def read_trimesh(data: bytes, format: str, name: str, path: Path | None) -> Mesh:
    """Read ``data`` (the bytes of a file called ``name``, at ``path`` when it
    is a file, so that textures, MTL and .bin files next to it are found)."""
    if isinstance(data, dict) and format == "gltf":
        data = json.dumps(data).encode("utf-8")             # an already parsed glTF document
    if not isinstance(data, (bytes, bytearray)):
        raise ModelError(name, None, f"{format} data must be bytes, not {type(data).__name__}")
    if not data.strip():
        raise ModelError(name, None, "empty file")
    if format == "obj":
        from .obj import read_obj
        mesh = read_obj(bytes(data), name, path)
    elif format == "off":
        from .off import read_off
        mesh = read_off(bytes(data), name)
    elif format == "ply":
        from .ply import read_ply
        mesh = read_ply(bytes(data), name)
    elif format == "stl":
        mesh = _read_stl(bytes(data), name)
    elif format == "3mf":
        from .threemf import read_3mf
        mesh = read_3mf(bytes(data), name)
    elif format in ("step", "iges"):
        from .brep import read_brep
        mesh = read_brep(bytes(data), format, name)
    elif format in ("gltf", "glb", "dae"):
        mesh = _read_scene(bytes(data), format, name, path)
    else:
        raise ModelError(name, None, f"format {format!r} is not read by trimesh_io")
    mesh.source_format = format
    return mesh


@contextlib.contextmanager
def _quiet_trimesh():
    """trimesh logs (with tracebacks) and warns about what it recovers from;
    our errors say what matters, so keep its chatter off the user's terminal."""
    logger = logging.getLogger("trimesh")
    level = logger.level
    logger.setLevel(logging.CRITICAL + 1)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        logger.setLevel(level)


# -- STL ------------------------------------------------------------------------

def _is_ascii_stl(data: bytes) -> bool:
    if data.lstrip()[:5].lower() != b"solid":
        return False
    if len(data) >= 84:          # binary files may start with "solid" too: trust a matching size
        (count,) = struct.unpack_from("<I", data, 80)
        if 84 + 50 * count == len(data):
            return False
    return b"facet" in data[:4096] or b"endsolid" in data[-4096:]


#: one triangle of a binary STL: its facet normal, three corners, the attribute bytes
STL_TRIANGLE = np.dtype([("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attribute", "<u2")])


def _read_stl(data: bytes, name: str) -> Mesh:
    if _is_ascii_stl(data):
        from trimesh.exchange import stl
        check_long_number(data, name, "ASCII STL")
        try:
            with _quiet_trimesh():
                loaded = stl.load_stl_ascii(io.BytesIO(data))
        except Exception as exc:
            raise ModelError(name, "ASCII STL", f"cannot be read ({type(exc).__name__}: {exc})") from None
    else:
        if len(data) < 84:
            raise ModelError(name, "header", f"binary STL needs an 84-byte header, the file has {len(data)} bytes")
        (count,) = struct.unpack_from("<I", data, 80)
        expected = 84 + 50 * count
        check_triangles(count, name, "header", "the binary STL")
        if len(data) < expected:
            whole = (len(data) - 84) // 50
            raise ModelError(name, f"triangle {whole} (byte {84 + 50 * whole})",
                             f"truncated binary STL: the header says {count:,} triangles "
                             f"({expected:,} bytes), the file has {len(data):,} bytes")
        # read here, not by trimesh (the same numbers: every corner its own vertex, in file order),
        # so that a collection of STL files does not import trimesh in every worker
        corners = np.frombuffer(data, STL_TRIANGLE, count, 84)["corners"]
        loaded = {"vertices": corners.reshape(-1, 3), "faces": np.arange(3 * count, dtype=np.int64).reshape(-1, 3)}
    if "geometry" in loaded:          # several solids, or none
        solids = [g for g in loaded["geometry"].values() if len(g.get("faces", ()))]
        if not solids:
            raise ModelError(name, None, "no triangles (empty model)")
        offsets = np.cumsum([0] + [len(g["vertices"]) for g in solids])[:-1]
        loaded = {"vertices": np.concatenate([g["vertices"] for g in solids]),
                  "faces": np.concatenate([np.asarray(g["faces"]) + o for g, o in zip(solids, offsets)])}
    positions = np.asarray(loaded["vertices"], dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(loaded["faces"], dtype=np.int64).reshape(-1, 3)
    if len(faces) == 0:
        raise ModelError(name, None, "no triangles (empty model)")
    check_finite(name, positions, "vertex", lambda r: f"triangle {r // 3}")
    check_indices(name, faces, len(positions))
    # STL's facet normals are often wrong or zero: shade with the geometry's
    return Mesh(**corner_mesh_arrays(positions, faces, defer_normals=True), source_format="stl")


# -- glTF / GLB -------------------------------------------------------

def _check_glb(data: bytes, name: str) -> None:
    if len(data) < 20:
        raise ModelError(name, "GLB header", f"file too short ({len(data)} bytes) for a GLB header")
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF":
        raise ModelError(name, "GLB header", "missing the 'glTF' magic")
    if version != 2:
        raise ModelError(name, "GLB header", f"GLB version {version} (only glTF 2.0 is read)")
    if length > len(data):
        raise ModelError(name, "GLB header", f"truncated: the header says {length:,} bytes, the file has {len(data):,}")
    chunk_length, chunk_type = struct.unpack_from("<I4s", data, 12)
    if chunk_type != b"JSON" or 20 + chunk_length > len(data):
        raise ModelError(name, "GLB chunk 0", "the first chunk is not a complete JSON chunk")
    _check_json(data[20:20 + chunk_length], name, "GLB JSON chunk")


def _check_json(text: bytes, name: str, where: str) -> None:
    check_json_depth(text, name, where)
    check_long_number(text, name, where)
    try:
        doc = json.loads(text.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise ModelError(name, where, f"not UTF-8 text (byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        raise ModelError(name, f"{where} line {exc.lineno} column {exc.colno}", f"invalid JSON: {exc.msg}") from None
    if not isinstance(doc, dict) or "asset" not in doc:
        raise ModelError(name, where, "not a glTF document (no 'asset')")
    version = str(doc["asset"].get("version", "")) if isinstance(doc["asset"], dict) else ""
    if not version.startswith("2"):
        raise ModelError(name, f"{where} asset.version", f"glTF version {version!r} (only 2.0 is read)")
    if not doc.get("meshes"):
        raise ModelError(name, where, "no meshes (empty model)")
    _check_gltf_nodes(doc, name, where)


def _gltf_index(value, size: int) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) and 0 <= value < size else None


def _check_gltf_nodes(doc: dict, name: str, where: str) -> None:
    """The node graph, from the counts the document declares: no node may be its
    own ancestor, and the node instances it places (a node shared by many
    parents is placed once per path to it) may not pass MAX_PLACEMENTS nor
    their triangles the triangle limit."""
    nodes, meshes, accessors = (doc.get(k) if isinstance(doc.get(k), list) else []
                                for k in ("nodes", "meshes", "accessors"))

    def mesh_triangles(index) -> int:
        mesh = meshes[index] if _gltf_index(index, len(meshes)) is not None else None
        total = 0
        for prim in (mesh.get("primitives") if isinstance(mesh, dict) else None) or []:
            if not isinstance(prim, dict):
                continue
            attributes = prim.get("attributes") if isinstance(prim.get("attributes"), dict) else {}
            which = prim.get("indices", attributes.get("POSITION"))
            accessor = accessors[which] if _gltf_index(which, len(accessors)) is not None else None
            count = accessor.get("count") if isinstance(accessor, dict) else None
            if isinstance(count, int) and count > 0:
                total += count // 3 if prim.get("mode", 4) == 4 else max(count - 2, 0)
        return total

    def children(i: int) -> list[int]:
        node = nodes[i] if isinstance(nodes[i], dict) else {}
        kids = node.get("children") if isinstance(node.get("children"), list) else []
        return [k for k in kids if _gltf_index(k, len(nodes)) is not None]

    placed: dict[int, int] = {}              # node -> triangles it and its subtree place
    count: dict[int, int] = {}               # node -> node instances it and its subtree place
    state: dict[int, int] = {}               # 1: on the current path, 2: done
    for root in range(len(nodes)):
        if root in state:
            continue
        stack = [(root, iter(children(root)))]
        state[root] = 1
        while stack:
            node, kids = stack[-1]
            kid = next(kids, None)
            if kid is None:
                stack.pop()
                state[node] = 2
                mesh = nodes[node].get("mesh") if isinstance(nodes[node], dict) else None
                placed[node] = mesh_triangles(mesh) + sum(placed[k] for k in children(node))
                count[node] = 1 + sum(count[k] for k in children(node))
                check_triangles(placed[node], name, f"{where} nodes[{node}]", "the glTF scene")
                if count[node] > MAX_PLACEMENTS:
                    raise ModelError(name, f"{where} nodes[{node}]", f"the node places {count[node]:,} nodes, "
                                                                     f"more than the limit of {MAX_PLACEMENTS:,}")
            elif state.get(kid) == 1:
                raise ModelError(name, f"{where} nodes[{kid}]", "node is its own ancestor (a cycle in 'children')")
            elif kid not in state:
                state[kid] = 1
                stack.append((kid, iter(children(kid))))
    scenes = doc.get("scenes") if isinstance(doc.get("scenes"), list) else []
    for k, scene in enumerate(scenes):
        roots = scene.get("nodes") if isinstance(scene, dict) and isinstance(scene.get("nodes"), list) else []
        total = sum(placed.get(r, 0) for r in roots if _gltf_index(r, len(nodes)) is not None)
        check_triangles(total, name, f"{where} scenes[{k}]", "the glTF scene")
        instances = sum(count.get(r, 0) for r in roots if _gltf_index(r, len(nodes)) is not None)
        if instances > MAX_PLACEMENTS:
            raise ModelError(name, f"{where} scenes[{k}]", f"the scene places {instances:,} nodes, more than "
                                                           f"the limit of {MAX_PLACEMENTS:,}")


#: COLLADA's <up_axis> -> toonshade's up key
COLLADA_UP = {"Y_UP": "y", "Z_UP": "z", "X_UP": "x"}


def _check_collada(data: bytes, name: str) -> str | None:
    """COLLADA's XML through the guard (no DOCTYPE, nesting bounded) before pycollada builds a
    tree of it; pycollada present (the ``cad`` extra); returns the up axis the file states."""
    try:
        import collada  # noqa: F401  (trimesh's COLLADA reader)
    except ImportError:
        raise ModelError(name, None, "reading COLLADA needs pycollada: pip install 'toonshade[cad]'") from None
    from . import xmlguard
    state = {"in_up": False, "up": ""}

    def start(tag, attrs, place):
        state["in_up"] = tag == "up_axis"

    def end(tag):
        state["in_up"] = False

    def text(chars):
        if state["in_up"] and len(state["up"]) < 16:
            state["up"] += chars
    xmlguard.stream((data[i:i + (1 << 20)] for i in range(0, len(data), 1 << 20)), name, "COLLADA",
                    start, end, text)
    return COLLADA_UP.get(state["up"].strip().upper())


def _load_scene(data: bytes, format: str, name: str, path: Path | None):
    import trimesh
    from trimesh.resolvers import FilePathResolver
    stated = None
    if format == "glb":
        _check_glb(data, name)
    elif format == "dae":
        stated = _check_collada(data, name)
    else:
        _check_json(data, name, "glTF JSON")
    resolver = FilePathResolver(path) if path is not None else None
    if sidefiles.active() is not None:                         # load(side_files=...): never the disk
        resolver = sidefiles.trimesh_resolver(sidefiles.lookup)
    try:
        with _quiet_trimesh():
            scene = trimesh.load(io.BytesIO(data), file_type=format, resolver=resolver,
                                process=False, force="scene", **({} if format == "dae" else {"merge_primitives": False}))
            return scene, stated                                # (the up axis COLLADA states, or None)
    except Exception as exc:   # trimesh raises anything from KeyError to zipfile.BadZipFile
        raise ModelError(name, format.upper(), f"cannot be read ({type(exc).__name__}: {exc})") from None


def _material_of(visual) -> Material | None:
    material = getattr(visual, "material", None)
    if material is None:
        return None
    color = getattr(material, "baseColorFactor", None)
    image = getattr(material, "baseColorTexture", None)
    if color is None and hasattr(material, "diffuse"):
        color = material.diffuse
    if image is None:
        image = getattr(material, "image", None)
    rgb = (1.0, 1.0, 1.0)
    extras = {"kind": type(material).__name__}
    if color is not None:
        c = np.asarray(color, dtype=np.float64).reshape(-1)
        if c.max(initial=0) > 1.0 or np.issubdtype(np.asarray(color).dtype, np.integer):
            c = c / 255.0
        rgb = tuple(float(x) for x in np.clip(c[:3], 0.0, 1.0))
        if len(c) > 3:
            extras["alpha"] = float(c[3])
    for key in ("metallicFactor", "roughnessFactor", "alphaMode", "doubleSided"):
        value = getattr(material, key, None)
        if value is not None:
            extras[key] = value
    return Material(name=getattr(material, "name", None) or "", color=rgb,
                    texture=image_to_rgba(image), extras=extras)


def _read_scene(data: bytes, format: str, name: str, path: Path | None) -> Mesh:
    import trimesh
    from PIL import Image
    scene, stated = _load_scene(data, format, name, path)
    parts = []
    materials: list[Material] = []
    seen: dict[int, int] = {}
    total = 0
    for node in scene.graph.nodes_geometry:
        transform, geometry_name = scene.graph[node]
        geom = scene.geometry.get(geometry_name)
        if not isinstance(geom, trimesh.Trimesh) or len(geom.faces) == 0:
            continue                      # point clouds and lines are not drawn
        place = f"node {short(node)} (mesh {short(geometry_name)})"
        total += len(geom.faces)                 # refused before this instance is built
        check_triangles(total, name, place, f"the scene's {len(parts) + 1:,} mesh instances")
        positions = np.asarray(geom.vertices, dtype=np.float64)
        faces = np.asarray(geom.faces, dtype=np.int64)
        check_finite(name, positions, "vertex", lambda r: f"{place} vertex {r}")
        check_indices(name, faces, len(positions), lambda r: f"{place} triangle {r}")
        matrix = np.asarray(transform, dtype=np.float64)
        positions = positions @ matrix[:3, :3].T + matrix[:3, 3]
        if not (np.abs(positions) <= FLOAT32_MAX).all():
            raise ModelError(name, place, "the node's transform puts the mesh beyond 32-bit floats")
        normals = geom._cache.cache.get("vertex_normals")     # only when the file gave them
        if normals is not None:
            normals = np.asarray(normals, dtype=np.float64)
            normals = normals @ np.linalg.inv(matrix[:3, :3])   # inverse-transpose, row vectors
            length = np.linalg.norm(normals, axis=1, keepdims=True)
            normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
        if np.linalg.det(matrix[:3, :3]) < 0:
            faces = faces[:, ::-1]        # a mirroring transform turns the winding over
        visual = geom.visual
        uvs = getattr(visual, "uv", None)
        uvs = np.asarray(uvs, dtype=np.float64) if uvs is not None and len(uvs) == len(positions) else None
        colors = None
        if getattr(visual, "kind", None) == "vertex":
            colors = color_to_unit(np.asarray(visual.vertex_colors))
        elif hasattr(visual, "vertex_attributes") and "color" in visual.vertex_attributes:
            colors = color_to_unit(np.asarray(visual.vertex_attributes["color"]))
        if colors is not None and len(colors) != len(positions):
            colors = None
        try:                                  # textures are decoded here, lazily, by Pillow
            material = _material_of(visual)
        except (OSError, ValueError, SyntaxError, struct.error, Image.DecompressionBombError) as exc:
            raise ModelError(name, f"{place} texture", f"cannot be read ({type(exc).__name__}: {exc})") from None
        mid = 0
        if material is not None:
            key = id(visual.material)
            if key not in seen:
                seen[key] = len(materials)
                materials.append(material)
            mid = seen[key]
        parts.append((corner_mesh_arrays(positions, faces, normals, uvs, colors), mid))
    if not parts:
        raise ModelError(name, None, "no triangle meshes in the scene (empty model)")
    mesh = _concatenate(parts, materials, format)
    if stated:
        mesh.extras["up_axis"] = stated
    return mesh


def _concatenate(parts, materials, format) -> Mesh:
    any_uv = any(p["uv_layers"] for p, _ in parts)
    any_color = any(p["colors"] is not None for p, _ in parts)
    pos, idx, nrm, uv, col, mids = [], [], [], [], [], []
    offset = 0
    for p, mid in parts:
        n = len(p["positions"])
        pos.append(p["positions"])
        idx.append(np.asarray(p["indices"], dtype=np.int64) + offset)
        nrm.append(p["normals"])
        if any_uv:
            uv.append(p["uv_layers"][0] if p["uv_layers"] else np.zeros((n, 2)))
        if any_color:
            col.append(p["colors"] if p["colors"] is not None else np.ones((n, 3)))
        mids.append(np.full(len(p["indices"]), mid, dtype=np.int32))
        offset += n
    return Mesh(positions=np.concatenate(pos), indices=np.concatenate(idx),
                normals=np.concatenate(nrm), uv_layers=[np.concatenate(uv)] if any_uv else [],
                colors=np.concatenate(col) if any_color else None,
                material_ids=np.concatenate(mids), materials=materials, source_format=format,
                normals_from_file=any(p["normals_from_file"] for p, _ in parts))
