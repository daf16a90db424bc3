"""Looping GIF, written one frame at a time (Pillow's own GIF writer keeps
every frame until the end). Each frame gets its own adaptive palette
without dithering: toon images have few colours, which it keeps exact."""
from __future__ import annotations

import struct

import numpy as np
from PIL import GifImagePlugin, Image

from .base import ExportError, StreamWriter

MAX_FPS = 50.0      # GIF delays are whole 1/100 s; browsers slow down delays under 2/100 s


def exact_palette(rgb: np.ndarray, limit: int) -> tuple[np.ndarray, bytes] | None:
    """Palette indices and RGB palette holding the frame's colours exactly,
    or None when it has more than ``limit`` colours."""
    colours = Image.fromarray(rgb, "RGB").getcolors(limit)
    if colours is None:
        return None
    keys = np.array(sorted((r << 16) | (g << 8) | b for _, (r, g, b) in colours), np.uint32)
    packed = (rgb[..., 0].astype(np.uint32) << 16) | (rgb[..., 1].astype(np.uint32) << 8) | rgb[..., 2]
    indices = np.searchsorted(keys, packed).astype(np.uint8)
    palette = np.stack([keys >> 16, (keys >> 8) & 255, keys & 255], axis=1).astype(np.uint8)
    return indices, palette.tobytes()


def adaptive_palette(rgb: np.ndarray, size: int) -> tuple[np.ndarray, bytes]:
    """More colours than a GIF holds (supersampled edges): an adaptive octree
    palette of ``size`` colours, no dithering (dots would crawl from frame to frame)."""
    image = Image.fromarray(rgb, "RGB").quantize(size, method=Image.Quantize.FASTOCTREE,
                                                 dither=Image.Dither.NONE)
    return np.asarray(image), bytes(image.getpalette()[: 3 * size])


def palettize(frame: np.ndarray, transparent: bool) -> tuple[Image.Image, int | None]:
    """A "P" image of the frame and its transparent index (alpha < 128), if any.
    Toon frames of at most 256 colours (255 with transparency) keep them exactly."""
    rgb = frame[..., :3]
    clear = frame[..., 3] < 128 if transparent else None
    if clear is not None and clear.all():
        image = Image.new("P", (frame.shape[1], frame.shape[0]), 0)
        image.putpalette(bytes(3))
        return image, 0
    if clear is not None and clear.any():
        # give the clear pixels a colour already present, so they take no palette entry
        rgb = rgb.copy()
        rgb[clear] = rgb[~clear][0]
    size = 255 if transparent else 256
    indices, palette = exact_palette(np.ascontiguousarray(rgb), size) or \
        adaptive_palette(np.ascontiguousarray(rgb), size)
    if clear is not None:
        indices = indices.copy()
        indices[clear] = 255                            # opaque pixels use indices < 255
        palette = palette.ljust(256 * 3, b"\0")
    image = Image.fromarray(indices, "P")
    image.putpalette(palette)
    return image, 255 if clear is not None else None


class GifWriter(StreamWriter):
    suffix = ".gif"

    def __init__(self, target, fps, transparent=False, loop: int = 0):
        super().__init__(target, fps, transparent)
        if self.fps > MAX_FPS:
            raise ExportError(f"{self.target}: GIF plays at most {MAX_FPS:g} fps "
                              f"(delays are whole 1/100 s); got {self.fps:g}")
        if round(100 / self.fps) > 65535:
            raise ExportError(f"{self.target}: GIF frames last at most 655.35 s; "
                              f"{self.fps:g} fps is too slow")
        self.loop = int(loop)
        self._elapsed_cs = 0

    def _start(self, frame):
        self._open()
        width, height = self.size
        self._file.write(b"GIF89a" + struct.pack("<HHBBB", width, height, 0, 0, 0))
        # NETSCAPE2.0 application extension: loop count (0 = forever)
        self._file.write(b"!\xff\x0bNETSCAPE2.0\x03\x01" + struct.pack("<H", self.loop) + b"\x00")

    def _encode(self, frame):
        image, clear_index = palettize(frame, self.transparent)
        # whole 1/100 s delays whose running sum stays within 1/200 s of (k + 1) / fps
        end_cs = round(100 * (self.count + 1) / self.fps)
        delay = end_cs - self._elapsed_cs
        self._elapsed_cs = end_cs
        params = {"duration": delay * 10, "include_color_table": True, "interlace": 0,
                  "disposal": 2 if self.transparent else 1}
        if clear_index is not None:
            params["transparency"] = clear_index
        for chunk in GifImagePlugin.getdata(image, **params):
            self._file.write(chunk)

    def _finish(self):
        self._file.write(b";")
        self._close()

