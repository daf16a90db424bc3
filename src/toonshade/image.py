"""Images as numpy arrays: (H, W, 4) uint8 RGBA, row 0 = top."""
from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

import numpy as np

from .errors import ToonshadeError, write_atomic


class ImageError(ToonshadeError, OSError):
    """An image could not be written."""


def _as_rgba(img: np.ndarray) -> np.ndarray:
    img = np.asarray(img)
    if img.dtype != np.uint8:
        raise TypeError(f"images are uint8 arrays, not {img.dtype}")
    if img.ndim == 2:
        img = img[:, :, None]
    if img.ndim != 3 or img.shape[2] not in (1, 3, 4):
        raise ValueError(f"expected an (H, W, 4) RGBA image, got shape {img.shape}")
    return img


def save_png(img: np.ndarray, path: str | os.PathLike, level: int | None = None, filter: str = "auto") -> Path:
    """Write an image as PNG (:func:`png_bytes`: RGBA, RGB, grey with or
    without alpha, uint8, or 16-bit grey; zlib ``level`` 0-9, default
    :data:`PNG_LEVEL`; row ``filter``), alpha kept; creates the folder.
    Written to a temporary file first and renamed, so a failed write leaves
    no half-written PNG behind. Returns the path. Every front-end writes its
    PNGs through this one writer (the API, the CLI, frame folders, the
    batch, notebooks, the studio's exports)."""
    img = np.asarray(img)
    if img.dtype not in (np.uint8, np.uint16):
        raise TypeError(f"images are uint8 arrays, not {img.dtype}")
    path = Path(path)
    data = png_bytes(img, level, filter)
    return write_atomic(path, lambda f: f.write(data), ImageError)


#: PNG row filters :func:`png_bytes` writes (every row the same one).
PNG_FILTERS = {"none": 0, "sub": 1, "up": 2}

#: The zlib level every PNG is written at unless a caller asks for another:
#: level 1 is the fast one (through ISA-L, :func:`deflate`); the pixels are
#: the same at every level, only the size and the time change.
PNG_LEVEL = 1

_COLOR_TYPES = {1: 0, 2: 4, 3: 2, 4: 6}       # channels -> PNG colour type (grey, grey+alpha, RGB, RGBA)
_AUTO_STRIPS = 8                             # "auto" tries each filter on this many strips of rows


# ISA-L's zlib-compatible deflate (the ``isal`` package): at level 1 several
# times zlib's speed on toon frames (bench/png.py), files about as small; None
# where it has no wheel (zlib does it)
try:
    from isal import isal_zlib as _ISAL
except ImportError:
    _ISAL = None


def deflate(data, level: int) -> bytes:
    """zlib-format deflate of ``data`` at ``level`` 0-9: level 1 (fast) through
    ISA-L where it is installed (its level 1), the rest through zlib. The same
    data and level give the same bytes on one machine."""
    if level == 1 and _ISAL is not None:
        return _ISAL.compress(data, 1)
    return zlib.compress(data, level)


def _chunk(kind: bytes, data) -> bytes:
    return struct.pack(">I", len(data)) + kind + bytes(data) + struct.pack(">I", zlib.crc32(data, zlib.crc32(kind)))


def _filtered(rows: np.ndarray, code: int, bpp: int) -> np.ndarray:
    """PNG scanlines of ``rows`` (h, bytes): each row's filter byte ``code``, then the row filtered."""
    raw = np.empty((rows.shape[0], rows.shape[1] + 1), np.uint8)
    raw[:, 0] = code
    if code == 0:
        raw[:, 1:] = rows
    elif code == 1:
        raw[:, 1:1 + bpp] = rows[:, :bpp]
        np.subtract(rows[:, bpp:], rows[:, :-bpp], out=raw[:, 1 + bpp:])      # modulo 256, as PNG's filters
    else:
        raw[0, 1:] = rows[0]
        np.subtract(rows[1:], rows[:-1], out=raw[1:, 1:])
    return raw


