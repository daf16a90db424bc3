"""3MF: the core specification's model parts, read here (not by trimesh).

A 3MF is a ZIP archive whose model parts (XML) hold objects (a mesh, or
components placing other objects) and build items placing objects in the
scene. A few kB can place one object a billion times through nested
components, and a member can inflate to gigabytes, so the reader is built
around the limits (:mod:`toonshade.mesh.limits`): every part is inflated as
a stream under :data:`MAX_ARCHIVE_BYTES` into expat (no document kept, no
DOCTYPE accepted, nesting bounded), vertices and triangles go into compact
arrays as they stream, and the placements and placed triangles are counted
through the object graph, cycles refused, before any placed array is built.
Placing is one matrix product per object for all its placements.

Colours: ``basematerials`` become materials (``pid``/``p1`` on a triangle,
``pid``/``pindex`` on its object); other property groups are not drawn.
The production extension's ``path`` (an object in another model part) is
followed.
"""
from __future__ import annotations

import io
import re
import zipfile
import zlib
from array import array
from pathlib import PurePosixPath

import numpy as np

from .build import check_finite, check_indices, corner_mesh_arrays
from .errors import ModelError
from .jsonparse import FLOAT32_MAX, short
from . import xmlguard
from .limits import (MAX_ARCHIVE_BYTES, MAX_MATERIALS, MAX_NUMBER_CHARS, MAX_PLACEMENTS,
                     check_triangles, max_triangles)
from .mesh import Material, Mesh

MODEL_RELATIONSHIP = "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"
DEFAULT_MODEL_PART = "3d/3dmodel.model"
CHUNK = 1 << 20
_COLOR = re.compile(r"#([0-9A-Fa-f]{6})([0-9A-Fa-f]{2})?\Z")


def _part_name(target: str) -> str:
    """A part name as ZIP members spell it: no leading slash, case folded (3MF part names are case-insensitive)."""
    return str(PurePosixPath("/" + target.strip().lstrip("/"))).lstrip("/").lower()


class _Archive:
    """The ZIP's members by folded name, inflated as streams under one budget."""

    def __init__(self, data: bytes, name: str):
        self.name = name
        try:
            self.zip = zipfile.ZipFile(io.BytesIO(data))
            members = self.zip.infolist()
        except (zipfile.BadZipFile, zipfile.LargeZipFile, ValueError, OSError, EOFError) as exc:
            raise ModelError(name, "3MF archive", f"not a readable ZIP archive ({exc})") from None
        self.members = {m.filename.lstrip("/").lower(): m for m in members if not m.is_dir()}
        declared = sum(m.file_size for m in members)
        if declared > MAX_ARCHIVE_BYTES:
            big = max(members, key=lambda m: m.file_size)
            raise ModelError(name, f"3MF archive member {short(big.filename)}",
                             f"the archive would inflate to {declared:,} bytes (limit {MAX_ARCHIVE_BYTES:,})")
        self.inflated = 0

    def parse(self, part: str, start, end=None) -> None:
        """Stream member ``part`` through :func:`xmlguard.stream` with these element handlers,
        inflating it in chunks under the archive's budget."""
        member = self.members[part]
        where = short(member.filename)

        def chunks():
            with self.zip.open(member) as source:
                while chunk := source.read(CHUNK):
                    self.inflated += len(chunk)
                    if self.inflated > MAX_ARCHIVE_BYTES:
                        raise ModelError(self.name, where, f"the archive inflates past {MAX_ARCHIVE_BYTES:,} bytes")
                    yield chunk
        try:
            xmlguard.stream(chunks(), self.name, where, start, end)
        except ModelError:
            raise
        except (zipfile.BadZipFile, zipfile.LargeZipFile, zlib.error, OSError, EOFError, ValueError,
                NotImplementedError) as exc:
            raise ModelError(self.name, where, f"cannot be inflated ({type(exc).__name__}: {exc})") from None

    def root_part(self) -> str:
        rels = "_rels/.rels"
        found: list[str] = []
        if rels in self.members:
            def start(tag, attrs, place):
                if tag == "Relationship" and attrs.get("Type") == MODEL_RELATIONSHIP and not found:
                    found.append(_part_name(attrs.get("Target", "")))
            self.parse(rels, start)
        part = found[0] if found else DEFAULT_MODEL_PART
        if part not in self.members:
            raise ModelError(self.name, "3MF archive", f"no model part {part!r} (the 3D model is missing)")
        return part


