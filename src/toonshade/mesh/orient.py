"""Which way is up: turning a model so that its up axis becomes +Y.

toonshade (like three.js and glTF) draws Y up. Files of other conventions
(3MF and most CAD: Z up) are turned as they are loaded, by a rotation (never
a mirror), so their front stays in front: Z up turns -Y, Blender's front, to
+Z, towards the default camera. Where the format states no axis (OBJ, PLY,
STL, OFF), the geometry decides between Y and Z (:func:`default_up`).
"""
from __future__ import annotations

import math
from typing import NamedTuple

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

class UpAxis(NamedTuple):
    """The up axis a model was loaded with: ``axis``, ``why`` (asked for, or
    :func:`default_up`'s reason) and ``default`` (what ``up=None`` gives)."""

    axis: str
    why: str
    default: str


#: the up axis a format's specification states (glTF and three.js: Y; 3MF: Z)
FORMAT_UP = {"gltf": "y", "glb": "y", "threejs": "y", "3mf": "z"}
#: formats that state none: the habit of their writers, where the geometry does not tell
#: (STL is the format of CAD and 3D printing, which are Z up; OBJ, PLY and OFF: Y, most programs' default)
HABIT_UP = {"stl": "z"}
#: the resting rule (:func:`resting_shares`): a base counts where this share of
#: the convex hull's area faces down within REST_ANGLE degrees, and this many
#: times the other candidate's
REST_SHARE = 0.02
REST_RATIO = 1.5
REST_ANGLE = 3.0
#: the vertices the hull is built from at most (an even subset of a larger model's)
HULL_POINTS = 100_000


def resting_shares(positions) -> dict[str, float]:
    """For Y up and Z up: the share of the convex hull's area that faces
    down (-Y, -Z) within :data:`REST_ANGLE` degrees: the flat base the model
    would stand on (a cow's four hooves, a scan's cut, a part's machined
    foot, a tray's bottom). 0 for both where no hull can be built."""
    p = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    p = p[np.isfinite(p).all(axis=1)]
    if len(p) > HULL_POINTS:
        p = p[:: -(-len(p) // HULL_POINTS)]
    try:
        from scipy.spatial import ConvexHull
        hull = ConvexHull(p)
    except Exception:                                   # flat, degenerate or too few points
        return {"y": 0.0, "z": 0.0}
    tri = p[hull.simplices]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    total = float(area.sum()) or 1.0
    cos = math.cos(math.radians(REST_ANGLE))
    normal = hull.equations[:, :3]                      # outward, unit
    return {axis: float(area[normal[:, k] < -cos].sum()) / total for axis, k in (("y", 1), ("z", 2))}


def default_up(positions, format: str) -> tuple[str, str]:
    """The up axis of a model loaded with ``up=None``, and why: what its
    format's specification states (:data:`FORMAT_UP`); else the axis whose
    flat base it rests on (:func:`resting_shares`: the larger share, if at
    least :data:`REST_SHARE` and :data:`REST_RATIO` times the other); else
    its format's habit (:data:`HABIT_UP`, else Y)."""
    if format in FORMAT_UP:
        axis = FORMAT_UP[format]
        return axis, f"{format} states {axis.upper()} up"
    shares = resting_shares(positions)
    (a, sa), (b, sb) = sorted(shares.items(), key=lambda kv: -kv[1])
    if sa >= REST_SHARE and sa >= REST_RATIO * sb:
        return a, f"it rests on a base facing -{a.upper()} ({sa:.0%} of its convex hull, -{b.upper()} {sb:.0%})"
    axis = HABIT_UP.get(format, "y")
    return axis, (f"no flat base tells (-Y {shares['y']:.0%}, -Z {shares['z']:.0%} of its convex hull); "
                  f"{format or 'the format'} files are usually {axis.upper()} up")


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
    return replace(mesh, positions=turn(mesh.positions), normals=turn(mesh.normals), extras=extras)
