"""Which way is up: turning a model so that its up axis becomes +Y.

toonshade (like three.js and glTF) draws Y up. Files of other conventions
(3MF and most CAD: Z up) are turned as they are loaded, by a rotation (never
a mirror), so their front stays in front: Z up turns -Y, Blender's front, to
+Z, towards the default camera.
"""
from __future__ import annotations

import numpy as np

from .errors import ModelError

#: up axis -> the rotation (3x3, column vectors) that takes it to +Y
ROTATIONS: dict[str, np.ndarray] = {
    "y": np.eye(3),
    "-y": np.diag([1.0, -1.0, -1.0]),                                     # 180 degrees about X
    "z": np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]]),              # -90 degrees about X
    "-z": np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]]),             # +90 degrees about X
    "x": np.array([[0, -1.0, 0], [1.0, 0, 0], [0, 0, 1.0]]),              # +90 degrees about Z
    "-x": np.array([[0, 1.0, 0], [-1.0, 0, 0], [0, 0, 1.0]]),             # -90 degrees about Z
}
UP_AXES = tuple(ROTATIONS)

#: the up axis a format's convention says, for ``up=None`` (formats not named: Y up).
#: glTF is Y up by its specification, 3MF Z up; STL, PLY, OBJ and OFF state no axis
#: (but see :func:`file_up`).
FORMAT_UP = {"3mf": "z"}
#: formats whose writers Blender keeps in its own Z-up axes by default (its OBJ
#: exporter turns models to Y up; its STL and PLY exporters do not)
BLENDER_Z_UP = ("stl", "ply")


def file_up(data: bytes, format: str) -> str:
    """The up axis a file says, by its format's convention or by its writer:
    an STL or PLY whose header names Blender is Z up; otherwise
    :data:`FORMAT_UP`, else Y."""
    if format in BLENDER_Z_UP:
        if format == "stl":
            head = data[:80]
        else:
            end = data.find(b"end_header", 0, 65536)
            head = data[:end if end >= 0 else 4096]
        if b"blender" in head.lower():
            return "z"
    return FORMAT_UP.get(format, "y")


def parse_up(value, name: str = "<mesh>") -> str:
    """'y', 'Z', '+z', '-x' ... -> the canonical key of :data:`ROTATIONS`."""
    key = str(value).strip().lower().lstrip("+")
    if key not in ROTATIONS:
        raise ModelError(name, "up", f"unknown up axis {value!r} (use one of: {', '.join(UP_AXES)})")
    return key


def with_up(mesh, up: str):
    """``mesh`` turned so that its ``up`` axis points along +Y (the same Mesh
    when ``up`` is already 'y'); positions, normals and morph targets turn."""
    key = parse_up(up, mesh.name or "<mesh>")
    if key == "y":
        return mesh
    from dataclasses import replace
    r = ROTATIONS[key].astype(np.float64)

    def turn(values):
        if values is None:
            return None
        return (np.asarray(values, dtype=np.float64) @ r.T).astype(np.float32)

    extras = dict(mesh.extras)
    if "morph_targets" in extras:
        extras["morph_targets"] = [dict(t, positions=turn(t.get("positions"))) for t in extras["morph_targets"]]
    extras["up"] = key
    return replace(mesh, positions=turn(mesh.positions), normals=turn(mesh.normals), extras=extras)