class _Object:
    __slots__ = ("place", "vertices", "triangles", "props", "components", "pid", "pindex", "is_mesh")

    def __init__(self, place, pid, pindex):
        self.place = place
        self.vertices = array("d")
        self.triangles = array("q")
        self.props = array("i")            # per triangle: its material
        self.components: list[tuple[tuple[str, str], np.ndarray, str]] = []
        self.pid, self.pindex = pid, pindex
        self.is_mesh = False


def _path(attrs: dict, part: str) -> str:
    """The part an object reference points into: the production extension's ``path``, or its own."""
    path = next((v for k, v in attrs.items() if xmlguard.local(k) == "path"), None)
    return _part_name(path) if path else part


def _number(text: str | None, what: str, place, name: str, kind=float):
    if text is None:
        raise ModelError(name, place(), f"{what} is missing")
    if len(text) > MAX_NUMBER_CHARS:
        raise ModelError(name, place(), f"a number of {len(text):,} characters (at most {MAX_NUMBER_CHARS} are read)")
    try:
        return kind(text)
    except ValueError:
        raise ModelError(name, place(), f"{what} = {short(text)} is not a number") from None


def _index(text: str | None, what: str, place, name: str) -> int:
    value = _number(text, what, place, name, int)
    if not 0 <= value < 2 ** 62:
        raise ModelError(name, place(), f"{what} = {short(text)}: vertex index out of range")
    return value


def _transform(text: str | None, place, name: str) -> np.ndarray:
    """A 3MF transform (12 numbers: a 3x3 matrix row by row for row vectors, then the translation) as 4x4 for column vectors."""
    m = np.eye(4)
    if text is None:
        return m
    values = text.split()
    if len(values) != 12:
        raise ModelError(name, place(), f"transform has {len(values)} numbers, 3MF needs 12")
    v = np.array([_number(x, "transform", place, name) for x in values]).reshape(4, 3)
    if not np.isfinite(v).all():
        raise ModelError(name, place(), "transform has a non-finite number")
    m[:3, :3] = v[:3].T
    m[:3, 3] = v[3]
    return m


