"""Images as numpy arrays: (H, W, 4) uint8 RGBA, row 0 = top."""
from __future__ import annotations

import os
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
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(np.ascontiguousarray(img if img.shape[2] != 1 else img[:, :, 0]), mode).save(tmp, "PNG")
        os.replace(tmp, path)
    except OSError as exc:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass
        raise ImageError(f"{path}: cannot write: {exc.strerror or exc}") from None
    return path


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
