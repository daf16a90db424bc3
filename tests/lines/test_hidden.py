"""Only visible lines: the drawn lines checked against exact ray casting
(tests/lines/raycast.py) on generated cases (a rim a pixel footprint behind
a tilted plate and behind a sphere, and in front of them) and on the monkey
and the teapot."""
from __future__ import annotations

import math

import numpy as np
import pytest

from toonshade import lines
from toonshade.lines.preview import fit_matrices
from toonshade.lines.topology import BOUNDARY, KINDS
from toonshade.mesh.mesh import Mesh

from . import quality, raycast
from .conftest import front_view
from .meshes import sphere
from .quality import SHARED

SIZE = (512, 512)
EYE = np.array([0.0, 0.0, 5.0])
FOV = 45.0


def _footprint(p: np.ndarray) -> np.ndarray:
    """Eye-space length of one output pixel at points ``p`` (front_view's camera)."""
    return (EYE[2] - p[:, 2]) * 2.0 * math.tan(math.radians(FOV) / 2.0) / SIZE[1]


def _pushed(p: np.ndarray, footprints: float) -> np.ndarray:
    """``p`` moved away from the eye along its ray by ``footprints`` pixel footprints of depth."""
    ray = p - EYE
    return p + ray / (EYE[2] - p[:, 2])[:, None] * (footprints * _footprint(p))[:, None]


