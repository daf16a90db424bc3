"""Images as numpy arrays: (H, W, 4) uint8 RGBA, row 0 = top."""
from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

import numpy as np

from .errors import ToonshadeError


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


def save_png(img: np.ndarray, path: str | os.PathLike) -> Path:
    """Write an RGBA (or RGB / grey) uint8 image as PNG, alpha kept; creates
    the folder. Written to a temporary file first and renamed, so a failed
    write leaves no half-written PNG behind. Returns the path."""
    from PIL import Image
    img = _as_rgba(img)
    mode = {1: "L", 3: "RGB", 4: "RGBA"}[img.shape[2]]
    path = Path(path)
    pixels = np.ascontiguousarray(img if img.shape[2] != 1 else img[:, :, 0])
    _write_atomic(path, lambda tmp: Image.fromarray(pixels, mode).save(tmp, "PNG"))
    return path


def _write_atomic(path: Path, write) -> None:
    """``write(temporary path)`` beside ``path``, then renamed onto it; the
    folder is created; a failure removes the temporary file and is an
    :class:`ImageError` naming ``path``."""
    from .errors import check_replaceable
    check_replaceable(path, ImageError)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass
        raise ImageError(f"{path}: cannot write: {exc.strerror or exc}") from None


#: PNG row filters :func:`png_bytes` writes (every row the same one).
PNG_FILTERS = {"none": 0, "sub": 1, "up": 2}

_COLOR_TYPES = {1: 0, 2: 4, 3: 2, 4: 6}       # channels -> PNG colour type (grey, grey+alpha, RGB, RGBA)


# ISA-L's zlib-compatible deflate (the ``isal`` package): at level 1 about 4x
# zlib's speed on toon frames (512x512 RGBA: 2.5 ms against 9.3 ms on the 2-core
# benchmark VM), files a little smaller; None where it has no wheel (zlib does it)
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


def png_bytes(array: np.ndarray, level: int = 1, filter: str = "none") -> bytes:
    """A PNG of ``array``: uint8 (h, w) grey, (h, w, 2) grey+alpha, (h, w, 3)
    RGB, (h, w, 4) RGBA, or uint16 (h, w) 16-bit grey; zlib ``level`` 0-9,
    one row ``filter`` for every row ("none": flat colour, toon frames
    compress best so; "up": gradients, e.g. depth and normals). Pillow
    chooses a filter per row by trying all five, which costs more than
    deflate at level 1 (512x512 cel frame: 6.6 ms, zlib here 2.8 ms; files
    smaller; level 1 goes through ISA-L where installed, :func:`deflate`).
    The same array, level and filter give the same bytes."""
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
    code = PNG_FILTERS[filter]
    raw = np.empty((h, rows.shape[1] + 1), np.uint8)
    raw[:, 0] = code
    if code == 0:
        raw[:, 1:] = rows
    elif code == 1:
        raw[:, 1:1 + bpp] = rows[:, :bpp]
        np.subtract(rows[:, bpp:], rows[:, :-bpp], out=raw[:, 1 + bpp:])      # modulo 256, as PNG's filters
    else:
        raw[0, 1:] = rows[0]
        np.subtract(rows[1:], rows[:-1], out=raw[1:, 1:])
    header = struct.pack(">IIBBBBB", w, h, depth, _COLOR_TYPES[c], 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header) + _chunk(b"IDAT", deflate(raw, level))
            + _chunk(b"IEND", b""))


def save_array_png(array: np.ndarray, path, level: int = 6, filter: str = "none") -> None:
    """uint16 grey, uint8 grey, RGB or RGBA as PNG (:func:`png_bytes`: zlib
    ``level`` 0-9, row ``filter``), atomically (:func:`_write_atomic`)."""
    data = png_bytes(array, level, filter)
    _write_atomic(Path(path), lambda tmp: tmp.write_bytes(data))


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
