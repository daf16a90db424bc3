"""The thesis's "Animate" mode as a generator of frames: the model turns
about its own axis at ``speed`` degrees per second (the thesis's 1 rad/s:
57.3 degrees per second) independent of
the frame rate, or exactly ``turns`` full turns spread over the frames so
that the animation loops seamlessly.

Angles are in degrees, as everywhere in toonshade. Frame k shows the
model turned by ``360 * turns * k / N`` degrees (N frames; one
turn unless ``turns`` says), so frame N would be frame 0 and every turntable
loops; only when ``speed`` is given and the length is set by a frame count or
a duration does it turn by ``speed * k / fps`` degrees instead (the thesis's
Animate).
"""
from __future__ import annotations

import math
from typing import Iterator

import numpy as np

from .errors import ToonshadeError

# which render() angle turns the model about each of its axes
AXES = {"y": "yaw", "x": "pitch", "z": "roll"}


class AnimationError(ToonshadeError, ValueError):
    """Bad animation arguments (frame count, duration, fps, speed, turns, axis)."""


def _finite(name: str, value) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise AnimationError(f"{name} must be a number, not {value!r}") from None
    if not math.isfinite(number):
        raise AnimationError(f"{name} must be finite, not {value}")
    return number


def angle_key(axis: str) -> str:
    """The render() keyword that turns the model about ``axis``."""
    key = AXES.get(str(axis).lower())
    if key is None:
        raise AnimationError(f"axis must be one of {', '.join(AXES)}, not {axis!r}")
    return key


#: the turning speed (degrees per second: the thesis's Animate, 1 rad/s) that
#: sets the length of ``turns`` turns when nothing else does
DEFAULT_SPEED = math.degrees(1.0)


#: the most frames an animation may have (an hour at 30 fps): more is refused before any is drawn
MAX_FRAMES = 108_000


def frame_count(fps: float = 30, seconds: float | None = None, speed: float | None = None,
                turns: float | None = None, count: int | None = None) -> int:
    """How many frames an animation has: ``count``, or ``seconds * fps``, or
    (``turns`` alone) the frames that ``turns`` turns take at ``speed`` degrees/s
    (:data:`DEFAULT_SPEED` unless given). With none of them: one turn. At
    most :data:`MAX_FRAMES`."""
    n = _frame_count(fps, seconds, speed, turns, count)
    if n > MAX_FRAMES:
        raise AnimationError(f"{n:.3g} frames, more than the limit of {MAX_FRAMES:,}")
    return int(n)


def _frame_count(fps, seconds, speed, turns, count) -> float:
    fps = _finite("fps", fps)
    if fps <= 0:
        raise AnimationError(f"fps must be positive, not {fps:g}")
    speed = DEFAULT_SPEED if speed is None else _finite("speed", speed)
    if count is not None and seconds is not None:
        raise AnimationError("give either a frame count or a duration in seconds, not both")
    if count is not None:
        if isinstance(count, bool) or not float(count).is_integer():
            raise AnimationError(f"frame count must be a whole number, not {count!r}")
        if int(count) < 1:
            raise AnimationError(f"frame count must be at least 1, not {int(count)}")
        return int(count)
    if seconds is not None:
        seconds = _finite("seconds", seconds)
        n = seconds * fps
        if n > MAX_FRAMES:                              # (before rounding: it may be infinite)
            return n
        n = round(n)
        if n < 1:
            raise AnimationError(f"{seconds:g} s at {fps:g} fps is less than one frame")
        return n
    turns = 1.0 if turns is None else _finite("turns", turns)
    if turns == 0:
        raise AnimationError("turns must not be 0")
    if speed == 0:
        raise AnimationError("speed must not be 0 when the length comes from the number of turns")
    n = fps * 360.0 * abs(turns) / abs(speed)
    return n if n > MAX_FRAMES else max(1, round(n))


def angles(fps: float = 30, seconds: float | None = None, speed: float | None = None,
           turns: float | None = None, count: int | None = None) -> np.ndarray:
    """The angle of every frame, in degrees (float64)."""
    n = frame_count(fps, seconds, speed, turns, count)
    mode = _turns_mode(turns, seconds, count, speed)
    speed = DEFAULT_SPEED if speed is None else float(speed)
    return np.array([frame_angle(k, n, float(fps), speed, mode) for k in range(n)])


def _turns_mode(turns, seconds, count, speed=None):
    """Turns spread over the frames (a loop), or None for a constant ``speed``:
    only when a speed is given and the length comes from a count or a duration."""
    if turns is not None:
        turns = _finite("turns", turns)
        if turns == 0:
            raise AnimationError("turns must not be 0")
        return turns
    if speed is None or (seconds is None and count is None):
        return 1.0
    return None


def frame_angle(k: int, n: int, fps: float, speed: float, turns: float | None) -> float:
    """Angle of frame k of n in degrees: ``speed * k / fps``, or with
    ``turns`` (the direction of ``speed``) ``360 * turns * k / n``."""
    if turns is None:
        return speed * k / fps
    return math.copysign(1.0, speed) * (360.0 * turns * k / n)


def frames(renderer, mesh, style=None, seconds: float | None = None, fps: float = 30,
           speed: float | None = None, axis: str = "y", turns: float | None = None,
           count: int | None = None, **render_kwargs) -> Iterator[np.ndarray]:
    """Render the frames of a turntable one at a time (each an (H, W, 4) uint8
    RGBA array, as ``renderer.render`` gives). Arguments are checked now, not
    at the first frame. A ``yaw`` / ``pitch`` / ``roll`` in ``render_kwargs``
    for the turning axis is the starting angle; the others stay fixed.
    The fit camera of a turntable is the bounding sphere's (``camera="sphere"``),
    so the scale stays put while the model turns."""
    settings = frame_settings(style, seconds, fps, speed, axis, turns, count, **render_kwargs)
    return (renderer.render(mesh, **kw) for kw in settings)


def frame_settings(style=None, seconds: float | None = None, fps: float = 30, speed: float | None = None,
                   axis: str = "y", turns: float | None = None, count: int | None = None,
                   **render_kwargs) -> Iterator[dict]:
    """The ``render()`` keywords of every frame of a turntable (what
    :func:`frames` draws; SVG frames use the same): the angle of the turning
    axis and the turntable's camera. Arguments are checked now."""
    n = frame_count(fps, seconds, speed, turns, count)
    mode = _turns_mode(turns, seconds, count, speed)
    key = angle_key(axis)
    start = _finite(key, render_kwargs.pop(key, 0.0) or 0.0)
    fps, speed = float(fps), DEFAULT_SPEED if speed is None else float(speed)
    if style is not None:
        render_kwargs["style"] = style
    camera = render_kwargs.get("camera")
    if camera is None:
        from .styles import resolve_style
        style_name = "thesis" if render_kwargs.get("vertex_shader") is not None else _default_style()
        camera = resolve_style(render_kwargs.get("style") or style_name).default_camera
    if camera == "fit":
        render_kwargs["camera"] = "sphere"

    def generate() -> Iterator[dict]:
        for k in range(n):
            yield {**render_kwargs, key: start + frame_angle(k, n, fps, speed, mode)}

    return generate()


def _default_style() -> str:
    from .render import DEFAULT_STYLE
    return DEFAULT_STYLE


__all__ = ["AXES", "DEFAULT_SPEED", "frame_settings", "AnimationError", "angle_key", "angles", "frame_angle", "frame_count", "frames"]
