"""The preview's view: orbit (drag), zoom (wheel), reset (double-click), turning (Animate)."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..camera import Camera, fit_camera

ANIMATE_RAD_PER_S = 1.0            # the thesis: 1 rad/s about the model's own vertical axis
DRAG_RAD_PER_PX = 0.01
ZOOM_PER_WHEEL_STEP = 1.1          # one wheel notch (deltaY 100)
ZOOM_RANGE = (0.2, 8.0)
PITCH_LIMIT = math.radians(89.0)


@dataclass
class View:
    yaw: float = 0.0
    pitch: float = 0.0
    zoom: float = 1.0
    animating: bool = False
    _spin_from: float = field(default=0.0, repr=False)      # clock time the turning started
    _spin_yaw: float = field(default=0.0, repr=False)       # yaw at that time
    _drag: tuple[float, float] | None = field(default=None, repr=False)

    def reset(self) -> None:
        self.yaw, self.pitch, self.zoom = 0.0, 0.0, 1.0
        self._spin_yaw, self._spin_from = 0.0, time.monotonic()

    # -- Animate: frame-rate independent, from the clock
    def start(self, now: float | None = None) -> None:
        now = time.monotonic() if now is None else now
        if not self.animating:
            self.animating, self._spin_from, self._spin_yaw = True, now, self.yaw

    def stop(self, now: float | None = None) -> None:
        if self.animating:
            self.yaw = self.current_yaw(now)
            self.animating = False

    def current_yaw(self, now: float | None = None) -> float:
        if not self.animating:
            return self.yaw
        now = time.monotonic() if now is None else now
        return self._spin_yaw + (now - self._spin_from) * ANIMATE_RAD_PER_S

    # -- mouse
    def press(self, x: float, y: float) -> None:
        self._drag = (x, y)

    def release(self) -> None:
        self._drag = None

    def drag(self, x: float, y: float, buttons: int) -> bool:
        """A mouse move; True when the view changed."""
        if not buttons & 1:
            self._drag = None
            return False
        if self._drag is None:
            self._drag = (x, y)
            return False
        dx, dy = x - self._drag[0], y - self._drag[1]
        self._drag = (x, y)
        if dx == 0 and dy == 0:
            return False
        if self.animating:
            self._spin_yaw += dx * DRAG_RAD_PER_PX
        else:
            self.yaw += dx * DRAG_RAD_PER_PX
        self.pitch = float(np.clip(self.pitch + dy * DRAG_RAD_PER_PX, -PITCH_LIMIT, PITCH_LIMIT))
        return True

    def wheel(self, delta_y: float) -> None:
        steps = max(-10.0, min(10.0, delta_y / 100.0))
        self.zoom = float(np.clip(self.zoom * ZOOM_PER_WHEEL_STEP ** (-steps), *ZOOM_RANGE))

    def camera(self, mesh, aspect: float) -> Camera:
        """See :meth:`camera_for`; ``mesh`` is a Mesh or a :class:`Bounds`."""
        return self.camera_for(mesh if isinstance(mesh, Bounds) else Bounds(mesh), aspect)

    def camera_for(self, bounds: "Bounds", aspect: float) -> Camera:
        """The framing camera (the model's bounding sphere fills the view), moved in by ``zoom``.

        Near and far are the thesis camera's (1 and 10000) where the model
        allows: the thesis shader finds edges in 8-bit depth with a fixed
        threshold, which a tight depth range would turn into black bands.
        """
        base = fit_camera(bounds, aspect)
        target = np.asarray(base.target)
        offset = (np.asarray(base.position) - target) / self.zoom
        distance = float(np.linalg.norm(offset))
        radius = float(bounds.sphere[1])
        near = min(1.0, max(distance - radius * 1.05, distance * 1e-3))
        return replace(base, position=tuple(target + offset), near=near, far=max(10000.0, distance + radius * 2))


class Bounds:
    """A mesh's bounding sphere, computed once (it sorts every index): what framing needs of a model."""

    def __init__(self, mesh) -> None:
        self.sphere = mesh.bounding_sphere()

    def bounding_sphere(self):
        return self.sphere