class _Reader:
    def __init__(self, archive: _Archive):
        self.archive = archive
        self.name = archive.name
        self.objects: dict[tuple[str, str], _Object] = {}
        self.groups: dict[tuple[str, str], list[tuple[str, tuple[float, float, float]]]] = {}
        self.material_of: dict[tuple[str, str, int], int] = {}   # (part, pid, index) -> material
        self.materials = [Material(name="", color=(1.0, 1.0, 1.0))]   # 0: triangles without a base material
        self.items: list[tuple[tuple[str, str], np.ndarray, str]] = []
        self.stored = 0                                           # triangles stored over all objects
        self.vertices = 0
        self.vertex_limit = 3 * max_triangles()                   # more than any limited model can use

    def _material(self, part, pid, index, place) -> int:
        """The material of a triangle's property (0: none, or one this reader does not draw)."""
        if pid is None:
            return 0
        i = _number(index, "property index", place, self.name, int) if index is not None else 0
        key = (part, pid, i)
        m = self.material_of.get(key)
        if m is None:
            group = self.groups.get((part, pid))         # groups come before their use (3MF core 4.1)
            if group is None or not 0 <= i < len(group):
                return 0
            if len(self.materials) > MAX_MATERIALS:
                raise ModelError(self.name, place(), f"more than {MAX_MATERIALS:,} materials used")
            label, rgb = group[i]
            m = self.material_of[key] = len(self.materials)
            self.materials.append(Material(name=label, color=rgb, extras={"kind": "basematerials"}))
        return m

    def read_part(self, part: str) -> None:
        name = self.name
        state = {"obj": None, "group": None, "build": False}

        def start(tag, a, place):
            obj = state["obj"]
            if tag == "vertex" and obj is not None:
                self.vertices += 1
                if self.vertices > self.vertex_limit:
                    raise ModelError(name, place(), f"more than {self.vertex_limit:,} vertices "
                                                    f"(3 per triangle of the limit)")
                obj.vertices.extend((_number(a.get("x"), "x", place, name), _number(a.get("y"), "y", place, name),
                                     _number(a.get("z"), "z", place, name)))
            elif tag == "triangle" and obj is not None:
                self.stored += 1
                if self.stored > max_triangles():
                    check_triangles(self.stored, name, place(), "the 3MF's objects")
                obj.triangles.extend((_index(a.get("v1"), "v1", place, name), _index(a.get("v2"), "v2", place, name),
                                      _index(a.get("v3"), "v3", place, name)))
                pid = a.get("pid", obj.pid)
                index = a.get("p1", obj.pindex if "pid" not in a else None)
                obj.props.append(self._material(part, pid, index, place))
            elif tag == "object":
                oid = a.get("id")
                if oid is None:
                    raise ModelError(name, place(), "object without an id")
                if (part, oid) in self.objects:
                    raise ModelError(name, place(), f"a second object with id {short(oid)}")
                state["obj"] = self.objects[(part, oid)] = _Object(place(), a.get("pid"), a.get("pindex"))
            elif tag == "mesh" and obj is not None:
                obj.is_mesh = True
            elif tag == "component" and obj is not None:
                ref = a.get("objectid")
                if ref is None:
                    raise ModelError(name, place(), "component without an objectid")
                target = _path(a, part)
                obj.components.append(((target, ref), _transform(a.get("transform"), place, name), place()))
            elif tag == "build":
                state["build"] = True
            elif tag == "item" and state["build"]:
                ref = a.get("objectid")
                if ref is None:
                    raise ModelError(name, place(), "build item without an objectid")
                target = _path(a, part)
                self.items.append(((target, ref), _transform(a.get("transform"), place, name), place()))
            elif tag == "basematerials":             # (colour groups, per-vertex colours, are not drawn)
                gid = a.get("id")
                state["group"] = self.groups.setdefault((part, gid), []) if gid is not None else None
            elif tag == "base" and state["group"] is not None:
                group = state["group"]
                if len(group) >= MAX_MATERIALS:
                    raise ModelError(name, place(), f"more than {MAX_MATERIALS:,} base materials in one group")
                group.append((a.get("name", ""), self._color(a.get("displaycolor"), place)))

        def end(tag):
            if tag == "object":
                state["obj"] = None
            elif tag == "build":
                state["build"] = False
            elif tag == "basematerials":
                state["group"] = None

        self.archive.parse(part, start, end)

    def _color(self, text, place) -> tuple[float, float, float]:
        match = _COLOR.match(text or "")
        if match is None:
            raise ModelError(self.name, place(), f"displaycolor {short(text or '')} is not #RRGGBB or #RRGGBBAA")
        rgb = bytes.fromhex(match.group(1))
        return (rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0)

    def read(self, root: str) -> None:
        parts, done = [root], set()
        while parts:
            part = parts.pop()
            if part in done:
                continue
            done.add(part)
            self.read_part(part)
            for obj in list(self.objects.values()):
                for (target, _), _, place in obj.components:
                    if target not in done:
                        if target not in self.archive.members:
                            raise ModelError(self.name, place, f"the component's part {target!r} is not in the archive")
                        parts.append(target)

    def placements(self):
        """Every mesh object's placements (a stack of 4x4 matrices), counted
        and bounded through the graph before any is made."""
        count: dict[tuple[str, str], tuple[int, int]] = {}      # object -> (placements, placed triangles)
        state: dict[tuple[str, str], int] = {}

        def obj_of(key, place):
            obj = self.objects.get(key)
            if obj is None:
                raise ModelError(self.name, place, f"no object with id {short(key[1])}")
            return obj

        def measure(key, place):
            stack = [(key, place, iter(obj_of(key, place).components))]
            state[key] = 1
            while stack:
                k, p, kids = stack[-1]
                kid = next(kids, None)
                if kid is None:
                    stack.pop()
                    state[k] = 2
                    obj = self.objects[k]
                    n = 1                                  # every instance visited counts, meshes or not
                    t = len(obj.triangles) // 3 if obj.is_mesh else 0
                    for child, _, _ in obj.components:
                        cn, ct = count[child]
                        n, t = n + cn, t + ct
                    if n > MAX_PLACEMENTS:
                        raise ModelError(self.name, obj.place, f"the object places {n:,} objects, more than the "
                                                               f"limit of {MAX_PLACEMENTS:,}")
                    check_triangles(t, self.name, obj.place, "the object's placed meshes")
                    count[k] = (n, t)
                    continue
                child, _, cplace = kid
                if state.get(child) == 1:
                    raise ModelError(self.name, cplace, f"object {short(child[1])} contains itself (a cycle of components)")
                if child not in state:
                    state[child] = 1
                    stack.append((child, cplace, iter(obj_of(child, cplace).components)))

        total_n = total_t = 0
        for key, _, place in self.items:
            if key not in count:
                measure(key, place)
            n, t = count[key]
            total_n, total_t = total_n + n, total_t + t
            if total_n > MAX_PLACEMENTS:
                raise ModelError(self.name, place, f"the build places {total_n:,} objects, more than the "
                                                   f"limit of {MAX_PLACEMENTS:,}")
            check_triangles(total_t, self.name, place, "the 3MF's build")
        placed: dict[tuple[str, str], list[np.ndarray]] = {}
        stack = [(key, m) for key, m, _ in reversed(self.items)]
        while stack:
            key, m = stack.pop()
            obj = self.objects[key]
            if obj.is_mesh and len(obj.triangles):
                placed.setdefault(key, []).append(m)
            stack.extend((child, m @ cm) for child, cm, _ in reversed(obj.components))
        return placed

    def mesh(self) -> Mesh:
        placed = self.placements()
        if not placed:
            raise ModelError(self.name, None, "no triangles (empty model): the build places no mesh")
        positions, faces, mids = [], [], []
        offset = 0
        for key, matrices in placed.items():
            obj = self.objects[key]
            v = np.frombuffer(obj.vertices, dtype=np.float64).reshape(-1, 3)
            f = np.frombuffer(obj.triangles, dtype=np.int64).reshape(-1, 3)
            check_indices(self.name, f, len(v), lambda r, o=obj: f"{o.place} triangle {r}")
            check_finite(self.name, v, "vertex", lambda r, o=obj: f"{o.place} vertex {r}")
            ids = np.frombuffer(obj.props, dtype=np.int32)
            m = np.stack(matrices)                                  # (P, 4, 4)
            world = np.einsum("pij,vj->pvi", m[:, :3, :3], v) + m[:, None, :3, 3]
            if not (np.abs(world) <= FLOAT32_MAX).all():
                raise ModelError(self.name, obj.place, "a transform puts the mesh beyond 32-bit floats")
            mirrored = np.linalg.det(m[:, :3, :3]) < 0
            tri = np.broadcast_to(f, (len(m),) + f.shape).copy()
            tri[mirrored] = tri[mirrored][:, :, ::-1]              # a mirroring transform turns the winding over
            tri += (offset + len(v) * np.arange(len(m)))[:, None, None]
            offset += len(m) * len(v)
            positions.append(world.reshape(-1, 3))
            faces.append(tri.reshape(-1, 3))
            mids.append(np.tile(ids, len(m)))
        mesh_arrays = corner_mesh_arrays(np.concatenate(positions), np.concatenate(faces), defer_normals=True)
        coloured = len(self.materials) > 1
        return Mesh(**mesh_arrays, material_ids=np.concatenate(mids) if coloured else None,
                    materials=self.materials if coloured else [], source_format="3mf")


def read_3mf(data: bytes, name: str) -> Mesh:
    """Read the bytes of a 3MF file called ``name``."""
    if data[:2] != b"PK":
        raise ModelError(name, None, "not a 3MF file (3MF is a ZIP archive; this file is not one)")
    archive = _Archive(data, name)
    reader = _Reader(archive)
    reader.read(archive.root_part())
    return reader.mesh()
