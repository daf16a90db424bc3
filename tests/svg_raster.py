"""SVG files rasterised by headless Chromium, for the SVG tests.

``tests/js/svg_raster/index.html`` loads SVG text as an ``<img>`` and draws it
on a 2D canvas; this module drives that page with :class:`r73_reference.BrowserPage`
(Debian's Chromium through Playwright, nothing downloaded) and returns the
canvas as an (H, W, 4) uint8 array, row 0 at the top, like ``Renderer.render``.

    with SvgRaster() as raster:
        img = raster.render(Path("drawing.svg").read_text(), 512, 512)

Also the masks and overlap measures the SVG tests compare with.
"""
from __future__ import annotations

import base64

import numpy as np

try:
    from .r73_reference import BrowserPage, R73Unavailable
except ImportError:                                     # run as a script from tests/
    from r73_reference import BrowserPage, R73Unavailable


class SvgRaster(BrowserPage):
    page_path = "svg_raster/index.html"
    ready = "() => window.svgRaster && window.svgRaster.ready === true"
    revision_expr = "() => window.svgRaster.revision"
    needs = ()

    def render(self, text: str, width: int, height: int, background: str = "#ffffff") -> np.ndarray:
        b64 = self.page.evaluate("([t, w, h, bg]) => window.svgRaster.render(t, w, h, bg)",
                                 [text, int(width), int(height), background])
        flat = np.frombuffer(base64.b64decode(b64), np.uint8)
        if flat.size != width * height * 4:
            raise RuntimeError(f"expected {width * height * 4} bytes of pixels, got {flat.size}")
        return flat.reshape(height, width, 4).copy()


def line_mask(img: np.ndarray, dark: float = 0.5) -> np.ndarray:
    """Pixels darker than ``dark`` (luminance 0..1): the lines of a drawing on a light ground."""
    from toonshade.lines.measure import luminance
    return luminance(img) < dark


def dilate(mask: np.ndarray, px: int = 1) -> np.ndarray:
    from scipy import ndimage
    return ndimage.binary_dilation(mask, structure=np.ones((3, 3), bool), iterations=px)


def tolerant_iou(a: np.ndarray, b: np.ndarray, px: int = 1) -> float:
    """IoU of two line masks with a tolerance of ``px`` pixels: the share of
    the union's pixels that have a pixel of the other mask within ``px``
    (a pixel of ``a`` counts when it lies in ``b`` dilated by ``px``, and the
    other way round). 1: the same lines up to a pixel's shift; a line only
    one of them has lowers it by its area."""
    union = a | b
    if not union.any():
        return 1.0
    matched = (a & dilate(b, px)) | (b & dilate(a, px))
    return float(matched.sum() / union.sum())


__all__ = ["R73Unavailable", "SvgRaster", "dilate", "line_mask", "tolerant_iou"]
