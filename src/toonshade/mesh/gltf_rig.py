"""A glTF's moving parts: its node tree, meshes, skins, morph targets and animation clips.

trimesh reads a glTF's geometry for a still and keeps none of what moves (it
bakes the node transforms, drops skins, morph targets and animations), so a
file that moves is read here, from its JSON and its binary buffers, into a
:class:`Rig`; :mod:`toonshade.motion` poses it at a time of a clip.

Everything a file declares is checked before it is used: accessors lie inside
their buffer views and those inside their buffers (so no array is larger than
the file, whatever its counts say), joint and node indices are in range, the
node graph is a forest (no cycles, one parent each), key times increase and
every number is finite. A fault is a :class:`ModelError` naming the file and
the place (``animations[0].samplers[2].output``).
"""
from __future__ import annotations

import base64
import math
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import ModelError
from .limits import MAX_MATERIALS, MAX_PLACEMENTS, check_triangles, max_triangles

COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
#: the most joints one skin may have (characters have tens to a few hundred; every
#: vertex reads its joints' matrices each frame)
MAX_JOINTS = 4096
#: the most morph targets one mesh may blend
MAX_TARGETS = 256
#: the most numbers an accessor without a buffer view (all zeros, but for a sparse few) may hold
MAX_ZERO_NUMBERS = 2 ** 24
PATHS = {"translation": 3, "rotation": 4, "scale": 3, "weights": None}
INTERPOLATIONS = ("LINEAR", "STEP", "CUBICSPLINE")
_GLB_MAGIC = b"glTF"


@dataclass(eq=False)
class Node:
    name: str
    translation: np.ndarray            # (3,)
    rotation: np.ndarray               # (4,) quaternion x, y, z, w
    scale: np.ndarray                  # (3,)
    matrix: np.ndarray | None          # (4, 4) when the file gives a matrix (never animated, per the spec)
    children: list[int]
    mesh: int | None = None
    skin: int | None = None
    weights: np.ndarray | None = None  # the node's own morph weights (else the mesh's)
    camera: int | None = None


@dataclass(eq=False)
class Part:
    """One triangle primitive of one mesh node: its vertices' block in the posed mesh."""

    node: int
    mesh: int
    positions: np.ndarray              # (n, 3) float64
    normals: np.ndarray | None         # (n, 3) float64
    uv: np.ndarray | None              # (n, 2)
    indices: np.ndarray                # (m, 3) int64, into this part
    material: int                      # index into Rig.materials
    joints: np.ndarray | None = None   # (n, k) int64 joint slots of the node's skin
    weights: np.ndarray | None = None  # (n, k) float64, rows summing to 1
    targets: list[tuple[np.ndarray, np.ndarray | None]] = field(default_factory=list)   # (dpos, dnormal)


@dataclass(eq=False)
class Skin:
    joints: np.ndarray                 # (J,) node indices
    inverse_bind: np.ndarray           # (J, 4, 4)


@dataclass(eq=False)
class Channel:
    node: int
    path: str                          # translation, rotation, scale, weights
    times: np.ndarray                  # (k,) increasing seconds
    values: np.ndarray                 # (k, w) or (k, 3, w) for CUBICSPLINE (in-tangent, value, out-tangent)
    interpolation: str


@dataclass(eq=False)
class Clip:
    name: str
    channels: list[Channel]

    @property
    def duration(self) -> float:
        return max((float(c.times[-1]) for c in self.channels), default=0.0)

    @property
    def start(self) -> float:
        return min((float(c.times[0]) for c in self.channels), default=0.0)


@dataclass(eq=False)
class FileCamera:
    """A camera the file places on a node: it looks down the node's -Z, its up the node's +Y."""

    name: str
    node: int
    kind: str                          # "perspective" or "orthographic"
    yfov: float                        # radians (perspective)
    znear: float
    zfar: float | None                 # None: infinite (the spec allows it)


@dataclass(eq=False)
class Rig:
    name: str
    nodes: list[Node]
    order: list[int]                   # the scene's nodes, every parent before its children
    parent: np.ndarray                 # (N,) parent node, -1 for a root
    parts: list[Part]
    skins: list[Skin]
    mesh_weights: list[np.ndarray]     # each mesh's default morph weights
    clips: list[Clip]
    materials: list[tuple[str, tuple[float, float, float], np.ndarray | None]]   # name, colour, texture
    cameras: list[FileCamera] = field(default_factory=list)

    @property
    def moves(self) -> bool:
        return bool(self.clips)


