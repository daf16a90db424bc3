"""Measurements of line drawings (tests and ``bench/lines.py``): litter and ink darkness."""
from __future__ import annotations

import numpy as np


def luminance(img: np.ndarray) -> np.ndarray:
    """Rec. 709 luminance 0..1 of an (h, w, 3|4) uint8 image (sRGB values as stored)."""
    rgb = img[..., :3].astype(np.float64) / 255.0
    return rgb @ np.array([0.2126, 0.7152, 0.0722])


def litter(img: np.ndarray, area: int = 20, dark: float = 0.5) -> int:
    """Dark connected components (8-connected, luminance below ``dark``) of
    fewer than ``area`` pixels: the specks that make line art look machine-made."""
    from scipy import ndimage
    mask = luminance(img) < dark
    labels, n = ndimage.label(mask, structure=np.ones((3, 3)))
    if n == 0:
        return 0
    sizes = np.bincount(labels.ravel())[1:]
    return int((sizes < area).sum())


def ink_p5(img: np.ndarray, background: float = 0.9) -> float:
    """5th-percentile luminance of the line pixels (those darker than
    ``background``) of lines drawn on white: the ink's darkest 5 %."""
    lum = luminance(img)
    line = lum < background
    return float(np.percentile(lum[line], 5)) if line.any() else 1.0


def outline_missing(alpha: np.ndarray, ink: np.ndarray, radius: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """The outline against the background and its pixels without ink: the
    pixels of the coverage mask (``alpha`` > 0) with a 4-neighbour outside
    it, and those of them with no ``ink`` (a bool mask) within ``radius``
    pixels (Chebyshev). Returns (outline, missing), bool masks."""
    from scipy import ndimage
    cover = np.asarray(alpha) > 0
    pad = np.pad(cover, 1)
    inner = pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:]
    edge = cover & ~inner
    near = ndimage.maximum_filter(np.asarray(ink, bool), size=2 * radius + 1, mode="constant")
    return edge, edge & ~near


def outline_closure(alpha: np.ndarray, ink: np.ndarray, radius: int = 2) -> dict:
    """How much of the outline against the background is drawn
    (:func:`outline_missing`). Returns ``drawn`` (the share, 1.0 with no
    outline), ``boundary`` (pixels), ``missing`` (pixels) and ``gap`` (the
    largest 8-connected run of undrawn outline pixels)."""
    from scipy import ndimage
    edge, miss = outline_missing(alpha, ink, radius)
    total, missing = int(edge.sum()), int(miss.sum())
    gap = 0
    if missing:
        labels, n = ndimage.label(miss, structure=np.ones((3, 3)))
        gap = int(np.bincount(labels.ravel())[1:].max())
    return {"drawn": 1.0 if total == 0 else 1.0 - missing / total, "boundary": total, "missing": missing, "gap": gap}


def reversals(points: np.ndarray, angle: float = 162.0, eps: float = 1e-6) -> np.ndarray:
    """Indices of the inner points of a polyline ``points`` (N, 2) where it
    turns back by ``angle`` degrees or more (a U-turn spur that a pen
    plotter retraces). Points closer than ``eps`` to the one before count once."""
    q = np.asarray(points, np.float64)
    if len(q) < 3:
        return np.zeros(0, np.int64)
    keep = np.ones(len(q), bool)
    keep[1:] = np.hypot(*(q[1:] - q[:-1]).T) > eps
    idx = np.flatnonzero(keep)
    q = q[idx]
    if len(q) < 3:
        return np.zeros(0, np.int64)
    d = q[1:] - q[:-1]
    d /= np.hypot(d[:, 0], d[:, 1])[:, None]
    cos = (d[1:] * d[:-1]).sum(axis=1)
    return idx[1:-1][cos <= np.cos(np.radians(angle))]
