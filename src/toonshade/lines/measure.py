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