class _Doc:
    """The JSON document and its buffers, with the checks every read goes through."""

    def __init__(self, doc: dict, binary: bytes | None, name: str, folder: Path | None):
        self.doc, self.binary, self.name, self.folder = doc, binary, name, folder
        self._buffers: dict[int, bytes] = {}

    def fail(self, place: str | None, message: str):
        raise ModelError(self.name, place, message)

    def items(self, key: str) -> list:
        value = self.doc.get(key, [])
        if not isinstance(value, list):
            self.fail(key, f"must be a list, not {type(value).__name__}")
        return value

    def item(self, key: str, index, place: str) -> dict:
        items = self.items(key)
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(items):
            self.fail(place, f"{key} index {index!r} out of range ({len(items)} {key})")
        value = items[index]
        if not isinstance(value, dict):
            self.fail(f"{key}[{index}]", "must be an object")
        return value

    def index(self, value, count: int, what: str, place: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < count:
            self.fail(place, f"{what} index {value!r} out of range ({count} {what}s)")
        return value

    def numbers(self, value, n: int, place: str, default) -> np.ndarray:
        if value is None:
            return np.asarray(default, np.float64)
        try:
            a = np.asarray(value, np.float64).reshape(-1)
        except (TypeError, ValueError):
            self.fail(place, f"must be {n} numbers")
        if a.size != n or not np.isfinite(a).all():
            self.fail(place, f"must be {n} finite numbers")
        return a

    def buffer(self, i: int, place: str) -> bytes:
        buf = self.item("buffers", i, place)                 # (i checked: a whole number in range)
        if i in self._buffers:
            return self._buffers[i]
        uri = buf.get("uri")
        if uri is None:
            if i != 0 or self.binary is None:
                self.fail(f"buffers[{i}]", "has no uri and the file has no binary chunk")
            data = self.binary
        elif not isinstance(uri, str):
            self.fail(f"buffers[{i}].uri", "must be a string")
        elif uri.startswith("data:"):
            head, _, body = uri.partition(",")
            if not head.endswith(";base64"):
                self.fail(f"buffers[{i}].uri", "a data URI that is not base64")
            try:
                data = base64.b64decode(body, validate=False)
            except (ValueError, TypeError):
                self.fail(f"buffers[{i}].uri", "bad base64")
        else:
            data = self._side_file(uri, f"buffers[{i}].uri")
        length = buf.get("byteLength")
        if isinstance(length, bool) or not isinstance(length, int) or length < 0:
            self.fail(f"buffers[{i}].byteLength", f"must be a whole number, not {length!r}")
        if len(data) < length:
            self.fail(f"buffers[{i}]", f"holds {len(data):,} bytes, fewer than its byteLength {length:,}")
        self._buffers[i] = data
        return data

    def _side_file(self, uri: str, place: str) -> bytes:
        from urllib.parse import unquote
        from .sidefiles import active, lookup, relative_name
        rel = relative_name(unquote(uri))
        if rel is None:
            self.fail(place, f"{uri!r} is not a file beside the model")
        if active() is not None:
            data = lookup(rel)
        elif self.folder is not None:
            try:
                data = (self.folder / rel).read_bytes()
            except OSError:
                data = None
        else:
            data = None
        if data is None:
            self.fail(place, f"{rel!r} not found")
        return data

    def accessor(self, i, place: str, *, kinds: tuple[str, ...] | None = None, floats: bool = True) -> np.ndarray:
        """Accessor ``i`` as an (count, width) array: float64 (normalized integers scaled as
        the spec says) when ``floats``, else int64."""
        acc = self.item("accessors", i, place)
        where = f"accessors[{i}]"
        ctype = _lookup(COMPONENTS, acc.get("componentType"))
        if ctype is None:
            self.fail(f"{where}.componentType", f"unknown component type {acc.get('componentType')!r}")
        kind = acc.get("type")
        if _lookup(WIDTHS, kind) is None:
            self.fail(f"{where}.type", f"unknown accessor type {kind!r}")
        if kinds is not None and kind not in kinds:
            self.fail(where, f"is {kind}, expected {' or '.join(kinds)} ({place})")
        width = WIDTHS[kind]
        count = acc.get("count")
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            self.fail(f"{where}.count", f"must be a positive whole number, not {count!r}")
        dtype = np.dtype(ctype).newbyteorder("<")
        if "bufferView" in acc:
            out = self._view(acc, where, dtype, width, count)
        else:
            if count * width > MAX_ZERO_NUMBERS:             # zeros (and a sparse few): nothing in the file bounds them
                self.fail(f"{where}.count", f"{count:,} elements with no data behind them (at most "
                                            f"{MAX_ZERO_NUMBERS // width:,})")
            out = np.zeros((count, width), dtype)
        if "sparse" in acc:
            out = self._sparse(acc["sparse"], where, out, dtype, width)
        if not floats:
            if out.dtype.kind == "f":
                self.fail(where, f"holds floats where indices are expected ({place})")
            return out.astype(np.int64)
        a = out.astype(np.float64)
        if acc.get("normalized") and out.dtype.kind in "iu":
            info = np.iinfo(out.dtype)
            a = np.maximum(a / info.max, -1.0)
        if out.dtype.kind == "f" and not np.isfinite(a).all():
            row = int(np.flatnonzero(~np.isfinite(a).all(axis=1))[0])
            self.fail(where, f"element {row} is not a finite number ({place})")
        return a

    def _view(self, acc: dict, where: str, dtype, width: int, count: int) -> np.ndarray:
        v = acc["bufferView"]
        view = self.item("bufferViews", v, f"{where}.bufferView")
        data = self.buffer(view.get("buffer"), f"bufferViews[{v}].buffer")
        vo, vl = view.get("byteOffset", 0), view.get("byteLength")
        ao = acc.get("byteOffset", 0)
        for value, what in ((vo, f"bufferViews[{v}].byteOffset"), (vl, f"bufferViews[{v}].byteLength"),
                            (ao, f"{where}.byteOffset")):
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                self.fail(what, f"must be a whole number, not {value!r}")
        if vo + vl > len(data):
            self.fail(f"bufferViews[{v}]", f"runs to byte {vo + vl:,}, past its buffer's {len(data):,}")
        size = dtype.itemsize * width
        stride = view.get("byteStride") or size
        if isinstance(stride, bool) or not isinstance(stride, int) or stride < size:
            self.fail(f"bufferViews[{v}].byteStride", f"{stride!r} is less than an element ({size} bytes)")
        end = ao + stride * (count - 1) + size
        if end > vl:
            self.fail(where, f"{count:,} elements need {end:,} bytes of a {vl:,}-byte buffer view")
        raw = np.frombuffer(data, np.uint8, end - ao, vo + ao)
        rows = np.lib.stride_tricks.as_strided(raw, (count, size), (stride, 1), writeable=False)
        return np.ascontiguousarray(rows).view(dtype).reshape(count, width)

    def _sparse(self, sparse, where: str, out: np.ndarray, dtype, width: int) -> np.ndarray:
        if not isinstance(sparse, dict):
            self.fail(f"{where}.sparse", "must be an object")
        n = sparse.get("count")
        if isinstance(n, bool) or not isinstance(n, int) or not 0 < n <= len(out):
            self.fail(f"{where}.sparse.count", f"must be 1 to {len(out):,}, not {n!r}")
        ind, val = sparse.get("indices"), sparse.get("values")
        if not isinstance(ind, dict) or not isinstance(val, dict):
            self.fail(f"{where}.sparse", "needs indices and values")
        itype = _lookup(COMPONENTS, ind.get("componentType"))
        if itype not in (np.uint8, np.uint16, np.uint32):
            self.fail(f"{where}.sparse.indices.componentType", "must be an unsigned integer type")
        rows = self._view({"bufferView": ind.get("bufferView"), "byteOffset": ind.get("byteOffset", 0)},
                          f"{where}.sparse.indices", np.dtype(itype).newbyteorder("<"), 1, n).reshape(-1)
        values = self._view({"bufferView": val.get("bufferView"), "byteOffset": val.get("byteOffset", 0)},
                            f"{where}.sparse.values", dtype, width, n)
        if rows.size and int(rows.max()) >= len(out):
            self.fail(f"{where}.sparse.indices", f"index {int(rows.max())} out of range ({len(out)} elements)")
        out = out.copy()
        out[rows.astype(np.int64)] = values
        return out


def _lookup(table: dict, key):
    """``table[key]``, or None for a key it lacks or cannot hold (a list, a dict: a file's JSON)."""
    try:
        return table.get(key)
    except TypeError:
        return None


def split_glb(data: bytes, name: str) -> tuple[bytes, bytes | None]:
    """A GLB's JSON chunk and its binary chunk (None when it has none)."""
    if len(data) < 20:
        raise ModelError(name, "GLB header", f"file too short ({len(data)} bytes)")
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != _GLB_MAGIC or version != 2:
        raise ModelError(name, "GLB header", f"not a glTF 2.0 binary (magic {magic!r}, version {version})")
    if length > len(data):
        raise ModelError(name, "GLB header", f"says {length:,} bytes, the file has {len(data):,}")
    at, chunks = 12, []
    while at + 8 <= length:
        size, kind = struct.unpack_from("<I4s", data, at)
        if at + 8 + size > length:
            raise ModelError(name, f"GLB chunk at byte {at}", f"runs past the end ({size:,} bytes)")
        chunks.append((kind, data[at + 8:at + 8 + size]))
        at += 8 + size + (-size % 4)
    if not chunks or chunks[0][0] != b"JSON":
        raise ModelError(name, "GLB chunk 0", "is not the JSON chunk")
    binary = next((c for k, c in chunks[1:] if k == b"BIN\x00"), None)
    return chunks[0][1], binary


def read_rig(data: bytes, name: str, folder: Path | None = None) -> Rig:
    """The :class:`Rig` of a glTF (``.gltf`` JSON or ``.glb`` bytes)."""
    binary = None
    if data[:4] == _GLB_MAGIC:
        text, binary = split_glb(data, name)
    else:
        text = data
    from .jsonparse import parse_json
    doc = parse_json(bytes(text), name)
    if not isinstance(doc, dict):                        # (parse_json bounds the nesting already)
        raise ModelError(name, None, "not a glTF document (a JSON object)")
    d = _Doc(doc, binary, name, folder)
    nodes = [_node(d, i, n) for i, n in enumerate(d.items("nodes"))]
    if len(nodes) > MAX_PLACEMENTS:
        d.fail("nodes", f"{len(nodes):,} nodes, more than the limit of {MAX_PLACEMENTS:,}")
    parent = np.full(len(nodes), -1, np.int64)
    for i, node in enumerate(nodes):
        for k, c in enumerate(node.children):
            d.index(c, len(nodes), "node", f"nodes[{i}].children[{k}]")
            if c == i or parent[c] >= 0:
                d.fail(f"nodes[{i}].children[{k}]", f"node {c} has two parents or is its own child (a cycle)")
            parent[c] = i
    roots = _scene_roots(d, len(nodes), parent)
    order = _order(d, nodes, roots)
    materials = _materials(d)
    parts, mesh_weights = _parts(d, nodes, order, materials)
    skins = [_skin(d, i, s, len(nodes)) for i, s in enumerate(d.items("skins"))]
    for p in parts:
        skin = nodes[p.node].skin
        if skin is not None and p.joints is not None:
            d.index(skin, len(skins), "skin", f"nodes[{p.node}].skin")
            if p.joints.size and int(p.joints.min()) < 0:
                d.fail(f"meshes[{p.mesh}] JOINTS_0", f"joint {int(p.joints.min())} is negative")
            top = int(p.joints.max()) if p.joints.size else 0
            if top >= len(skins[skin].joints):
                d.fail(f"meshes[{p.mesh}] JOINTS_0", f"joint {top} out of range (skin {skin} has "
                                                    f"{len(skins[skin].joints)} joints)")
    clips = [_clip(d, i, a, nodes, mesh_weights) for i, a in enumerate(d.items("animations"))]
    cameras = _cameras(d, nodes, order)
    return Rig(Path(name).stem, nodes, order, parent, parts, skins, mesh_weights, clips, materials, cameras)


def _cameras(d: _Doc, nodes: list[Node], order: list[int]) -> list[FileCamera]:
    """The scene's cameras (on its nodes, in scene order), named by their node or camera."""
    out, items = [], d.items("cameras")
    for i in order:
        c = nodes[i].camera
        if c is None:
            continue
        d.index(c, len(items), "camera", f"nodes[{i}].camera")
        cam = items[c] if isinstance(items[c], dict) else {}
        kind = cam.get("type")
        params = cam.get(kind) if kind in ("perspective", "orthographic") else None
        if not isinstance(params, dict):
            d.fail(f"cameras[{c}]", f"unknown camera type {kind!r} (known: perspective, orthographic)")
        place = f"cameras[{c}].{kind}"
        yfov = params.get("yfov", 0.0) if kind == "perspective" else 0.0
        znear, zfar = params.get("znear"), params.get("zfar")
        for value, key in ((yfov, "yfov"), (znear, "znear")):
            if not _positive(value) and not (key == "yfov" and kind == "orthographic"):
                d.fail(f"{place}.{key}", f"must be a positive number, not {value!r}")
        if zfar is not None and (not _positive(zfar) or zfar <= znear):
            d.fail(f"{place}.zfar", f"must be a number past znear ({znear}), not {zfar!r}")
        if kind == "perspective" and not yfov < math.pi:
            d.fail(f"{place}.yfov", f"{yfov} radians is not a field of view (under pi)")
        name = cam.get("name") or nodes[i].name
        out.append(FileCamera(str(name), i, kind, float(yfov), float(znear), None if zfar is None else float(zfar)))
    return out


def _positive(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value > 0


def _node(d: _Doc, i: int, n) -> Node:
    if not isinstance(n, dict):
        d.fail(f"nodes[{i}]", "must be an object")
    children = n.get("children", [])
    if not isinstance(children, list):
        d.fail(f"nodes[{i}].children", "must be a list")
    matrix = None
    if "matrix" in n:
        matrix = d.numbers(n["matrix"], 16, f"nodes[{i}].matrix", None).reshape(4, 4).T   # column-major
    node = Node(str(n.get("name", f"node{i}")),
                d.numbers(n.get("translation"), 3, f"nodes[{i}].translation", (0.0, 0.0, 0.0)),
                d.numbers(n.get("rotation"), 4, f"nodes[{i}].rotation", (0.0, 0.0, 0.0, 1.0)),
                d.numbers(n.get("scale"), 3, f"nodes[{i}].scale", (1.0, 1.0, 1.0)),
                matrix, list(children), n.get("mesh"), n.get("skin"), camera=n.get("camera"))
    if "weights" in n:
        w = n["weights"]
        node.weights = d.numbers(w, len(w) if isinstance(w, list) else -1, f"nodes[{i}].weights", None)
    return node


def _scene_roots(d: _Doc, count: int, parent: np.ndarray) -> list[int]:
    scenes = d.items("scenes")
    if not scenes:
        return [int(i) for i in np.flatnonzero(parent < 0)]
    s = d.doc.get("scene", 0)
    scene = d.item("scenes", s, "scene")
    roots = scene.get("nodes", [])
    if not isinstance(roots, list):
        d.fail(f"scenes[{s}].nodes", "must be a list")
    for k, r in enumerate(roots):
        d.index(r, count, "node", f"scenes[{s}].nodes[{k}]")
        if parent[r] >= 0:
            d.fail(f"scenes[{s}].nodes[{k}]", f"node {r} is a root of the scene and a child of node {parent[r]}")
    return roots


def _order(d: _Doc, nodes: list[Node], roots: list[int]) -> list[int]:
    order, seen = [], set()
    stack = list(reversed(roots))
    while stack:
        i = stack.pop()
        if i in seen:
            d.fail(f"nodes[{i}]", "is reached twice from the scene (a cycle)")
        seen.add(i)
        order.append(i)
        stack.extend(reversed(nodes[i].children))
    return order


def _materials(d: _Doc) -> list[tuple[str, tuple[float, float, float], np.ndarray | None]]:
    """Each material's name, base colour and base-colour texture (decoded once however many
    materials share it), and a last one for primitives without a material."""
    out, images = [], {}
    items = d.items("materials")
    if len(items) > MAX_MATERIALS:
        d.fail("materials", f"{len(items):,} materials, more than the limit of {MAX_MATERIALS:,}")
    for i, m in enumerate(items):
        pbr = m.get("pbrMetallicRoughness", {}) if isinstance(m, dict) else {}
        pbr = pbr if isinstance(pbr, dict) else {}
        rgba = d.numbers(pbr.get("baseColorFactor"), 4, f"materials[{i}].pbrMetallicRoughness.baseColorFactor",
                         (1.0, 1.0, 1.0, 1.0))
        texture = None
        ref = pbr.get("baseColorTexture")
        if isinstance(ref, dict) and "index" in ref:
            place = f"materials[{i}].pbrMetallicRoughness.baseColorTexture"
            tex = d.item("textures", ref["index"], f"{place}.index")
            if "source" in tex:
                source = d.index(tex["source"], len(d.items("images")), "image", f"textures[{ref['index']}].source")
                if source not in images:
                    images[source] = _image(d, source)
                texture = images[source]
        out.append((str(m.get("name", f"material{i}")) if isinstance(m, dict) else f"material{i}",
                    tuple(float(v) for v in np.clip(rgba[:3], 0.0, 1.0)), texture))
    out.append(("default", (1.0, 1.0, 1.0), None))
    return out


def _image(d: _Doc, i: int) -> np.ndarray:
    from .build import decode_image
    image = d.item("images", i, f"images[{i}]")
    place = f"images[{i}]"
    if "bufferView" in image:
        v = image["bufferView"]
        view = d.item("bufferViews", v, f"{place}.bufferView")
        data = d.buffer(view.get("buffer"), f"bufferViews[{v}].buffer")
        start, length = view.get("byteOffset", 0), view.get("byteLength")
        if not all(isinstance(x, int) and not isinstance(x, bool) and x >= 0 for x in (start, length)) \
                or start + length > len(data):
            d.fail(f"bufferViews[{v}]", "does not lie inside its buffer")
        raw = data[start:start + length]
    elif isinstance(image.get("uri"), str) and image["uri"].startswith("data:"):
        try:
            raw = base64.b64decode(image["uri"].partition(",")[2])
        except (ValueError, TypeError):
            d.fail(f"{place}.uri", "bad base64")
    elif isinstance(image.get("uri"), str):
        raw = d._side_file(image["uri"], f"{place}.uri")
    else:
        d.fail(place, "has neither a bufferView nor a uri")
    return decode_image(d.name, place, str(image.get("name", i)), bytes(raw))


def _triangles(d: _Doc, prim: dict, n: int, place: str) -> np.ndarray | None:
    mode = prim.get("mode", 4)
    if "indices" in prim:
        idx = d.accessor(prim["indices"], f"{place}.indices", kinds=("SCALAR",), floats=False).reshape(-1)
    else:
        idx = np.arange(n, dtype=np.int64)
    if mode == 4:
        tri = idx[:len(idx) // 3 * 3].reshape(-1, 3)
    elif mode == 5:                                           # a strip: every other triangle turned back
        k = np.arange(max(len(idx) - 2, 0))
        tri = np.stack([idx[k], idx[k + 1 + (k & 1)], idx[k + 2 - (k & 1)]], axis=1)
    elif mode == 6:
        k = np.arange(1, max(len(idx) - 1, 1))
        tri = np.stack([np.full(len(k), idx[0]), idx[k], idx[k + 1]], axis=1) if len(idx) >= 3 else idx[:0].reshape(0, 3)
    else:
        return None                                           # points and lines draw no surface
    if tri.size and (int(tri.max()) >= n or int(tri.min()) < 0):
        d.fail(f"{place}.indices", f"vertex index {int(tri.max())} out of range ({n} vertices)")
    return tri


def _parts(d: _Doc, nodes: list[Node], order: list[int], materials) -> tuple[list[Part], list[np.ndarray]]:
    meshes = d.items("meshes")
    weights = []
    for m, mesh in enumerate(meshes):
        w = mesh.get("weights") if isinstance(mesh, dict) else None
        weights.append(d.numbers(w, len(w), f"meshes[{m}].weights", None) if isinstance(w, list) else np.zeros(0))
    parts, triangles, vertices = [], 0, 0
    for i in order:
        node = nodes[i]
        if node.mesh is None:
            continue
        m = d.index(node.mesh, len(meshes), "mesh", f"nodes[{i}].mesh")
        prims = meshes[m].get("primitives", []) if isinstance(meshes[m], dict) else []
        if not isinstance(prims, list):
            d.fail(f"meshes[{m}].primitives", "must be a list")
        for p, prim in enumerate(prims):
            place = f"meshes[{m}].primitives[{p}]"
            attrs = prim.get("attributes", {}) if isinstance(prim, dict) else {}
            if not isinstance(attrs, dict) or "POSITION" not in attrs:
                d.fail(place, "has no POSITION attribute")
            pos = d.accessor(attrs["POSITION"], f"{place}.attributes.POSITION", kinds=("VEC3",))
            n = len(pos)
            tri = _triangles(d, prim, n, place)
            if tri is None:
                continue
            triangles += len(tri)
            vertices += n
            check_triangles(triangles, d.name, place)
            if vertices > max_triangles():            # (many primitives on one accessor: each a copy)
                d.fail(place, f"{vertices:,} vertices in the scene's primitives, more than the limit of "
                              f"{max_triangles():,}")

            def attribute(key, kinds, floats=True, _attrs=attrs, _place=place, _n=n):
                if key not in _attrs:
                    return None
                a = d.accessor(_attrs[key], f"{_place}.attributes.{key}", kinds=kinds, floats=floats)
                if len(a) != _n:
                    d.fail(f"{_place}.attributes.{key}", f"has {len(a)} elements for {_n} vertices")
                return a

            uv = attribute("TEXCOORD_0", ("VEC2",))
            if uv is not None:
                uv = np.stack([uv[:, 0], 1.0 - uv[:, 1]], axis=1)      # glTF's v runs down the image, GL's up
            part = Part(i, m, pos, attribute("NORMAL", ("VEC3",)), uv, tri,
                        _material(d, prim, place, len(materials)))
            sets = [k for k in range(8) if f"JOINTS_{k}" in attrs]
            if sets and node.skin is not None:
                joints = np.concatenate([attribute(f"JOINTS_{k}", ("VEC4",), floats=False) for k in sets], axis=1)
                w = [attribute(f"WEIGHTS_{k}", ("VEC4",)) for k in sets]
                if any(x is None for x in w):
                    d.fail(place, "JOINTS_n without its WEIGHTS_n")
                part.joints, part.weights = joints, _unit_weights(d, np.concatenate(w, axis=1), place)
            targets = prim.get("targets", [])
            if not isinstance(targets, list) or len(targets) > MAX_TARGETS:
                d.fail(f"{place}.targets", f"must be a list of at most {MAX_TARGETS} targets")
            for t, target in enumerate(targets):
                tp = f"{place}.targets[{t}]"
                if not isinstance(target, dict):
                    d.fail(tp, "must be an object")
                dpos = d.accessor(target["POSITION"], f"{tp}.POSITION", kinds=("VEC3",)) if "POSITION" in target \
                    else np.zeros((n, 3))
                dnor = d.accessor(target["NORMAL"], f"{tp}.NORMAL", kinds=("VEC3",)) if "NORMAL" in target else None
                for a, key in ((dpos, "POSITION"), (dnor, "NORMAL")):
                    if a is not None and len(a) != n:
                        d.fail(f"{tp}.{key}", f"has {len(a)} elements for {n} vertices")
                part.targets.append((dpos, dnor))
            have = len(weights[m]) if len(weights[m]) else len(part.targets)
            if len(weights[m]) == 0 and part.targets:
                weights[m] = np.zeros(len(part.targets))
            if part.targets and have != len(part.targets):
                d.fail(f"meshes[{m}].weights", f"{have} weights for {len(part.targets)} morph targets")
            parts.append(part)
    return parts, weights


def _material(d: _Doc, prim: dict, place: str, count: int) -> int:
    m = prim.get("material")
    if m is None:
        return count - 1
    return d.index(m, count - 1, "material", f"{place}.material")


def _unit_weights(d: _Doc, w: np.ndarray, place: str) -> np.ndarray:
    """Skin weights as rows summing to 1 (exporters round them; three.js and Blender
    normalise too); a negative weight, or a vertex with none, is refused."""
    if (w < 0).any():
        row = int(np.flatnonzero((w < 0).any(axis=1))[0])
        d.fail(f"{place}.attributes.WEIGHTS_0", f"vertex {row} has a negative weight")
    total = w.sum(axis=1)
    if (total <= 0).any():
        row = int(np.flatnonzero(total <= 0)[0])
        d.fail(f"{place}.attributes.WEIGHTS_0", f"vertex {row} has no weight on any joint")
    return w / total[:, None]


def _skin(d: _Doc, i: int, s, count: int) -> Skin:
    if not isinstance(s, dict) or not isinstance(s.get("joints"), list) or not s["joints"]:
        d.fail(f"skins[{i}]", "needs a list of joints")
    joints = s["joints"]
    if len(joints) > MAX_JOINTS:
        d.fail(f"skins[{i}].joints", f"{len(joints):,} joints, more than the limit of {MAX_JOINTS:,}")
    for k, j in enumerate(joints):
        d.index(j, count, "node", f"skins[{i}].joints[{k}]")
    if "inverseBindMatrices" in s:
        ibm = d.accessor(s["inverseBindMatrices"], f"skins[{i}].inverseBindMatrices", kinds=("MAT4",))
        if len(ibm) < len(joints):
            d.fail(f"skins[{i}].inverseBindMatrices", f"{len(ibm)} matrices for {len(joints)} joints")
        ibm = ibm[:len(joints)].reshape(-1, 4, 4).transpose(0, 2, 1)          # column-major
    else:
        ibm = np.broadcast_to(np.eye(4), (len(joints), 4, 4)).copy()
    return Skin(np.asarray(joints, np.int64), ibm)


def _clip(d: _Doc, i: int, a, nodes: list[Node], mesh_weights: list[np.ndarray]) -> Clip:
    where = f"animations[{i}]"
    if not isinstance(a, dict):
        d.fail(where, "must be an object")
    samplers, channels = a.get("samplers", []), a.get("channels", [])
    if not isinstance(samplers, list) or not isinstance(channels, list):
        d.fail(where, "needs lists of samplers and channels")
    out = []
    for c, ch in enumerate(channels):
        cp = f"{where}.channels[{c}]"
        target = ch.get("target", {}) if isinstance(ch, dict) else None
        if not isinstance(target, dict):
            d.fail(cp, "needs a target object")
        node, path = target.get("node"), target.get("path")
        if node is None:
            continue                                            # (an extension's target: nothing of ours moves)
        d.index(node, len(nodes), "node", f"{cp}.target.node")
        if not isinstance(path, str) or path not in PATHS:
            d.fail(f"{cp}.target.path", f"unknown path {path!r} (known: {', '.join(PATHS)})")
        s = d.index(ch.get("sampler"), len(samplers), "sampler", f"{cp}.sampler")
        sp = f"{where}.samplers[{s}]"
        sampler = samplers[s] if isinstance(samplers[s], dict) else {}
        interp = sampler.get("interpolation", "LINEAR")
        if interp not in INTERPOLATIONS:
            d.fail(f"{sp}.interpolation", f"unknown interpolation {interp!r} (known: {', '.join(INTERPOLATIONS)})")
        times = d.accessor(sampler.get("input"), f"{sp}.input", kinds=("SCALAR",)).reshape(-1)
        if len(times) > 1 and not (np.diff(times) > 0).all():
            k = int(np.flatnonzero(np.diff(times) <= 0)[0]) + 1
            d.fail(f"{sp}.input", f"key time {k} ({times[k]:g}) does not follow key time {k - 1} ({times[k - 1]:g})")
        width = PATHS[path]
        if width is None:
            m = nodes[node].mesh
            width = len(nodes[node].weights) if nodes[node].weights is not None else \
                len(mesh_weights[m]) if m is not None and m < len(mesh_weights) else 0
            if width == 0:
                d.fail(cp, f"animates the morph weights of node {node}, which has no morph targets")
        values = d.accessor(sampler.get("output"), f"{sp}.output").reshape(-1)
        per_key = 3 * width if interp == "CUBICSPLINE" else width
        if values.size != len(times) * per_key:
            d.fail(f"{sp}.output", f"{values.size} numbers for {len(times)} keys of {per_key}")
        values = values.reshape(len(times), 3, width) if interp == "CUBICSPLINE" else values.reshape(len(times), width)
        if nodes[node].matrix is not None and path != "weights":
            d.fail(cp, f"animates node {node}, which is given by a matrix (the glTF spec forbids that)")
        out.append(Channel(int(node), path, times, values, interp))
    return Clip(str(a.get("name", f"animation{i}")), out)


__all__ = ["Channel", "Clip", "FileCamera", "MAX_JOINTS", "MAX_TARGETS", "Node", "Part", "Rig", "Skin", "read_rig",
           "split_glb"]
