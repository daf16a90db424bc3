"""Transformations and cameras (thesis section 1), as pure numpy functions.

Every matrix is 4x4 ``float64``, for column vectors (``p' = M @ p``),
right-handed, exactly as written in ``thesis.md``. Upload with
``matrix.T.astype('f4')`` (OpenGL wants column-major).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ToonshadeError

__all__ = [
    "translation", "rotation_x", "rotation_y", "rotation_z", "scale", "model_matrix",
    "look_at", "frustum", "perspective", "orthographic", "normal_matrix",
    "Camera", "CameraError", "MAX_EXTENT", "check_extent", "thesis_camera", "fit_camera", "sphere_camera", "frame_points", "frame_sphere", "FIT_FILL", "CAMERAS",
    "FramingWarning", "framing_problem", "MIN_COVERAGE", "project", "screen_bounds",
]


def translation(tx: float, ty: float, tz: float) -> np.ndarray:
    """T = [[1,0,0,Tx],[0,1,0,Ty],[0,0,1,Tz],[0,0,0,1]]."""
    m = np.eye(4)
    m[:3, 3] = (tx, ty, tz)
    return m


def rotation_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]], dtype=np.float64)


def rotation_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]], dtype=np.float64)


def rotation_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=np.float64)


def scale(sx: float, sy: float | None = None, sz: float | None = None) -> np.ndarray:
    """S = diag(Sx, Sy, Sz, 1); one argument scales uniformly."""
    sy = sx if sy is None else sy
    sz = sx if sz is None else sz
    return np.diag([sx, sy, sz, 1.0])


def model_matrix(translate=(0.0, 0.0, 0.0), rotate=(0.0, 0.0, 0.0), scale_by=(1.0, 1.0, 1.0)) -> np.ndarray:
    """T · Rx · Ry · Rz · S: three.js's object matrix with its default Euler
    order 'XYZ' (``rotation.x`` = pitch, ``rotation.y`` = yaw)."""
    rx, ry, rz = rotate
    return translation(*translate) @ rotation_x(rx) @ rotation_y(ry) @ rotation_z(rz) @ scale(*scale_by)


def _cross(a, b) -> np.ndarray:
    """``np.cross`` of two 3-vectors, the same numbers without its axis
    handling (a tenth of the time: it ran thrice per frame)."""
    a0, a1, a2 = (float(v) for v in a)
    b0, b1, b2 = (float(v) for v in b)
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """View matrix of a camera at ``eye`` looking at ``target``: the inverse of
    the camera's placement, so the world moves around a fixed camera."""
    eye = np.asarray(eye, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    up = np.asarray(up, dtype=np.float64)
    z = eye - target
    norm = np.linalg.norm(z)
    if norm == 0:
        raise ValueError("look_at: eye and target are the same point")
    z /= norm
    x = _cross(up, z)
    if np.linalg.norm(x) < 1e-12:                 # looking straight along `up`
        x = _cross((0.0, 0.0, 1.0) if abs(z[2]) < 0.9 else (1.0, 0.0, 0.0), z)
    x /= np.linalg.norm(x)
    y = _cross(z, x)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = x, y, z
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def frustum(l: float, r: float, b: float, t: float, n: float, f: float) -> np.ndarray:
    """The thesis's perspective projection of the frustum (l, r, b, t, n, f)."""
    return np.array([
        [2 * n / (r - l), 0, (r + l) / (r - l), 0],
        [0, 2 * n / (t - b), (t + b) / (t - b), 0],
        [0, 0, -(f + n) / (f - n), -2 * f * n / (f - n)],
        [0, 0, -1, 0],
    ], dtype=np.float64)


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """Symmetric frustum of a vertical field of view in degrees (three.js's
    ``PerspectiveCamera(fov, aspect, near, far)``)."""
    top = near * math.tan(math.radians(fov_y_deg) / 2.0)
    right = top * aspect
    return frustum(-right, right, -top, top, near, far)


def orthographic(l: float, r: float, b: float, t: float, n: float, f: float) -> np.ndarray:
    """The thesis's orthographic projection."""
    return np.array([
        [2 / (r - l), 0, 0, -(r + l) / (r - l)],
        [0, 2 / (t - b), 0, -(t + b) / (t - b)],
        [0, 0, -2 / (f - n), -(f + n) / (f - n)],
        [0, 0, 0, 1],
    ], dtype=np.float64)


def normal_matrix(model_view: np.ndarray) -> np.ndarray:
    """3x3 inverse transpose of the model-view matrix's upper-left block
    (three.js ``normalMatrix``); normals stay perpendicular under any scale."""
    return np.linalg.inv(np.asarray(model_view, dtype=np.float64)[:3, :3]).T


@dataclass(frozen=True)
class Camera:
    """A perspective camera; ``view`` and ``projection(aspect)`` give its matrices."""

    position: tuple[float, float, float]
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov: float = 45.0                     # vertical, degrees
    near: float = 1.0
    far: float = 10000.0
    #: how the camera was chosen, for a camera read back from a file (``toonshade.camera_json``):
    #: 'fit' or 'thesis' draw as that named camera did (model matrix, the styles' framing); None: custom
    framing: str | None = None

    @property
    def view(self) -> np.ndarray:
        return look_at(self.position, self.target, self.up)

    def projection(self, aspect: float) -> np.ndarray:
        return perspective(self.fov, aspect, self.near, self.far)


#: The thesis application's camera: 45°, near 1, far 10000, at (0, 1, 2.5) looking at the origin.
THESIS_CAMERA = Camera(position=(0.0, 1.0, 2.5))


def thesis_camera(mesh=None, aspect: float = 1.0, model=None) -> Camera:
    """The thesis's scene camera; the model is drawn as stored (no re-centring)."""
    return THESIS_CAMERA


#: The largest model (bounding-sphere radius) the cameras frame: their matrices
#: (distance, near, far ~ 4x the radius) and GL's 32-bit arithmetic must stay finite.
MAX_EXTENT = 1e36


class CameraError(ToonshadeError, ValueError):
    """A model cannot be framed (coordinates too large for 32-bit GL)."""


def check_extent(mesh, source: str | None = None) -> None:
    """Refuse a mesh too large to frame, naming ``source`` (its file) or its name."""
    _, radius = mesh.bounding_sphere()
    if not (math.isfinite(radius) and radius <= MAX_EXTENT):
        what = source or f"model {mesh.name!r}" if (source or mesh.name) else "the model"
        raise CameraError(f"{what}: coordinates span {radius:.3g} units, too large to render with "
                          f"32-bit GL (at most {MAX_EXTENT:.0e})")


def fit_camera(mesh, aspect: float = 1.0, model=None, fov: float = 45.0, direction=(0.0, 1.0, 2.5),
               fill: float | None = None) -> Camera:
    """The camera of a still: it looks from ``direction`` (by default the
    thesis camera's, so both framings show the model from the same side) and
    centres the model's projected bounds, which fill :data:`FIT_FILL` of the
    limiting side (:func:`frame_points` on the model's convex hull, turned by
    ``model``, the 4x4 model matrix of the frame)."""
    check_extent(mesh)
    fill = FIT_FILL if fill is None else fill
    points = np.asarray(mesh.hull_points(), dtype=np.float64)
    if model is not None:
        m = np.asarray(model, dtype=np.float64)
        points = points @ m[:3, :3].T + m[:3, 3]
    return frame_points(points, aspect, fov, direction, fill)


def sphere_camera(mesh, aspect: float = 1.0, model=None, fov: float = 45.0, direction=(0.0, 1.0, 2.5),
                  fill: float | None = None) -> Camera:
    """The camera of a turntable: the bounding sphere fills :data:`FIT_FILL`
    of the limiting side, so the scale stays put while the model turns about
    the sphere's centre (``model`` is not needed: the sphere does not turn)."""
    check_extent(mesh)
    centre, radius = mesh.bounding_sphere()
    return frame_sphere(centre, radius, aspect, fov, direction, FIT_FILL if fill is None else fill)


#: The share of the limiting side of the image that the fit camera fills with
#: the model (its projected bounds for a still, its bounding sphere for a turntable).
FIT_FILL = 0.85


def _view_basis(direction, up=(0.0, 1.0, 0.0)):
    z = np.asarray(direction, dtype=np.float64)
    z = z / np.linalg.norm(z)
    x = _cross(up, z)
    if np.linalg.norm(x) < 1e-12:
        x = _cross((0.0, 0.0, 1.0) if abs(z[2]) < 0.9 else (1.0, 0.0, 0.0), z)
    x /= np.linalg.norm(x)
    return x, _cross(z, x), z


def column_bounds(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(p.min(axis=0), p.max(axis=0))`` of an (N, k) array, a column at a
    time: the same numbers in a tenth of the time (a reduction across the
    rows of a C-ordered array strides through memory)."""
    cols = [p[:, k] for k in range(p.shape[1])]
    return np.array([c.min() for c in cols]), np.array([c.max() for c in cols])


def frame_sphere(centre, radius: float, aspect: float = 1.0, fov: float = 45.0,
                 direction=(0.0, 1.0, 2.5), fill: float = FIT_FILL) -> Camera:
    """A camera looking at ``centre`` from ``direction`` whose view the sphere
    fills to ``fill`` of the limiting side: the same scale at every turn of a
    turntable, and nothing inside the sphere is ever cut."""
    centre = np.asarray(centre, dtype=np.float64)
    radius = float(radius)
    half_v = math.radians(fov) / 2.0
    half = min(half_v, math.atan(math.tan(half_v) * aspect))
    distance = radius / math.sin(math.atan(fill * math.tan(half)))
    _, _, z = _view_basis(direction)
    eye = centre + z * distance
    near = max(distance - radius * 1.05, distance * 1e-3)
    far = distance + radius * 1.05
    return Camera(position=tuple(eye), target=tuple(centre), fov=fov, near=near, far=far)


def frame_points(points, aspect: float = 1.0, fov: float = 45.0, direction=(0.0, 1.0, 2.5),
                 fill: float = FIT_FILL) -> Camera:
    """A camera looking along ``-direction`` whose image the points' projected
    bounds fill to ``fill`` of the limiting side, centred on both axes.

    Exact, for perspective: a point at (x, z) in the camera's axes stays
    within ``±fill`` of the image across when the eye (e, d) satisfies
    ``|x - e| <= fill·tan(half fov)·(d - z)``, linear in (e, d); the nearest
    eye that keeps every point inside is where the two extreme constraints
    meet, which also centres that side. The other side is centred at that
    distance (a bisection: its offset is monotone in the eye's shift).
    Near and far hug the points' depths.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    x, y, z = _view_basis(direction)
    lo, hi = column_bounds(p)
    centre = (lo + hi) / 2.0
    local = p - centre
    px, py, pz = local @ x, local @ y, local @ z          # camera axes, centre at the origin
    lx, ly, lz = local[:, 0], local[:, 1], local[:, 2]
    radius = max(float(np.sqrt((lx * lx + ly * ly + lz * lz).max())), 1e-12)
    tan_v = math.tan(math.radians(fov) / 2.0)
    spans = []
    for q, t in ((px, tan_v * aspect), (py, tan_v)):
        ft = fill * t
        a, b = float((q / ft + pz).max()), float((-q / ft + pz).max())
        spans.append(((a + b) / 2.0, q))
    d = max(spans[0][0], spans[1][0], float(pz.max()) + radius * 1e-3)
    depth = d - pz                                        # > 0: every point in front of the eye

    ex, ey = _centre_offset(px, depth), _centre_offset(py, depth)
    eye = centre + x * ex + y * ey + z * d
    near = max(float(depth.min()) * 0.98, float(depth.max()) * 1e-4)
    far = float(depth.max()) * 1.02
    return Camera(position=tuple(eye), target=tuple(eye - z * d), fov=fov, near=near, far=far)

def _centre_offset(q: np.ndarray, depth: np.ndarray) -> float:
    """The eye's shift e along one image axis that centres points at offsets
    ``q`` and depths ``depth``: the root of f(e) = max s + min s with
    s = (q - e) / depth, which falls as e grows. f is linear while the same
    two points are the extremes, so each step jumps to the root of that
    piece, (q_i/d_i + q_j/d_j) / (1/d_i + 1/d_j), kept inside a bracket that
    every step shrinks (halved when the jump leaves it): exact, in a few
    steps instead of a 60-step bisection."""
    inv = 1.0 / depth
    qi = q * inv
    lo, hi = float(q.min()), float(q.max())                 # f(lo) >= 0 >= f(hi)
    e = (lo + hi) / 2.0
    for _ in range(200):
        s = qi - e * inv
        i, j = int(s.argmax()), int(s.argmin())
        if s[i] + s[j] > 0:
            lo = e
        else:
            hi = e
        root = float((qi[i] + qi[j]) / (inv[i] + inv[j]))
        step = root if lo <= root <= hi else (lo + hi) / 2.0
        if step == e or not lo < hi:
            break
        e = step
    return e


def project(points, mvp) -> np.ndarray | None:
    """Normalised device coordinates (n, 3) of world points through the 4x4
    ``mvp``, or None when one of them is at or behind the camera plane."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    m = np.asarray(mvp, dtype=np.float64)
    clip = p @ m[:3, :3].T + m[:3, 3]
    w = p @ m[3, :3] + m[3, 3]
    if (w <= 1e-6).any():
        return None
    return clip / w[:, None]


def screen_bounds(ndc, size: tuple[int, int], margin: int = 0) -> tuple[int, int, int, int] | None:
    """(x, y, width, height) in pixels of an image of ``size`` (y up, as GL's
    scissor) of the points' projected box (``ndc`` from :func:`project`, None:
    they reach behind the camera, so None: everywhere), grown by ``margin``
    pixels and clipped to the image; (0, 0, 0, 0) when it misses the image."""
    if ndc is None:
        return None
    ndc = np.asarray(ndc)
    w, h = size
    x0 = max(int(np.floor((ndc[:, 0].min() + 1) * 0.5 * w)) - margin, 0)
    x1 = min(int(np.ceil((ndc[:, 0].max() + 1) * 0.5 * w)) + margin, w)
    y0 = max(int(np.floor((ndc[:, 1].min() + 1) * 0.5 * h)) - margin, 0)
    y1 = min(int(np.ceil((ndc[:, 1].max() + 1) * 0.5 * h)) + margin, h)
    if x1 <= x0 or y1 <= y0:
        return (0, 0, 0, 0)
    return (x0, y0, x1 - x0, y1 - y0)


class FramingWarning(UserWarning):
    """The model is not (or hardly) in the picture of the camera asked for."""


#: below this share of the image the model is said to be too small to see
MIN_COVERAGE = 0.01


def framing_problem(points, mvp) -> str | None:
    """What is wrong with a view of ``points`` (the model's hull, world space)
    through the 4x4 ``mvp``, or None: 'outside' (nothing in the view),
    'inside' (the camera is inside or in front of part of the model), or
    'small' (the projected bounds cover under :data:`MIN_COVERAGE` of it) or
    'cut' (they run past the image's edge)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    m = np.asarray(mvp, dtype=np.float64)
    clip = p @ m[:, :3].T + m[:, 3]
    w = clip[:, 3]
    front = w > 1e-12
    if not front.any():
        return "outside"
    ndc = clip[front, :3] / w[front, None]
    lo, hi = column_bounds(ndc)
    if (lo[:2] > 1).any() or (hi[:2] < -1).any() or lo[2] > 1:
        return "outside"
    if not front.all() or lo[2] < -1:
        return "inside"
    area = float(np.prod(np.clip(hi[:2], -1, 1) - np.clip(lo[:2], -1, 1))) / 4.0
    if area < MIN_COVERAGE:
        return "small"
    if (lo[:2] < -1.05).any() or (hi[:2] > 1.05).any():
        return "cut"
    return None


FRAMING_ADVICE = {
    "outside": "the model lies outside the view of the {camera} camera: nothing of it is drawn",
    "inside": "the {camera} camera is inside the model or too close to it",
    "small": "the model covers under 1% of the image with the {camera} camera",
    "cut": "the model is cut off at the image's edge by the {camera} camera",
}


#: camera name -> factory(mesh, aspect, model) -> Camera
CAMERAS = {"thesis": thesis_camera, "fit": fit_camera, "sphere": sphere_camera}
