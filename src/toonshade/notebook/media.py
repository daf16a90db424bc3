"""Pictures and animations that display themselves in Jupyter.

:class:`Image` wraps one rendered (H, W, 4) uint8 RGBA array: ``_repr_png_``
(the notebook shows it), ``.save(path)``, ``np.asarray(image)``.
:class:`Animation` wraps turntable frames: ``_repr_html_`` is a looping,
muted, autoplaying ``<video>`` with an MP4 (H.264, yuv420p) data URL, or an
``<img>`` with an animated WebP data URL (transparent frames, or
``format="webp"``).
"""
from __future__ import annotations

import base64
import html
import io
import os
import tempfile
from pathlib import Path

import numpy as np

from ..image import _as_rgba, save_png
from ..image import png_bytes as image_png_bytes

ANIMATION_FORMATS = ("mp4", "webp")


def png_bytes(array: np.ndarray) -> bytes:
    """An RGBA / RGB / grey uint8 array as PNG file bytes (alpha kept), by the
    one PNG writer (:func:`toonshade.image.png_bytes`)."""
    return image_png_bytes(_as_rgba(array))


def data_url(mimetype: str, data: bytes) -> str:
    return f"data:{mimetype};base64,{base64.b64encode(data).decode('ascii')}"


class Image:
    """One rendered picture: shows itself in a notebook (PNG), ``.save(path)``,
    and is still the array (``np.asarray(image)``, ``image.array``)."""

    def __init__(self, array: np.ndarray):
        array = _as_rgba(array)
        array = np.array(array, copy=True)            # ours: later renders cannot change it
        array.setflags(write=False)
        self._array = array
        self._png: bytes | None = None

    @property
    def array(self) -> np.ndarray:
        """The (H, W, 4) uint8 RGBA pixels (read-only), row 0 = top."""
        return self._array

    @property
    def width(self) -> int:
        return self._array.shape[1]

    @property
    def height(self) -> int:
        return self._array.shape[0]

    @property
    def shape(self) -> tuple[int, ...]:
        return self._array.shape

    def __array__(self, dtype=None, copy=None):
        if dtype is None and not copy:
            return self._array
        return np.array(self._array, dtype=dtype, copy=True)

    def png(self) -> bytes:
        """The PNG file bytes (encoded once)."""
        if self._png is None:
            self._png = png_bytes(self._array)
        return self._png

    def _repr_png_(self) -> bytes:
        return self.png()

    def data_url(self) -> str:
        return data_url("image/png", self.png())

    def save(self, path: str | os.PathLike) -> Path:
        """Write the picture: PNG (alpha kept) for ``.png`` or no known suffix,
        otherwise the format Pillow gives the suffix (``.jpg``, ``.webp``...).
        Returns the path."""
        path = Path(path)
        if path.suffix.lower() in ("", ".png"):
            return save_png(self._array, path)
        from PIL import Image as PILImage
        img = PILImage.fromarray(self._array)
        if path.suffix.lower() in (".jpg", ".jpeg", ".bmp"):
            img = img.convert("RGB")
        path.parent.mkdir(parents=True, exist_ok=True)
        img.save(path)
        return path

    def __repr__(self) -> str:
        return f"<toonshade.Image {self.width}x{self.height} RGBA>"


class Animation:
    """Turntable frames that show themselves as an inline looping video.

    ``format``: ``"mp4"`` (H.264 in yuv420p, what every browser plays; not for
    transparent frames), ``"webp"`` (animated WebP, alpha kept) or ``"auto"``
    (WebP when ``transparent``, else MP4). ``frames`` are kept, so
    ``animation[k]`` is an :class:`Image` and ``.save(path)`` writes any
    format of :mod:`toonshade.export` (GIF, MP4, WebM, APNG, PNG frames)."""

    def __init__(self, frames, fps: float = 30, *, transparent: bool = False, format: str = "auto"):
        from ..export import check_fps
        self.frames = [np.array(_as_rgba(f), copy=True) for f in frames]
        if not self.frames:
            raise ValueError("an animation needs at least one frame")
        if len({f.shape for f in self.frames}) != 1:
            raise ValueError("all frames of an animation must have the same size")
        self.fps = check_fps(fps)
        self.transparent = bool(transparent)
        if format == "auto":
            format = "webp" if self.transparent else "mp4"
        if format not in ANIMATION_FORMATS:
            raise ValueError(f"animation format must be one of auto, {', '.join(ANIMATION_FORMATS)}, not {format!r}")
        if format == "mp4" and self.transparent:
            raise ValueError("MP4 (H.264) cannot store transparency; use format='webp'")
        self.format = format
        self._data: bytes | None = None

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, k: int) -> Image:
        return Image(self.frames[k])

    @property
    def width(self) -> int:
        return self.frames[0].shape[1]

    @property
    def height(self) -> int:
        return self.frames[0].shape[0]

    @property
    def mimetype(self) -> str:
        return "video/mp4" if self.format == "mp4" else "image/webp"

    def data(self) -> bytes:
        """The encoded file (MP4 or WebP bytes), encoded once."""
        if self._data is None:
            self._data = self._encode_mp4() if self.format == "mp4" else self._encode_webp()
        return self._data

    def _encode_mp4(self) -> bytes:
        from ..export import write_frames
        with tempfile.TemporaryDirectory(prefix="toonshade-anim-") as tmp:
            target = Path(tmp) / "animation.mp4"
            write_frames(target, self.frames, fps=self.fps, transparent=False, quality=20)
            return target.read_bytes()

    def _encode_webp(self) -> bytes:
        from PIL import Image as PILImage
        mode = "RGBA" if self.transparent else "RGB"
        images = [PILImage.fromarray(f if self.transparent else np.ascontiguousarray(f[:, :, :3]), mode)
                  for f in self.frames]
        buf = io.BytesIO()
        images[0].save(buf, "WEBP", save_all=True, append_images=images[1:], loop=0,
                       duration=max(1, round(1000 / self.fps)), quality=85, method=4)
        return buf.getvalue()

    def data_url(self) -> str:
        return data_url(self.mimetype, self.data())

    def _repr_html_(self) -> str:
        url = self.data_url()
        label = html.escape(f"toonshade turntable, {len(self)} frames at {self.fps:g} fps")
        style = "max-width: 100%; height: auto;"
        if self.format == "mp4":
            return (f'<video autoplay loop muted playsinline width="{self.width}" height="{self.height}" '
                    f'style="{style}" title="{label}" src="{url}"></video>')
        return f'<img width="{self.width}" height="{self.height}" style="{style}" alt="{label}" src="{url}">'

    def save(self, path: str | os.PathLike) -> Path:
        """Write the frames with :func:`toonshade.export.write_frames` (the
        format follows the suffix: .gif, .mp4, .webm, .apng, a directory; .webp
        writes the animated WebP this animation shows)."""
        path = Path(path)
        if path.suffix.lower() == ".webp":
            data = self.data() if self.format == "webp" else Animation(
                self.frames, self.fps, transparent=self.transparent, format="webp").data()
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
            return path
        from ..export import write_frames
        write_frames(path, self.frames, fps=self.fps, transparent=self.transparent)
        return path

    def __repr__(self) -> str:
        return (f"<toonshade.Animation {len(self)} frames {self.width}x{self.height} "
                f"at {self.fps:g} fps ({self.format})>")
