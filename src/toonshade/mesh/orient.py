"""Which way is up: turning a model so that its up axis becomes +Y.

toonshade (like three.js and glTF) draws Y up. Files of other conventions
(3MF and most CAD: Z up) are turned as they are loaded, by a rotation (never
a mirror), so their front stays in front: Z up turns -Y, Blender's front, to
+Z, towards the default camera. Where the format states no axis (OBJ, PLY,
STL, OFF), the geometry decides between Y and Z (:func:`default_up`).
"""
from __future__ import annotations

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
HABIT_UP = {"stl": "z", "step": "z", "iges": "z"}
#: the resting rule (:func:`resting_shares`): a base counts where its area is
#: this share of the model's surface, and this many times the other candidate's
REST_SHARE = 0.02
REST_RATIO = 1.5
#: the base: the vertices within this share of the model's extent of its lowest
#: (along the candidate axis), as a convex polygon on the floor
REST_SLICE = 0.01
#: the base polygon is drawn around this many of them at most (an even subset of more)
REST_POINTS = 20_000


def _hull_area(points: np.ndarray) -> float:
    """Area of the convex hull of 2D ``points`` (Andrew's monotone chain)."""
    pts = np.unique(np.round(points, 12), axis=0)
    if len(pts) < 3:
        return 0.0

    def half(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out
    seq = pts.tolist()
    ring = np.array(half(seq)[:-1] + half(seq[::-1])[:-1])
    if len(ring) < 3:
        return 0.0
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def face_areas(positions, indices) -> np.ndarray:
    """(F,) float64 area of every triangle (once per load: :func:`default_up`
    and :func:`default_front` both weigh by it; a rotation keeps it)."""
    from .normals import triangle_cross
    if len(positions) == 0 or len(indices) == 0:
        return np.zeros(len(indices))
    return 0.5 * np.linalg.norm(triangle_cross(positions, indices), axis=1)


def resting_shares(positions, area: np.ndarray) -> dict[str, float]:
    """For Y up and Z up: the area of the base the model would stand on
    (the convex polygon round its vertices within :data:`REST_SLICE` of its
    lowest: a cow's four hooves, a scan's cut, a part's machined foot, a
    tray's bottom) as a share of its surface area (``area``: its triangles',
    :func:`face_areas`). 0 where it has none, and for a flat model (no
    thickness along an axis)."""
    p = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    surface = float(area.sum())
    if not surface > 0 or not np.isfinite(surface):
        return {"y": 0.0, "z": 0.0}
    ext = p.max(axis=0) - p.min(axis=0)
    if (ext <= 1e-6 * float(np.linalg.norm(ext))).any():      # flat: it rests on any side as well
        return {"y": 0.0, "z": 0.0}
    out = {}
    for axis, k, plane in (("y", 1, [0, 2]), ("z", 2, [0, 1])):
        lo, hi = float(p[:, k].min()), float(p[:, k].max())
        base = p[p[:, k] <= lo + REST_SLICE * (hi - lo)][:, plane]
        if len(base) > REST_POINTS:
            base = base[:: -(-len(base) // REST_POINTS)]
        out[axis] = _hull_area(base) / surface
    return out


def default_up(positions, area: np.ndarray, format: str, stated: str | None = None) -> tuple[str, str]:
    """The up axis of a model loaded with ``up=None``, and why: what the file
    states (``stated``: COLLADA's up_axis) or its format's specification
    (:data:`FORMAT_UP`); else the axis whose
    flat base it rests on (:func:`resting_shares`: the larger share, if at
    least :data:`REST_SHARE` and :data:`REST_RATIO` times the other); else
    its format's habit (:data:`HABIT_UP`, else Y)."""
    if stated is not None:
        return stated, f"the {format} file states {stated.upper()} up"
    if format in FORMAT_UP:
        axis = FORMAT_UP[format]
        return axis, f"{format} states {axis.upper()} up"
    shares = resting_shares(positions, area)
    (a, sa), (b, sb) = sorted(shares.items(), key=lambda kv: -kv[1])
    if sa >= REST_SHARE and sa >= REST_RATIO * sb:
        return a, f"it rests on a base facing -{a.upper()} ({sa:.0%} of its surface's area, -{b.upper()} {sb:.0%})"
    axis = HABIT_UP.get(format, "y")
    return axis, (f"no flat base tells (-Y {shares['y']:.0%}, -Z {shares['z']:.0%} of its surface's area); "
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
    return mesh if key == "y" else rotated(mesh, ROTATIONS[key])


def rotated(mesh, r: np.ndarray):
    """``mesh`` with positions, normals and morph targets turned by ``r`` (3x3, a rotation)."""
    from dataclasses import replace
    r = np.asarray(r, dtype=np.float64)

    def turn(values):
        if values is None:
            return None
        return (np.asarray(values, dtype=np.float64) @ r.T).astype(np.float32)

    extras = dict(mesh.extras)
    if "morph_targets" in extras:
        extras["morph_targets"] = [dict(t, positions=turn(t.get("positions"))) for t in extras["morph_targets"]]
    return replace(mesh, positions=turn(mesh.positions), normals=turn(mesh.normals), extras=extras)


class Front(NamedTuple):
    """Whether ``load`` turned a model half round about its up axis so that
    its face is towards the default camera (+Z), and why."""

    turned: bool
    why: str


#: a model is mirror-symmetric across the plane through its centre perpendicular
#: to X when its mirrored surface samples lie this close to its samples: the
#: median distance to the nearest, in the samples' own median spacing
MIRROR_TOLERANCE = 1.5
#: and then faces the end along Z (+Z or -Z) whose last quarter reaches this
#: share of its height higher than the other end's: an animal's head is held
#: above its body (a bust, whose ends reach alike, keeps the file's front) ...
HEAD_RISE = 0.25
#: and the head's end stays this share of the height clear of the ground, where
#: the other end stands on it (a chair's back, a pyramid's base reach the ground)
HEAD_CLEARANCE = 0.25
#: surface samples the symmetry is measured on (distances: all pairs)
MIRROR_SAMPLES = 2000


def _nearest(queries: np.ndarray, points: np.ndarray, self_too: bool = True, chunk: int = 500) -> np.ndarray:
    """Distance from each query to the nearest of ``points`` (all pairs, in
    chunks; ``self_too`` False: the queries are the points, each not its own
    nearest). In float32 about the points' centre and in units of their
    extent (a sample's distance is a small share of the model's size, far
    above float32's rounding there; squares of any float32 model stay finite)."""
    centre = points.mean(axis=0)
    scale = float(np.abs(points - centre).max(initial=0.0)) or 1.0
    queries = ((queries - centre) / scale).astype(np.float32)
    points = ((points - centre) / scale).astype(np.float32)
    out = np.empty(len(queries))
    sq = (points * points).sum(axis=1)
    across = -2.0 * points.T
    for lo in range(0, len(queries), chunk):
        q = queries[lo:lo + chunk]
        d = q @ across
        d += sq[None, :]
        d += (q * q).sum(axis=1)[:, None]
        if not self_too:
            d[np.arange(len(q)), np.arange(lo, lo + len(q))] = np.inf
        out[lo:lo + chunk] = np.sqrt(np.maximum(d.min(axis=1), 0.0))
    return out * scale


def default_front(positions, indices, area: np.ndarray) -> Front:
    """:class:`Front` for a model already turned Y up (see the constants;
    ``area``: its triangles', :func:`face_areas`)."""
    p = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    tri = p[np.asarray(indices).reshape(-1, 3)] if len(p) else np.zeros((0, 3, 3))
    if len(tri) == 0 or not np.isfinite(tri).all() or not area.sum() > 0:
        return Front(False, "no surface to tell its front by")
    rng = np.random.default_rng(0)                      # the same samples every time
    f = rng.choice(len(tri), MIRROR_SAMPLES, p=area / area.sum())
    u, v = rng.random(MIRROR_SAMPLES), rng.random(MIRROR_SAMPLES)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    s = tri[f, 0] + u[:, None] * (tri[f, 1] - tri[f, 0]) + v[:, None] * (tri[f, 2] - tri[f, 0])
    lo, hi = p.min(axis=0), p.max(axis=0)
    ext = hi - lo
    mirrored = s.copy()
    mirrored[:, 0] = 2.0 * s[:, 0].mean() - s[:, 0]
    # the mirrored samples' distance to the samples, against the samples' own spacing
    gap = float(np.median(_nearest(mirrored, s))) / max(float(np.median(_nearest(s, s, self_too=False))), 1e-30)
    if gap > MIRROR_TOLERANCE:
        return Front(False, f"not mirror-symmetric left to right (its mirror image {gap:.1f}x its sampling apart)")
    if not ext[1] > 0 or not ext[2] > 0:
        return Front(False, "flat")
    ends = {"+Z": p[p[:, 2] >= hi[2] - 0.25 * ext[2]], "-Z": p[p[:, 2] <= lo[2] + 0.25 * ext[2]]}
    top = {k: (float(e[:, 1].max()) - lo[1]) / ext[1] for k, e in ends.items()}
    bottom = {k: (float(e[:, 1].min()) - lo[1]) / ext[1] for k, e in ends.items()}
    for head, tail in (("-Z", "+Z"), ("+Z", "-Z")):
        if (top[head] - top[tail] >= HEAD_RISE and bottom[head] >= HEAD_CLEARANCE
                and bottom[tail] < HEAD_CLEARANCE):
            return Front(head == "-Z", f"symmetric, and its {head} end is held {top[head] - top[tail]:.0%} of its "
                                       f"height higher, clear of the ground: its head")
    return Front(False, "symmetric, no end held up like a head: the file's front")


#: 180 degrees about Y: what turns a model's -Z end to the camera
HALF_ROUND = np.diag([-1.0, 1.0, -1.0])
