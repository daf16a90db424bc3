"""The preview's view: orbit (drag), zoom (wheel), reset (double-click), turning or a clip (Animate).

A view is three numbers over the Renderer's own fit camera (the command line's
``--camera fit``): ``yaw`` and ``pitch`` turn the model, ``zoom`` dollies the
camera (``Renderer.render(..., camera="fit", yaw=, pitch=, zoom=)``); the
angles are in degrees, as ``Renderer.render`` takes them.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..animation import DEFAULT_SPEED as ANIMATE_DEG_PER_S   # the thesis's Animate, about the vertical axis

DRAG_DEG_PER_PX = 0.5              # a drag across a 720-pixel preview turns the model once
ZOOM_PER_WHEEL_STEP = 1.1          # one wheel notch (deltaY 100)
ZOOM_RANGE = (0.2, 8.0)
PITCH_LIMIT = 89.0                 # degrees: the view never flips over the pole


@dataclass
class View:
    yaw: float = 0.0
    pitch: float = 0.0
    zoom: float = 1.0
    animating: bool = False
    #: Animate plays the model's clip (its time from the clock) instead of turning the model
    clip: bool = False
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
        if not self.animating or self.clip:
            return self.yaw
        now = time.monotonic() if now is None else now
        return self._spin_yaw + (now - self._spin_from) * ANIMATE_DEG_PER_S

    def clip_time(self, start: float, length: float, now: float | None = None) -> float | None:
        """The time of a clip from ``start`` lasting ``length`` seconds that Animate shows now,
        looping; None when Animate is not playing a clip."""
        if not (self.animating and self.clip):
            return None
        now = time.monotonic() if now is None else now
        return start + ((now - self._spin_from) % length if length > 0 else 0.0)

    # -- mouse
    def press(self, x: float, y: float) -> None:
        self._drag = (x, y)

    def release(self) -> None:
        self._drag = None

    def drag(self, x: float, y: float, buttons: int) -> bool:
        """A mouse move; True when the view changed (numbers that are not finite are ignored)."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return False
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
        if self.animating and not self.clip:
            self._spin_yaw += dx * DRAG_DEG_PER_PX
        else:
            self.yaw += dx * DRAG_DEG_PER_PX
        self.pitch = float(np.clip(self.pitch + dy * DRAG_DEG_PER_PX, -PITCH_LIMIT, PITCH_LIMIT))
        return True

    def wheel(self, delta_y: float) -> None:
        if not math.isfinite(delta_y):
            return
        steps = max(-10.0, min(10.0, delta_y / 100.0))
        self.zoom = float(np.clip(self.zoom * ZOOM_PER_WHEEL_STEP ** (-steps), *ZOOM_RANGE))
