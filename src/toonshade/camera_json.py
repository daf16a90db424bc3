"""Cameras as data: the camera of a frame as JSON, and back.

A record (``camera_record``) states the camera completely, in both of the
conventions people read it in:

* ``opengl``: ``view`` (world -> camera; the camera looks down -z, +y up, +x
  right) and ``projection`` (camera -> clip; NDC x, y, z in -1..1, z = -1 at
  near), 4x4 row-major for column vectors (``p' = M @ p``), so
  ``ndc = (P @ V @ M @ p)[:3] / w``; pixel column ``(ndc_x + 1) / 2 * width``,
  row from the top ``(1 - ndc_y) / 2 * height``.
* ``opencv``: ``K`` (3x3 pixel intrinsics, square pixels, pixel centres at
  integer coordinates, so the image centre is ((w - 1) / 2, (h - 1) / 2)),
  ``R``, ``t`` and ``world_to_camera`` (camera looks down +z, +y down, +x
  right): ``uv = K @ (R @ p + t)`` then divide by the third component.

``model`` is the 4x4 model matrix the frame applied (the turn ``yaw``,
``pitch``, ``roll`` about the model's centre, or about its origin under the
thesis camera): the "world" of both conventions is the model after it, and
``object_to_camera`` (OpenCV) includes it. Floats are written with Python's
``repr``, which reads back to the same double, so a camera read back by
``camera_from_record`` draws the same pixels (``render --camera FILE``).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .camera import Camera, fit_camera
from .errors import ToonshadeError, read_text

FORMAT = "toonshade-camera"
VERSION = 1

#: OpenCV camera axes from OpenGL's: flip y and z
_GL_TO_CV = np.diag([1.0, -1.0, -1.0, 1.0])

CONVENTIONS = {
    "opengl": "view: world -> camera, camera looks down -z, +y up, +x right; projection: camera -> clip, "
              "NDC in [-1, 1]^3 (z = -1 at near); matrices row-major for column vectors (p' = M @ p)",
    "opencv": "world_to_camera = [R | t]: camera looks down +z, +y down, +x right; K: pixels, pixel centres at "
              "integer coordinates (image centre ((w-1)/2, (h-1)/2)); uv ~ K @ (R @ p + t)",
    "world": "the model after 'model' (object -> world): object_to_camera = world_to_camera @ model",
    "units": "lengths in the model's units (metres where the file is in metres); angles in degrees",
}


class CameraFileError(ToonshadeError, ValueError):
    """A camera file that cannot be read (names the file and the key)."""


def intrinsics(fov: float, width: int, height: int) -> np.ndarray:
    """The OpenCV K of a symmetric perspective camera of vertical ``fov`` degrees."""
    f = (height / 2.0) / math.tan(math.radians(fov) / 2.0)
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def camera_record(camera: Camera, width: int, height: int, model=None, *, yaw: float = 0.0, pitch: float = 0.0,
                  roll: float = 0.0) -> dict:
    """The camera of a frame as a JSON-ready dict (see the module doc);
    ``yaw``/``pitch``/``roll`` in degrees, as ``Renderer.render`` takes them."""
    model = np.eye(4) if model is None else np.asarray(model, dtype=np.float64)
    view = camera.view
    projection = camera.projection(width / height)
    cv = _GL_TO_CV @ view
    fov_x = math.degrees(2 * math.atan(math.tan(math.radians(camera.fov) / 2) * width / height))
    return {
        "format": FORMAT, "version": VERSION,
        "eye": [float(v) for v in camera.position],
        "target": [float(v) for v in camera.target],
        "up": [float(v) for v in camera.up],
        "fov_y": float(camera.fov), "fov_x": fov_x,
        "near": float(camera.near), "far": float(camera.far),
        "width": int(width), "height": int(height),
        "framing": camera.framing or "custom",
        "turn": {"yaw": float(yaw), "pitch": float(pitch), "roll": float(roll)},
        "model": model.tolist(),
        "opengl": {"view": view.tolist(), "projection": projection.tolist()},
        "opencv": {"K": intrinsics(camera.fov, width, height).tolist(), "R": cv[:3, :3].tolist(),
                   "t": cv[:3, 3].tolist(), "world_to_camera": cv.tolist(),
                   "object_to_camera": (cv @ model).tolist()},
        "conventions": CONVENTIONS,
    }


def _vector(record: dict, key: str, where: str, n: int = 3) -> tuple:
    value = record.get(key)
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise CameraFileError(f"{where}: '{key}' must be {n} numbers, not {value!r}") from None
    if len(out) != n or not all(math.isfinite(v) for v in out):
        raise CameraFileError(f"{where}: '{key}' must be {n} finite numbers, not {value!r}")
    return out


def _number(record: dict, key: str, where: str, default=None) -> float:
    value = record.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CameraFileError(f"{where}: '{key}' must be a finite number, not {value!r}")
    return float(value)


def camera_from_record(record, where: str = "camera") -> tuple[Camera, dict]:
    """(Camera, extras) from a record: ``eye`` and ``target`` are needed;
    ``up``, ``fov_y`` (or ``fov``), ``near``, ``far`` and ``framing`` are
    optional. ``extras``: ``size`` (w, h) or None, ``turn`` (yaw, pitch, roll
    in degrees) and ``name``. Raises CameraFileError naming ``where``."""
    if not isinstance(record, dict):
        raise CameraFileError(f"{where}: a camera is a JSON object, not {type(record).__name__}")
    if "eye" not in record:
        raise CameraFileError(f"{where}: missing 'eye'")
    eye = _vector(record, "eye", where)
    target = _vector(record, "target", where) if "target" in record else (0.0, 0.0, 0.0)
    up = _vector(record, "up", where) if "up" in record else (0.0, 1.0, 0.0)
    fov = _number(record, "fov_y" if "fov_y" in record else "fov", where, 45.0)
    near = _number(record, "near", where, 0.01)
    far = _number(record, "far", where, 1000.0)
    if not 0 < fov < 180:
        raise CameraFileError(f"{where}: 'fov_y' must be between 0 and 180 degrees, not {fov}")
    if not 0 < near < far:
        raise CameraFileError(f"{where}: need 0 < near < far, not near {near}, far {far}")
    if np.allclose(eye, target):
        raise CameraFileError(f"{where}: 'eye' and 'target' are the same point")
    framing = record.get("framing", "custom")
    if framing not in ("fit", "thesis", "custom"):
        raise CameraFileError(f"{where}: 'framing' must be fit, thesis or custom, not {framing!r}")
    size = None
    if "width" in record or "height" in record:
        w, h = record.get("width"), record.get("height")
        if not (isinstance(w, int) and isinstance(h, int) and w > 0 and h > 0):
            raise CameraFileError(f"{where}: 'width' and 'height' must be positive integers, not {w!r}, {h!r}")
        size = (w, h)
    turn = record.get("turn") or {}
    if not isinstance(turn, dict):
        raise CameraFileError(f"{where}: 'turn' must be an object with yaw, pitch, roll (degrees)")
    angles = tuple(_number(turn, k, f"{where}: turn", 0.0) for k in ("yaw", "pitch", "roll"))
    cam = Camera(position=eye, target=target, up=up, fov=fov, near=near, far=far,
                 framing=None if framing == "custom" else framing)
    return cam, {"size": size, "turn": angles, "name": record.get("name")}


def read_camera(path) -> tuple[Camera, dict]:
    """A camera file (one record) -> (Camera, extras)."""
    path = Path(path)
    return camera_from_record(_read_json(path), str(path))


def _read_json(path: Path):
    text = read_text(path, CameraFileError)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise CameraFileError(f"{path}: line {exc.lineno}, column {exc.colno}: {exc.msg}") from None


def read_cameras(path) -> list[tuple[str, Camera, dict]]:
    """A cameras file for ``batch --cameras``: a JSON list of records, an
    object of name -> record, one record, or JSONL (one record a line).
    Returns (name, Camera, extras) in order; names default to cam000, cam001..."""
    path = Path(path)
    records: list[tuple[str | None, object, str]] = []
    if path.suffix.lower() == ".jsonl":
        try:
            lines = path.read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError) as exc:
            raise CameraFileError(f"{path}: cannot read: {getattr(exc, 'strerror', None) or exc}") from None
        for i, line in enumerate(lines, 1):
            if line.strip():
                try:
                    records.append((None, json.loads(line), f"{path}: line {i}"))
                except json.JSONDecodeError as exc:
                    raise CameraFileError(f"{path}: line {i}, column {exc.colno}: {exc.msg}") from None
    else:
        data = _read_json(path)
        if isinstance(data, list):
            records = [(None, r, f"{path}: [{i}]") for i, r in enumerate(data)]
        elif isinstance(data, dict) and "eye" not in data:
            records = [(str(k), r, f"{path}: {k!r}") for k, r in data.items()]
        else:
            records = [(None, data, str(path))]
    if not records:
        raise CameraFileError(f"{path}: no cameras")
    out, seen = [], set()
    for i, (name, record, where) in enumerate(records):
        cam, extras = camera_from_record(record, where)
        name = name or extras.get("name") or f"cam{i:03d}"
        if not isinstance(name, str) or not name or "/" in name or name.startswith("."):
            raise CameraFileError(f"{where}: bad camera name {name!r}")
        if name in seen:
            raise CameraFileError(f"{where}: camera name {name!r} used twice")
        seen.add(name)
        out.append((name, cam, extras))
    return out


def write_camera(record: dict, path, inputs=()) -> Path:
    """Write a record as JSON, atomically (temp + rename); never onto one of
    ``inputs`` (the model) or what is not a plain file."""
    from .errors import write_atomic
    data = (json.dumps(record, indent=1) + "\n").encode("utf-8")
    return write_atomic(path, lambda f: f.write(data), CameraFileError, inputs=inputs)


def direction(azimuth: float, elevation: float) -> np.ndarray:
    """Unit vector from the target towards the eye: azimuth (degrees) about +y
    from +z (0: the front, 90: the model's +x side), elevation above the
    horizontal plane."""
    az, el = math.radians(azimuth), math.radians(elevation)
    return np.array([math.sin(az) * math.cos(el), math.sin(el), math.cos(az) * math.cos(el)])


class ViewCamera:
    """``--view AZIMUTH,ELEVATION[,DISTANCE]`` as a camera factory
    ``(mesh, aspect, model) -> Camera`` that ``Renderer.render(camera=)``
    takes: the fit camera from that direction (it frames the model as this
    frame shows it), or with ``distance`` the eye that far from the fit
    target along the direction (near and far hug the model)."""

    def __init__(self, azimuth: float, elevation: float, distance: float | None = None, fov: float = 45.0):
        values = (azimuth, elevation) + (() if distance is None else (distance,))
        if not all(math.isfinite(float(v)) for v in values):
            raise ValueError(f"view {values}: not finite numbers")
        if not -90 < elevation < 90:
            raise ValueError(f"view elevation {elevation}: must be between -90 and 90 degrees")
        if distance is not None and distance <= 0:
            raise ValueError(f"view distance {distance}: must be above 0")
        self.azimuth, self.elevation, self.distance, self.fov = float(azimuth), float(elevation), distance, fov

    def __call__(self, mesh, aspect: float, model) -> Camera:
        d = direction(self.azimuth, self.elevation)
        cam = fit_camera(mesh, aspect, model, fov=self.fov, direction=tuple(d))
        if self.distance is None:
            return cam
        target = np.asarray(cam.target)
        eye = target + d * float(self.distance)
        m = np.asarray(model, dtype=np.float64)
        pts = np.asarray(mesh.hull_points(), dtype=np.float64) @ m[:3, :3].T + m[:3, 3]
        depth = (eye - pts) @ d
        far = max(float(depth.max()) * 1.02, 1e-6)
        near = max(float(depth.min()) * 0.98, far * 1e-4)
        return Camera(position=tuple(eye), target=tuple(target), fov=self.fov, near=near, far=far)

    def spec(self) -> dict:
        return {"azimuth": self.azimuth, "elevation": self.elevation, "distance": self.distance}

    def __repr__(self) -> str:
        return f"ViewCamera({self.azimuth}, {self.elevation}, {self.distance})"


def parse_view(text: str) -> ViewCamera:
    """'AZ,EL[,DIST]' (degrees, model units) -> ViewCamera; ValueError says why not."""
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) not in (2, 3):
        raise ValueError(f"view {text!r} is not AZIMUTH,ELEVATION[,DISTANCE]")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise ValueError(f"view {text!r} is not AZIMUTH,ELEVATION[,DISTANCE] (numbers)") from None
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"view {text!r}: every number must be finite")
    from .camera import MAX_EXTENT
    if len(values) == 3 and not 0 < values[2] <= MAX_EXTENT:
        raise ValueError(f"view {text!r}: the distance must be above 0 and at most {MAX_EXTENT:.0e} "
                         "(32-bit GL)")
    return ViewCamera(*values)


__all__ = ["CONVENTIONS", "CameraFileError", "ViewCamera", "camera_from_record", "camera_record", "direction",
           "intrinsics", "parse_view", "read_camera", "read_cameras", "write_camera"]