def _auto_filter(rows: np.ndarray, bpp: int, level: int) -> int:
    """The filter ("none" or "up") whose deflate of a sample of ``rows`` (a
    few strips spread over the image, about an eighth of it) is shorter:
    flat toon colour compresses best unfiltered, gradients (diffuse shading,
    Gooch tones) as differences from the row above; neither wins on every
    style. Ties go to "none"."""
    h = rows.shape[0]
    band = max(1, h // (8 * _AUTO_STRIPS))
    if h <= 2 * band * _AUTO_STRIPS:
        sample = rows
    else:
        starts = np.linspace(0, h - band, _AUTO_STRIPS).astype(np.int64)
        sample = rows[(starts[:, None] + np.arange(band)).reshape(-1)]
    sizes = [len(deflate(_filtered(sample, PNG_FILTERS[f], bpp), level)) for f in ("none", "up")]
    return PNG_FILTERS["up"] if sizes[1] < sizes[0] else PNG_FILTERS["none"]


def png_bytes(array: np.ndarray, level: int | None = None, filter: str = "auto") -> bytes:
    """A PNG of ``array``: uint8 (h, w) grey, (h, w, 2) grey+alpha, (h, w, 3)
    RGB, (h, w, 4) RGBA, or uint16 (h, w) 16-bit grey; zlib ``level`` 0-9
    (None: :data:`PNG_LEVEL`), one row ``filter`` for every row: "none"
    (flat colour), "sub", "up" (gradients, e.g. depth and normals), or
    "auto" (the shorter of "none" and "up" on a sample of the rows).
    Pillow instead tries all five filters on every row, which costs more
    than the deflate itself at level 1 (bench/png.py). The same array,
    level and filter give the same bytes."""
    level = PNG_LEVEL if level is None else level
    if not isinstance(level, (int, np.integer)) or isinstance(level, bool) or not 0 <= level <= 9:
        raise ValueError(f"png_bytes: level {level!r}: an integer 0 to 9")
    if filter != "auto" and filter not in PNG_FILTERS:
        raise ValueError(f"png_bytes: filter {filter!r}: one of auto, {', '.join(PNG_FILTERS)}")
    a = np.asarray(array)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in _COLOR_TYPES or a.dtype not in (np.uint8, np.uint16):
        raise ValueError(f"png_bytes: an (h, w[, 1-4]) uint8 or (h, w) uint16 array, not {a.dtype} {a.shape}")
    if a.dtype == np.uint16 and a.shape[2] != 1:
        raise ValueError("png_bytes: uint16 is written as grey only (h, w)")
    h, w, c = a.shape
    if h < 1 or w < 1:
        raise ValueError(f"png_bytes: an empty image ({w}x{h})")
    depth = 16 if a.dtype == np.uint16 else 8
    rows = np.ascontiguousarray(a, dtype=">u2" if depth == 16 else np.uint8).view(np.uint8).reshape(h, -1)
    bpp = c * depth // 8                                      # bytes per pixel: what "sub" looks back by
    code = _auto_filter(rows, bpp, level) if filter == "auto" else PNG_FILTERS[filter]
    header = struct.pack(">IIBBBBB", w, h, depth, _COLOR_TYPES[c], 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header) + _chunk(b"IDAT", deflate(_filtered(rows, code, bpp), level))
            + _chunk(b"IEND", b""))


def load_png(path: str | os.PathLike) -> np.ndarray:
    """Read an image file as (H, W, 4) uint8 RGBA."""
    from PIL import Image
    with Image.open(path) as im:
        return np.asarray(im.convert("RGBA"))


def downsample(img: np.ndarray, factor: int, rows_per_strip: int = 128) -> np.ndarray:
    """Box-filter an RGBA image by an integer factor (supersampling), averaging
    in premultiplied alpha so transparent backgrounds leave no fringe. Works
    in strips of output rows, so huge images need little extra memory."""
    if factor == 1:
        return img
    h, w = img.shape[0] // factor, img.shape[1] // factor
    out = np.empty((h, w, 4), dtype=np.uint8)
    for y0 in range(0, h, rows_per_strip):
        y1 = min(h, y0 + rows_per_strip)
        a = img[y0 * factor:y1 * factor, :w * factor].astype(np.float32)
        a = a.reshape(y1 - y0, factor, w, factor, 4)
        alpha = a[..., 3:4] * (1.0 / 255.0)
        premul = (a[..., :3] * alpha).mean(axis=(1, 3))
        mean_alpha = alpha.mean(axis=(1, 3))
        with np.errstate(invalid="ignore", divide="ignore"):
            rgb = np.where(mean_alpha > 0, premul / mean_alpha, a[..., :3].mean(axis=(1, 3)))
        strip = np.concatenate([rgb, mean_alpha * 255.0], axis=2)
        out[y0:y1] = np.clip(strip + 0.5, 0, 255).astype(np.uint8)
    return out


def difference(a: np.ndarray, b: np.ndarray, tolerance: int = 8) -> float:
    """Share of pixels (0..1) whose largest channel difference exceeds ``tolerance``."""
    if a.shape != b.shape:
        return 1.0
    diff = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=2)
    return float((diff > tolerance).mean())
