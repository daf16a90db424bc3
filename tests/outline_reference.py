"""The line peer: three.js r187's OutlineEffect in headless Chromium.

``tests/js/r187/outline.js`` draws a mesh flat white on white with
``OutlineEffect`` (three@0.187.0, the npm alias ``three187``) from the model,
view and projection matrices toonshade used, so the dark pixels of its image
are three.js's lines, comparable pixel for pixel with toonshade's.

    with OutlineReference() as ref:
        img = ref.render(mesh, model, view, projection, 512, 512)   # (H, W, 4), row 0 = top
        mask = line_mask(img)
"""
from __future__ import annotations

import base64

import numpy as np

from r73_reference import JS_ROOT, BrowserPage, R73Error, _decode

THREE_187 = JS_ROOT / "node_modules" / "three187" / "build" / "three.module.js"
#: OutlineEffect's default outline thickness, the one the issue measures against
THICKNESS = 0.008


def _b64(array: np.ndarray, dtype) -> str:
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")


def _column_major(m: np.ndarray) -> list[float]:
    return [float(v) for v in np.asarray(m, dtype=np.float64).T.reshape(-1)]


class OutlineReference(BrowserPage):
    page_path = "r187/index.html?app=outline"
    ready = "() => window.outlineApp && window.outlineApp.ready === true"
    revision_expr = "() => window.outlineApp.revision"
    needs = ((THREE_187, "three@0.187.0 (npm alias three187)"),)

    def render(self, mesh, model: np.ndarray, view: np.ndarray, projection: np.ndarray,
               width: int, height: int, thickness: float = THICKNESS) -> np.ndarray:
        """The canvas as (H, W, 4) uint8, row 0 = top."""
        normals = mesh.normals if mesh.normals is not None else np.zeros_like(mesh.positions)
        out = self.page.evaluate("(o) => window.outlineApp.render(o)", {
            "positions": _b64(mesh.positions, "<f4"), "normals": _b64(normals, "<f4"),
            "indices": _b64(mesh.indices, "<u4"), "model": _column_major(model),
            "view": _column_major(view), "projection": _column_major(projection),
            "width": int(width), "height": int(height), "thickness": float(thickness)})
        if not out.get("ok"):
            raise R73Error(f"three.js r{self.revision} OutlineEffect failed: {out.get('error')}\n"
                           + "\n".join(self.console))
        return _decode(out["image"], width, height)


def open_or_skip() -> "OutlineReference":
    """An OutlineReference, or a pytest skip naming what is missing (for fixtures)."""
    import pytest
    from r73_reference import R73Unavailable
    try:
        return OutlineReference()
    except R73Unavailable as exc:
        pytest.skip(f"three.js r187 reference unavailable: {exc}")


def line_mask(image: np.ndarray, background=(1.0, 1.0, 1.0), threshold: float = 0.5) -> np.ndarray:
    """Pixels much darker than the background: the lines of an image of a
    flat white (or toned) model on a light background."""
    rgb = image[..., :3].astype(np.float64) / 255.0
    lum = rgb @ np.array([0.2126, 0.7152, 0.0722])
    return lum < threshold


def completeness(peer: np.ndarray, ours: np.ndarray, radius: int = 2) -> float:
    """The share of the peer's line pixels that have one of ours within
    ``radius`` pixels (Chebyshev distance: a (2r+1)² square)."""
    from scipy.ndimage import binary_dilation
    if not peer.any():
        return 1.0
    near = binary_dilation(ours, structure=np.ones((2 * radius + 1,) * 2, dtype=bool))
    return float((peer & near).sum() / peer.sum())
