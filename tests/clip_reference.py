"""The clip peer: three.js r187's GLTFLoader and AnimationMixer in headless Chromium.

``tests/js/r187/clip.js`` plays a glTF's clip with three@0.187.0 (the npm alias
``three187``) and draws the posed scene flat white on black from the view and
projection toonshade used, so that its white pixels are three.js's coverage
of the model at each time, comparable pixel for pixel with toonshade's.

    with ClipReference() as ref:
        masks = ref.coverage(glb, "walk", [0.0, 0.5], view, projection, 256, 256)
"""
from __future__ import annotations

import base64

import numpy as np

from outline_reference import THREE_187, _column_major
from r73_reference import BrowserPage, R73Error, _decode


class ClipReference(BrowserPage):
    page_path = "r187/index.html?app=clip"
    ready = "() => window.clipApp && window.clipApp.ready === true"
    revision_expr = "() => window.clipApp.revision"
    needs = ((THREE_187, "three@0.187.0 (npm alias three187)"),)

    def coverage(self, glb: bytes, clip: str, times, view: np.ndarray, projection: np.ndarray,
                 width: int, height: int, index: int = 0) -> list[np.ndarray]:
        """Boolean (H, W) masks (row 0 = top) of the model at each time."""
        out = self.page.evaluate("(o) => window.clipApp.render(o)", {
            "glb": base64.b64encode(glb).decode("ascii"), "clip": clip, "index": int(index),
            "times": [float(t) for t in times], "view": _column_major(view),
            "projection": _column_major(projection), "width": int(width), "height": int(height)})
        if not out.get("ok"):
            raise R73Error(f"three.js r{self.revision} clip failed: {out.get('error')}\n" + "\n".join(self.console))
        return [_decode(img, width, height)[..., 0] > 127 for img in out["images"]]


def coverage_ious(ref: ClipReference, renderer, data: bytes, clip, times) -> list[float]:
    """IoU of toonshade's coverage (``diffuse``, transparent: its alpha) and three.js's at
    each time of ``clip`` of the glTF ``data``, both from the clip's camera at the
    renderer's size."""
    from toonshade.motion import clip_camera, load_animation
    anim = load_animation(data, "case.glb")
    c = anim.clip(clip)
    w, h = renderer.width, renderer.height
    cam = clip_camera(anim, c.name, 30.0, w / h)
    drawn, model, _ = renderer.scene_camera(anim.mesh_at(times[0], c.name), "diffuse", camera=cam)
    if not np.allclose(model, np.eye(4), atol=1e-9):
        raise AssertionError("a posed mesh is drawn in world space: the model matrix must be the identity")
    theirs = ref.coverage(data, c.name, times, drawn.view, drawn.projection(w / h), w, h,
                          index=anim.clips.index(c.name))
    out = []
    for t, mask in zip(times, theirs):
        if mask.sum() <= 200:
            raise AssertionError(f"three.js drew almost nothing at {t:.3f} s")
        ours = renderer.render(anim.mesh_at(t, c.name), style="diffuse", camera=cam, transparent=True)[..., 3] > 0
        out.append(float((ours & mask).sum() / max((ours | mask).sum(), 1)))
    return out


def open_or_skip() -> "ClipReference":
    """A ClipReference, or a pytest skip naming what is missing (for fixtures)."""
    import pytest
    from r73_reference import R73Unavailable
    try:
        return ClipReference()
    except R73Unavailable as exc:
        pytest.skip(f"three.js r187 in Chromium unavailable: {exc}")
