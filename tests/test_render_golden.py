"""Golden images of the built-in styles, and the thesis's own figure.

Regenerate the goldens after an intended change of the look with
``TOONSHADE_UPDATE_GOLDEN=1 .venv/bin/pytest tests/test_render_golden.py``
(then LOOK at tests/golden/*.png before committing them).
"""
import math
import os
from pathlib import Path

import numpy as np
import pytest

from toonshade import Renderer, load, save_png
from toonshade.image import difference, load_png

from conftest import shared_path

GOLDEN = Path(__file__).resolve().parent / "golden"
UPDATE = os.environ.get("TOONSHADE_UPDATE_GOLDEN") == "1"
TOLERANCE = 8            # per channel, of 255
MAX_DIFFERENT = 0.005    # share of pixels allowed beyond the tolerance (driver rasterisation differences)

CASES = {
    "monkey_thesis": (("thesis", "monkey.json"), dict(style="thesis")),
    "monkey_diffuse_yaw": (("thesis", "monkey.json"), dict(style="diffuse", yaw=math.degrees(0.6), pitch=math.degrees(-0.2))),
    "bunny_thesis_fit": (("classic", "bunny.ply"), dict(style="thesis", camera="fit", depth_bits=16)),
    "spot_diffuse_ssaa2": (("classic", "spot.obj"), dict(style="diffuse", yaw=math.degrees(2.2 - math.pi), ssaa=2)),
    "fandisk_thesis_transparent": (("classic", "fandisk.obj"), dict(style="thesis", camera="fit",
                                                                     transparent=True, yaw=math.degrees(0.4))),
}


@pytest.fixture(scope="module")
def golden_renderer():
    r = Renderer(320, 280)
    yield r
    r.close()


@pytest.mark.parametrize("name", sorted(CASES))
def test_golden(golden_renderer, artifacts, name):
    (folder, file), kwargs = CASES[name]
    mesh = load(shared_path("models", folder, file), normals="file")     # the renderer's goldens, not the loader's
    kwargs = dict(kwargs)
    if "depth_bits" in kwargs:
        from toonshade.styles import Thesis
        kwargs["style"] = Thesis(depth_bits=kwargs.pop("depth_bits"))
    img = golden_renderer.render(mesh, **kwargs)
    save_png(img, artifacts / f"golden_{name}.png")
    path = GOLDEN / f"{name}.png"
    if UPDATE:
        save_png(img, path)
        return
    assert path.exists(), f"{path} missing: run with TOONSHADE_UPDATE_GOLDEN=1 to create it, then look at it"
    expected = load_png(path)
    share = difference(img, expected, TOLERANCE)
    assert share <= MAX_DIFFERENT, (f"{name}: {share:.2%} of pixels differ by more than {TOLERANCE}/255 "
                                    f"(see tests/_artifacts/golden_{name}.png)")


def test_monkey_silhouette_is_the_thesis_figures(artifacts):
    """The thesis style's scene (camera, framing, model as stored) gives the
    silhouette of the thesis's own final figure, pixel for pixel."""
    ref = load_png(shared_path("reference", "thesis", "monkey_final.png"))
    mesh = load(shared_path("models", "thesis", "monkey.json"))
    h, w = ref.shape[:2]
    with Renderer(w, h) as r:
        img = r.render(mesh, style="thesis")
    save_png(np.concatenate([img, ref], axis=1), artifacts / "monkey_thesis_vs_thesis_figure.png")
    bg = np.array([0xEE, 0xEE, 0xFA])
    ours = np.abs(img[..., :3].astype(int) - bg).max(axis=2) > 6
    theirs = np.abs(ref[..., :3].astype(int) - bg).max(axis=2) > 6
    assert (ours & theirs).sum() / (ours | theirs).sum() >= 0.99
    # the same four tones of (0, 0.6, 0.5) and black edges are what the model is made of
    tones = {tuple(round(min(f * c, 1.0) * 255) for c in (0.0, 0.6, 0.5)) for f in (0.5, 0.7, 1.0, 3.0)}
    pixels = {tuple(p) for p in img[ours][:, :3].tolist()}
    assert pixels <= tones | {(0, 0, 0)} | {tuple(bg)}


@pytest.mark.parametrize("figure,changes,share", [("monkey_toon", {"threshold": 100.0}, 0.999),
                                                  ("monkey_final", {}, 0.995)])
def test_thesis_original_reproduces_the_thesis_figures(artifacts, figure, changes, share):
    """The `thesis-original` preset (the shipped shader's MVP-transformed
    normals and untransformed light (6, 4, -7), 8-bit gl_FragCoord.z depth)
    redraws the thesis's figures: the tones alone, and the final image."""
    from toonshade.styles import resolve_style
    ref = load_png(shared_path("reference", "thesis", f"{figure}.png"))
    mesh = load(shared_path("models", "thesis", "monkey.json"))
    h, w = ref.shape[:2]
    with Renderer(w, h) as r:
        img = r.render(mesh, style=resolve_style("thesis-original").replace(**changes))
    save_png(np.concatenate([img, ref], axis=1), artifacts / f"thesis_original_vs_{figure}.png")
    assert 1.0 - difference(img, ref, TOLERANCE) >= share
