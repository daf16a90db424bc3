"""`toonshade.load`: one entry point for every model format.

Dispatch, limits and what follows reading: the three.js readers live in
``threejs3.py``/``threejs4.py``, the other formats are dispatched from
``trimesh_io.py`` (OBJ, OFF, PLY, binary STL, 3MF by our own readers, STEP and
IGES through OpenCASCADE; ASCII STL, glTF/GLB, COLLADA by trimesh); then the normals (``normals.py``) and the up axis (``orient.py``).
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, BinaryIO, Union

from .errors import ModelError, strictness
from .limits import MAX_TRIANGLES, applying, check_limit_value, check_triangles
from .mesh import Mesh
from .sidefiles import serving

Source = Union[str, os.PathLike, bytes, bytearray, memoryview, BinaryIO, dict]

#: format name -> file extensions that select it
FORMATS: dict[str, tuple[str, ...]] = {
    "threejs": (".json", ".js"),
    "obj": (".obj",),
    "ply": (".ply",),
    "stl": (".stl",),
    "off": (".off",),
    "gltf": (".gltf",),
    "glb": (".glb",),
    "3mf": (".3mf",),
    "dae": (".dae",),
    "step": (".step", ".stp"),
    "iges": (".iges", ".igs"),
}
_BY_EXT = {ext: name for name, exts in FORMATS.items() for ext in exts}


def _read_source(source: Source) -> tuple[Any, str, Path | None]:
    """Return (bytes or dict, display name, path or None)."""
    if isinstance(source, dict):
        return source, "<dict>", None
    if isinstance(source, (bytes, bytearray, memoryview)):
        return bytes(source), "<bytes>", None
    if isinstance(source, (str, os.PathLike)):
        path = Path(source)
        from ..errors import not_a_file
        reason = not_a_file(path)
        if reason:
            raise ModelError(str(path), None, reason)
        try:
            return path.read_bytes(), path.name, path
        except FileNotFoundError:
            raise ModelError(str(path), None, "no such file") from None
        except IsADirectoryError:
            raise ModelError(str(path), None, "is a directory, not a model file") from None
        except OSError as exc:
            raise ModelError(str(path), None, f"cannot read: {exc.strerror or exc}") from None
    if hasattr(source, "read"):
        name = getattr(source, "name", None)
        data = source.read()
        if isinstance(data, str):
            data = data.encode("utf-8")
        path = Path(name) if isinstance(name, str) and name else None
        return data, (path.name if path else "<stream>"), path
    raise TypeError(f"load() takes a path, a file object, bytes or a dict, not {type(source).__name__}")


def detect_format(data: Any, path: Path | None, name: str) -> str:
    """Pick a format by extension, then by content."""
    if isinstance(data, dict):
        return "gltf" if "asset" in data and "meshes" in data else "threejs"
    if path is not None and path.suffix.lower() in _BY_EXT:
        return _BY_EXT[path.suffix.lower()]
    head = data[:512].removeprefix(b"\xef\xbb\xbf").lstrip()
    if head[:4] == b"glTF":
        return "glb"
    if head[:1] in (b"{", b"["):
        return "gltf" if b'"asset"' in data[:4096] and b'"meshes"' in data else "threejs"
    if head[:3] == b"ply":
        return "ply"
    if head[:3] == b"OFF" or head[:4] in (b"COFF", b"NOFF"):
        return "off"
    if head[:5] == b"solid":
        return "stl"
    if head[:2] == b"PK":
        return "3mf"
    if head.startswith(b"ISO-10303-21"):
        return "step"
    if head[:5] == b"<?xml" or head[:8] == b"<COLLADA":
        if b"<COLLADA" in data[:4096]:
            return "dae"
    if b"\x00" not in data[:8192] and any(      # text; OBJ files may open with long comments
            line.lstrip().startswith((b"v ", b"vn ", b"vt ", b"f ", b"o ", b"g ", b"mtllib", b"usemtl"))
            for line in data[:8192].splitlines()):
        return "obj"
    if len(data) >= 84:
        import struct
        (count,) = struct.unpack_from("<I", data, 80)
        if 84 + 50 * count == len(data):
            return "stl"
    raise ModelError(name, None, "unknown model format (expected three.js JSON, OBJ, PLY, STL, OFF, glTF/GLB, 3MF, "
                                 "COLLADA, STEP or IGES)")


#: how ``load`` gets the normals it shades with (see :func:`load`)
NORMALS = ("auto", "file", "smooth", "flat")
#: the crease angle (degrees) of ``normals="auto"`` where a file has no normals
#: (Blender's auto smooth splits at 30; 40 keeps fandisk-like CAD edges sharp and
#: smooths scanned and sculpted models)
AUTO_CREASE_ANGLE = 40.0


def normals_for(normals: str | None = None, style=None, *, user_shaders: bool = False) -> str:
    """The ``normals`` mode to load a model with for drawing it with ``style``:
    ``normals`` when one is asked, else the style's own
    (``Style.default_normals``: ``"file"``, three.js r73's behaviour, for
    ``thesis`` and ``thesis-original``; ``"auto"`` for the others and for no
    style). ``user_shaders``: drawn by thesis-protocol shaders, which see what
    the ``thesis`` style sees. The CLI and the studio both load by this rule."""
    if normals:
        return normals
    if user_shaders:
        from ..protocol.style import ProtocolStyle
        return ProtocolStyle.default_normals
    return getattr(style, "default_normals", "auto")


def load(source: Source, format: str | None = None, *, normals: str | None = None,
         crease_angle: float | None = None, up: str | None = None,
         max_triangles: int = MAX_TRIANGLES, side_files=None, strict: bool = False) -> Mesh:
    """Load a model into a :class:`Mesh`.

    ``source``: a path, a binary file object, bytes, or an already parsed
    JSON dict (three.js JSON 3 or 4). ``format`` forces a reader
    (see :data:`FORMATS`); by default it follows the extension, then the
    content.

    ``normals``: ``"auto"`` (the default) keeps the file's normals and, where a
    file has none or only its faces' own (a faceted export,
    :func:`~toonshade.mesh.normals.faceted`), builds smooth normals split at
    ``crease_angle`` degrees (:data:`AUTO_CREASE_ANGLE` unless given), as
    Blender's auto smooth does;
    ``"file"``: as read (flat normals where the file has none, what three.js
    r73 did); ``"smooth"``: smooth normals split at ``crease_angle`` (180 unless
    given: smooth everywhere); ``"flat"``: one normal per triangle. A
    ``crease_angle`` without ``normals`` means ``"smooth"`` at that angle.
    ``up``: the model's up axis (``y``, ``z``, ``-z``, ``x`` ...); the model is
    turned so that it points up on screen. By default
    :func:`~toonshade.mesh.orient.default_up`: what the format states (glTF
    and three.js Y, 3MF Z), else the axis of the flat base the model rests on
    (its convex hull), else the format's habit (STL Z, the others Y).
    ``mesh.up`` says which axis was used and why. Then (``up`` not given) a model mirror-symmetric
    left to right whose one end along Z reaches clearly higher (an animal's
    head) is turned to face the camera with that end
    (:func:`~toonshade.mesh.orient.default_front`; ``mesh.front`` says so);
    ``yaw`` and ``--view`` turn it from there.
    ``max_triangles``: a model that would expand to more triangles is refused,
    from the counts the file declares, before it is built
    (:data:`~toonshade.mesh.limits.MAX_TRIANGLES` by default; see
    :mod:`toonshade.mesh.limits` for the limits on numbers and JSON nesting).

    ``side_files``: a lookup ``name -> bytes | None`` asked for every side file
    (MTL, textures, glTF buffers) instead of the disk; see :mod:`toonshade.mesh.sidefiles`.

    ``strict``: refuse a file with faults a reader can leave out (an OBJ face
    with fewer than 3 corners) instead of dropping them with one warning that
    counts them (:func:`~toonshade.mesh.errors.recoverable`).

    Raises :class:`ModelError` naming the file and the place on bad input;
    every failure to read a model is one.
    """
    max_triangles = check_limit_value(max_triangles)
    data, name, path = _read_source(source)
    if normals is None:
        normals = "smooth" if crease_angle is not None else "auto"
    if normals not in NORMALS:
        raise ModelError(name, "normals", f"unknown normals mode {normals!r} (use one of: {', '.join(NORMALS)})")
    if crease_angle is not None:
        from .normals import check_crease_angle
        check_crease_angle(crease_angle, name)
    if up is not None:
        from .orient import parse_up
        up = parse_up(up, name)
    if format is not None:
        format = format.lower().lstrip(".")
        if format not in FORMATS:
            raise ModelError(name, None, f"unknown format {format!r} (known: {', '.join(FORMATS)})")
    else:
        format = detect_format(data, path, name)

    try:
        with applying(max_triangles), serving(side_files), strictness(strict):
            if format == "threejs":
                from .threejs import read_threejs
                mesh = read_threejs(data, name, path)
            else:
                from .trimesh_io import read_trimesh
                mesh = read_trimesh(data, format, name, path)
            check_triangles(mesh.triangle_count, name, None)
    except RecursionError:
        raise ModelError(name, None, "nested too deeply to be read") from None
    except MemoryError:
        raise ModelError(name, None, "too large to be read into this process's memory") from None
    if not mesh.name:
        mesh.name = path.stem if path is not None else format
    from .normals import faceted, with_smooth_normals
    if mesh.normals is None and normals == "file":          # a reader left them to this: flat, as r73 showed it
        from .build import flat_layout
        mesh = flat_layout(mesh)
    if normals == "auto" and (not mesh.normals_from_file or faceted(mesh)):
        mesh = with_smooth_normals(mesh, AUTO_CREASE_ANGLE if crease_angle is None else crease_angle)
        mesh.normals_from_file = False
    elif normals == "smooth":
        mesh = with_smooth_normals(mesh, 180.0 if crease_angle is None else crease_angle)
    elif normals == "flat":
        mesh = with_smooth_normals(mesh, 0.0)
    from .orient import HALF_ROUND, Front, UpAxis, default_front, default_up, face_areas, rotated, with_up
    area = face_areas(mesh.positions, mesh.indices)           # (turning keeps it: one for both rules)
    axis, why = default_up(mesh.positions, area, format, mesh.extras.get("up_axis"))
    mesh = with_up(mesh, up if up is not None else axis)
    front = default_front(mesh.positions, mesh.indices, area) if up is None else Front(False, "up asked for: as stored")
    if front.turned:
        mesh = rotated(mesh, HALF_ROUND)
    mesh.up, mesh.front = UpAxis(up or axis, "asked for" if up is not None else why, axis), front
    return mesh
