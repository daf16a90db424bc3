"""Looping animated PNG, written one frame at a time (Pillow's APNG writer
keeps every frame until the end). Each frame is a PNG of the one writer
(:func:`toonshade.image.png_bytes`);
its IDAT data becomes the frame's IDAT (frame 0) or fdAT chunks, and the
frame count in acTL is patched in when the file is closed."""
from __future__ import annotations

import struct
import zlib
from fractions import Fraction

from .base import StreamWriter

SIGNATURE = b"\x89PNG\r\n\x1a\n"


def chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_chunks(data: bytes):
    """(type, payload) of every chunk of a PNG file."""
    pos = len(SIGNATURE)
    while pos < len(data):
        (length,) = struct.unpack_from(">I", data, pos)
        kind = data[pos + 4: pos + 8]
        yield kind, data[pos + 8: pos + 8 + length]
        pos += 12 + length


def frame_delay(fps: float) -> tuple[int, int]:
    """Delay numerator and denominator (16 bits each) closest to 1/fps."""
    delay = Fraction(1 / fps).limit_denominator(65535)
    if delay.numerator > 65535:                     # slower than 1 frame per 65535 s
        return 65535, 1
    return delay.numerator, delay.denominator


class ApngWriter(StreamWriter):
    suffix = ".apng"
    writes_png = True

    def __init__(self, target, fps, transparent=False, loop: int = 0, png_level: int | None = None):
        super().__init__(target, fps, transparent)
        self.loop = int(loop)
        self.png_level = png_level
        self._actl_at = 0
        self._sequence = 0

    def _png(self, frame) -> bytes:
        from ..image import png_bytes
        return png_bytes(frame, self.png_level)

    def _start(self, frame):
        self._open()
        self._file.write(SIGNATURE)

    def _encode(self, frame):
        parts = list(png_chunks(self._png(frame)))
        if self.count == 0:
            ihdr = next(data for kind, data in parts if kind == b"IHDR")
            self._file.write(chunk(b"IHDR", ihdr))
            self._actl_at = self._file.tell()
            self._file.write(chunk(b"acTL", struct.pack(">II", 0, self.loop)))
        width, height = self.size
        numerator, denominator = frame_delay(self.fps)
        self._file.write(chunk(b"fcTL", struct.pack(
            ">IIIIIHHBB", self._sequence, width, height, 0, 0, numerator, denominator, 0, 0)))
        self._sequence += 1
        for kind, data in parts:
            if kind != b"IDAT":
                continue
            if self.count == 0:
                self._file.write(chunk(b"IDAT", data))
            else:
                self._file.write(chunk(b"fdAT", struct.pack(">I", self._sequence) + data))
                self._sequence += 1

    def _finish(self):
        self._file.write(chunk(b"IEND", b""))
        self._file.seek(self._actl_at)
        self._file.write(chunk(b"acTL", struct.pack(">II", self.count, self.loop)))
        self._close()