def _annulus(centre_of, n: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """(positions, triangles) of a ring between radius 0.4 and 0.5 around
    ``centre_of(angle, radius) -> (n, 3)`` points, facing the eye."""
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    inner, outer = centre_of(a, 0.4), centre_of(a, 0.5)
    pos = np.concatenate([inner, outer])
    i = np.arange(n)
    j = (i + 1) % n
    tri = np.concatenate([np.stack([i, n + i, n + j], 1), np.stack([i, n + j, j], 1)])
    return pos, tri


def _with_ring(base: Mesh, ring_pos: np.ndarray, ring_tri: np.ndarray) -> Mesh:
    pos = np.concatenate([base.positions.astype(np.float64), ring_pos]).astype(np.float32)
    idx = np.concatenate([base.indices.reshape(-1, 3), ring_tri + len(base.positions)]).astype(np.uint32)
    return Mesh(positions=pos, indices=idx.reshape(-1), normals_from_file=False)


def _wind_to_eye(pos: np.ndarray, tri: np.ndarray) -> np.ndarray:
    p = pos[tri]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    away = np.einsum("ij,ij->i", n, EYE - p[:, 0]) < 0
    tri = tri.copy()
    tri[away] = tri[away][:, [0, 2, 1]]
    return tri


def _plate(tilt_deg: float = 60.0) -> tuple[Mesh, np.ndarray, np.ndarray]:
    """A 2 x 2 plate through the origin tilted ``tilt_deg`` about x, and its in-plane axes."""
    t = math.radians(tilt_deg)
    u, v = np.array([1.0, 0.0, 0.0]), np.array([0.0, math.cos(t), -math.sin(t)])
    corners = np.array([-u - v, u - v, u + v, -u + v])
    tri = _wind_to_eye(corners, np.array([[0, 1, 2], [0, 2, 3]]))
    return Mesh(positions=corners.astype(np.float32), indices=tri.astype(np.uint32).reshape(-1),
                normals_from_file=False), u, v


def _ring_strokes(preview, mesh: Mesh, ssaa: int, region) -> float:
    """Visible boundary length drawn inside ``region(pixels) -> bool``."""
    model, view, proj = front_view()
    s = lines.compute_strokes(mesh, model, view, proj, SIZE, ctx=preview.ctx, scale=ssaa, min_length=0)
    total = 0.0
    for st in s:
        if st.kind == KINDS[BOUNDARY]:
            pts, vis = st.points, np.asarray(st.visible, bool)
            mid = 0.5 * (pts[1:] + pts[:-1])
            seg = np.linalg.norm(pts[1:] - pts[:-1], axis=1)
            total += float(seg[region(mid) & vis[1:] & vis[:-1]].sum())
    return total


def _around(pos: np.ndarray, margin: float = 6.0):
    """Whether pixels lie in the screen box of ``pos`` grown by ``margin``."""
    q = _pixels(pos)
    lo, hi = q.min(axis=0) - margin, q.max(axis=0) + margin
    return lambda p: ((p >= lo) & (p <= hi)).all(axis=1)


def _pixels(p: np.ndarray) -> np.ndarray:
    model, view, proj = front_view()
    pr = lines.prepare(Mesh(positions=np.zeros((3, 3), np.float32), indices=np.arange(3, dtype=np.uint32)),
                       model, view, proj, SIZE).projector
    return pr.pixels(pr.clip(p))[0]


@pytest.mark.parametrize("ssaa", [1, 2])
@pytest.mark.parametrize("behind", [1.0, 3.0])
def test_a_rim_a_footprint_behind_a_tilted_plate_is_hidden(preview, ssaa, behind):
    """The plate is seen at 60 degrees, so its depth moves ~1.7 footprints a
    pixel: a bias that grows with the slope lets a rim one footprint behind
    it through; the faces' own depth does not."""
    plate, u, v = _plate()
    def on_plate(a, r):
        return (np.cos(a)[:, None] * u + np.sin(a)[:, None] * v) * r
    pos, tri = _annulus(lambda a, r: _pushed(on_plate(a, r), behind))
    mesh = _with_ring(plate, pos, _wind_to_eye(pos, tri))
    inside = _around(pos)
    assert _ring_strokes(preview, mesh, ssaa, inside) == 0.0
    # the same ring a footprint in front: both its circles drawn whole
    pos, tri = _annulus(lambda a, r: _pushed(on_plate(a, r), -behind))
    mesh = _with_ring(plate, pos, _wind_to_eye(pos, tri))
    assert _ring_strokes(preview, mesh, ssaa, inside) >= 0.97 * _circles(pos)


def _circles(pos: np.ndarray, n: int = 64) -> float:
    """Screen length of the ring's two circles (n points each)."""
    q = _pixels(pos)
    return sum(float(np.linalg.norm(np.roll(c, -1, axis=0) - c, axis=1).sum()) for c in (q[:n], q[n:]))


@pytest.mark.parametrize("rise", [0.5, 1.0, 2.0])
def test_a_valley_between_faces_that_rise_towards_the_camera_is_seen(preview, rise):
    """A V-groove seen from above: beside its crease both faces lie nearer
    than the crease itself (by ``rise`` footprints a pixel, at 1); only the
    faces' own depth shows that the crease is not hidden."""
    from toonshade.lines.topology import CREASE
    pos = np.array([[-1, -1, rise * 0.4], [0, -1, 0], [0, 1, 0], [-1, 1, rise * 0.4],
                    [1, -1, rise * 0.4], [1, 1, rise * 0.4]], np.float64)
    tri = _wind_to_eye(pos, np.array([[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]]))
    mesh = Mesh(positions=pos.astype(np.float32), indices=tri.astype(np.uint32).reshape(-1), normals_from_file=False)
    model, view, proj = front_view()
    s = lines.compute_strokes(mesh, model, view, proj, SIZE, ctx=preview.ctx, crease_angle=5.0, min_length=0)
    valley = [st for st in s if st.kind == KINDS[CREASE]]
    q = _pixels(pos[[1, 2]])
    drawn = sum(float(np.linalg.norm(np.diff(st.points, axis=0), axis=1).sum()) for st in valley)
    assert drawn >= 0.97 * float(np.linalg.norm(q[1] - q[0]))


def _sphere_ring(footprints: float):
    """A sphere and a ring on it around a point 50 degrees off the view
    axis (where the sphere slopes), ``footprints`` behind the polygons'
    surface along each ray (in front where negative)."""
    ball = sphere(1.0, 24, 48)
    c = np.array([math.sin(math.radians(50)), 0.0, math.cos(math.radians(50))])
    e1 = np.cross(c, [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(c, e1)
    tri = ball.positions.astype(np.float64)[ball.indices.reshape(-1, 3)]

    def on_surface(a, r):
        ideal = c + 0.25 * r * (np.cos(a)[:, None] * e1 + np.sin(a)[:, None] * e2)
        t = raycast.first_hits(tri, EYE, ideal + (ideal - EYE))          # the polygons along the ray
        return _pushed(EYE + 2.0 * t[:, None] * (ideal - EYE), footprints)
    pos, tri_r = _annulus(on_surface)
    return ball, _with_ring(ball, pos, _wind_to_eye(pos, tri_r)), pos


@pytest.mark.parametrize("ssaa", [1, 2])
def test_a_rim_a_footprint_behind_a_sphere_is_hidden(preview, ssaa):
    ball, mesh, pos = _sphere_ring(1.0)
    near_ring = _around(pos)
    assert _ring_strokes(preview, mesh, ssaa, near_ring) == 0.0
    _, mesh, pos = _sphere_ring(-1.0)
    assert _ring_strokes(preview, mesh, ssaa, near_ring) >= 0.97 * _circles(pos)


#: drawn length with no ray-cast visible line within 2 px, per model and view (fit camera, 512 px); the
#: residue is where a face of the edge shows within a pixel of it (the monkey's eyeballs cut its sockets)
_V = quality.OUTLINE_VIEWS
HIDDEN_BARS = {("thesis/monkey.json", *_V["front"]): 55, ("thesis/monkey.json", *_V["below"]): 28,
               ("thesis/monkey.json", *_V["side-above"]): 5, ("classic/teapot.stl", *_V["front"]): 4,
               ("classic/teapot.stl", *_V["side-above"]): 16, ("classic/teapot.stl", *_V["below"]): 6}


@pytest.mark.parametrize("name,yaw,pitch", list(HIDDEN_BARS))
def test_drawn_lines_are_seen_by_ray_casting(preview, name, yaw, pitch):
    import toonshade
    path = SHARED / name
    if not path.exists():
        pytest.skip(f"{path} is absent (../shared is not checked out)")
    mesh = toonshade.load(path)
    model, view, proj = fit_matrices(mesh, SIZE, yaw, pitch)
    hidden, where = raycast.hidden_drawn(preview, mesh, model, view, proj, SIZE)
    print(name, yaw, pitch, "hidden drawn px", hidden)
    assert hidden <= HIDDEN_BARS[(name, yaw, pitch)], where[:10]
