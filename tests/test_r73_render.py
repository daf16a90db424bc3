"""The reference test of issue 3: toonshade against the thesis application itself.

The same model, the same thesis-protocol shaders, the same size, rendered

  * by three.js r73 in headless Chromium (tests/js/r73_app/: the original
    application's three-pass pipeline, SwiftShader WebGL), and
  * by toonshade.Renderer (moderngl, Mesa llvmpipe here),

must agree on >= 98% of the pixels within 8/255 per channel (RGBA: the r73
canvas has no alpha channel, so what it shows is opaque). Both images and a
diff image go to tests/_artifacts/r73_*.png.

Shaders: tests/shaders/r73_toon.{vert,frag} (a toon shader written for this
test from ../shared/docs/thesis.md), tests/shaders/r73_probe.{vert,frag}
(every three.js built-in uniform/attribute reaches the pixels) and the
project's own src/toonshade/shaders/thesis.{vert,frag}. The pass probes
(SHOW_PASS) tell which pass disagrees.

How tight the criterion is (measured on this machine, SwiftShader vs
llvmpipe): the two pipelines agree on ~99.8-99.95% of pixels, the rest
being single pixels on silhouettes, tone boundaries and edge thresholds.
Turning the model by 0.75 degrees already drops r73's agreement with itself
to 98%; a pass-3 plane shifted by half a pixel (off the texel centres) still
scores 98.6% on the final image but only 97% on the pass-1 depth probe,
which is why that probe compares the decoded 16-bit depth.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT, chromium_or_skip, shared_path
from r73_reference import R73Reference, R73Unavailable

W, H = 400, 350
TOLERANCE = 8            # per channel, out of 255
MIN_AGREEMENT = 0.98     # fraction of pixels within TOLERANCE on every channel
CLEAR = np.array([0xEE, 0xEE, 0xFA], dtype=np.uint8)

MODELS = {
    "monkey": ("thesis", "monkey.json"),     # the thesis's model: vertex normals, quads, scale 1.5
    "suzanne": ("threejs", "Suzanne.js"),    # no normals in the file: r73 shades it flat (face normals)
}
SHADERS = {
    "own": (ROOT / "tests" / "shaders" / "r73_toon.vert", ROOT / "tests" / "shaders" / "r73_toon.frag"),
    "probe": (ROOT / "tests" / "shaders" / "r73_probe.vert", ROOT / "tests" / "shaders" / "r73_probe.frag"),
    "project": (ROOT / "src" / "toonshade" / "shaders" / "thesis.vert",
                ROOT / "src" / "toonshade" / "shaders" / "thesis.frag"),
}


# -- fixtures -------------------------------------------------------------------
@pytest.fixture(scope="module")
def r73():
    chromium_or_skip()
    try:
        ref = R73Reference()
    except R73Unavailable as exc:
        pytest.skip(f"three.js r73 reference unavailable: {exc}")
    yield ref
    ref.close()


@pytest.fixture(scope="module")
def renderer():
    import toonshade
    return toonshade.Renderer(width=W, height=H)


def model_text(name: str) -> tuple[Path, str]:
    path = shared_path("models", *MODELS[name])
    return path, path.read_text()


def shader_texts(name: str) -> tuple[str, str]:
    vert, frag = SHADERS[name]
    if not (vert.exists() and frag.exists()):
        pytest.fail(f"the project's thesis-protocol shaders are missing: {vert}, {frag}")
    return vert.read_text(), frag.read_text()


# -- comparison -------------------------------------------------------------------
def agreement(a: np.ndarray, b: np.ndarray, tolerance: int = TOLERANCE) -> float:
    """Fraction of pixels whose every channel differs by at most ``tolerance``."""
    assert a.shape == b.shape, (a.shape, b.shape)
    diff = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=-1)
    return float((diff <= tolerance).mean())


def diff_image(a: np.ndarray, b: np.ndarray, tolerance: int = TOLERANCE) -> np.ndarray:
    """Grey where they agree (the r73 image, faded), red where a channel differs by more than tolerance."""
    diff = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=-1)
    grey = a[..., :3].astype(np.float32).mean(axis=-1, keepdims=True) * 0.35 + 150
    out = np.repeat(grey, 3, axis=-1).astype(np.uint8)
    bad = diff > tolerance
    out[bad] = (255, 0, 0)
    out[(diff > 0) & ~bad] = (255, 200, 0)     # small differences, within tolerance: amber
    alpha = np.full(out.shape[:2] + (1,), 255, np.uint8)
    return np.concatenate([out, alpha], axis=-1)


def save(path: Path, img: np.ndarray) -> None:
    from PIL import Image
    Image.fromarray(np.ascontiguousarray(img)).save(path)


def describe(r73_img: np.ndarray, ts_img: np.ndarray) -> str:
    diff = np.abs(r73_img.astype(np.int16) - ts_img.astype(np.int16))
    per_channel = [float((diff[..., c] > TOLERANCE).mean()) for c in range(4)]
    r73_bg = (np.abs(r73_img[..., :3].astype(np.int16) - CLEAR).max(axis=-1) <= 2)
    ts_bg = (np.abs(ts_img[..., :3].astype(np.int16) - CLEAR).max(axis=-1) <= 2)
    return (f"over tolerance per channel R,G,B,A: {['%.4f' % f for f in per_channel]}; "
            f"background r73 {r73_bg.mean():.4f} vs toonshade {ts_bg.mean():.4f}; "
            f"alpha range toonshade {ts_img[..., 3].min()}..{ts_img[..., 3].max()}")


def covered(img: np.ndarray) -> np.ndarray:
    return np.abs(img[..., :3].astype(np.int16) - CLEAR).max(axis=-1) > 2


# -- the three.js side really ran --------------------------------------------------
@pytest.mark.parametrize("model", list(MODELS))
def test_r73_pipeline_renders_the_model(r73, model, artifacts):
    path, text = model_text(model)
    vs, fs = shader_texts("own")
    result = r73.render(text, vs, fs, W, H, passes=True)
    save(artifacts / f"r73_{model}_own_r73.png", result.image)

    assert result.info["revision"] == "73"
    assert "WebGL" in result.gl["version"], result.gl
    assert result.gl["drawingBufferWidth"] == W and result.gl["drawingBufferHeight"] == H
    assert result.gl["contextAlpha"] is False and result.gl["antialias"] is False
    assert result.info["programLinked"] and result.info["glError"] == 0, result.log
    # every triangle went through passes 1-2; pass 3 was the two-triangle plane
    assert result.info["facesDrawnPass1"] == result.info["faces"] > 0
    assert result.info["facesDrawnPass3"] == 2
    img = result.image
    assert (img[..., 3] == 255).all(), "the canvas has no alpha channel: what it shows is opaque"
    # not a blank canvas: the clear colour at the corners, the model in between
    for corner in (img[0, 0], img[0, -1], img[-1, 0], img[-1, -1]):
        assert tuple(corner[:3]) == tuple(CLEAR), corner
    frac = covered(img).mean()
    assert 0.10 < frac < 0.95, f"the model covers {frac:.1%} of the canvas"
    black = (img[..., :3].max(axis=-1) == 0).mean()
    assert 0.005 < black < 0.5, f"black ink lines on {black:.2%} of the canvas"
    # the four tones of (0, 0.6, 0.5): at least the 1.0 tone and the highlight
    colours = {tuple(c) for c in img[covered(img)][:, :3].reshape(-1, 3)[::7].tolist()}
    assert (0, 153, 128) in colours, sorted(colours)[:20]          # f = 1.0
    assert (0, 255, 255) in colours, sorted(colours)[:20]          # f = 3.0, clamped
    # pass 1 stored the depth of the model (packed 16 bits) over the clear colour
    depth = (result.pass1[..., 0].astype(np.float64) * 256 + result.pass1[..., 1]) / 65535
    inside = covered(result.pass2)
    assert 0.0 < depth[inside].min() < depth[inside].max() < 0.9


def test_agreement_measure_discriminates(r73):
    """The 98%/8 criterion is not loose: turning the model by 3 degrees fails it."""
    _, text = model_text("monkey")
    vs, fs = shader_texts("own")
    a = r73.render(text, vs, fs, W, H).image
    b = r73.render(text, vs, fs, W, H).image
    c = r73.render(text, vs, fs, W, H, yaw=np.radians(3.0)).image
    assert agreement(a, b) == 1.0, "three.js r73 is not deterministic here"
    assert agreement(a, c) < MIN_AGREEMENT, agreement(a, c)


# -- toonshade against three.js r73 ------------------------------------------------
CASES = [  # (model, shaders, yaw in radians: the Animate mode turns the model about its own vertical axis)
    ("monkey", "own", 0.0), ("suzanne", "own", 0.0),
    ("monkey", "project", 0.0), ("suzanne", "project", 0.0),
    ("monkey", "own", 0.6), ("monkey", "probe", 0.6), ("suzanne", "probe", 0.0),
]


@pytest.mark.parametrize("model,shaders,yaw", CASES, ids=[f"{m}-{s}-yaw{y}" for m, s, y in CASES])
def test_toonshade_matches_r73(r73, renderer, model, shaders, yaw, artifacts):
    import toonshade
    path, text = model_text(model)
    vs, fs = shader_texts(shaders)
    reference = r73.render(text, vs, fs, W, H, yaw=yaw).image
    mesh = toonshade.load(path, normals="file")          # r73's JSONLoader: flat normals where none
    if yaw:
        image = renderer.render(mesh, vertex_shader=vs, fragment_shader=fs, yaw=np.degrees(yaw))   # toonshade: degrees
    else:
        image = renderer.render(mesh, vertex_shader=vs, fragment_shader=fs)
    assert image.shape == (H, W, 4) and image.dtype == np.uint8
    stem = f"r73_{model}_{shaders}" + (f"_yaw{yaw}" if yaw else "")
    save(artifacts / f"{stem}_r73.png", reference)
    save(artifacts / f"{stem}_toonshade.png", image)
    save(artifacts / f"{stem}_diff.png", diff_image(reference, image))
    assert covered(reference).mean() > 0.10
    score = agreement(reference, image)
    print(f"{stem}: {score:.4%} of pixels within {TOLERANCE}/255")
    assert score >= MIN_AGREEMENT, f"{stem}: only {score:.2%} agree; {describe(reference, image)}"


@pytest.mark.parametrize("show", [1, 2])
def test_each_pass_matches_r73(r73, renderer, show, artifacts):
    """Pass 3 shows the pass-1 (depth) or pass-2 (tones) texture as it samples it.

    Depth is compared decoded (16 bits in r, g): a half-texel shift in pass 3
    would blend neighbouring texels and scramble the low byte; tones per channel.
    """
    import toonshade
    path, text = model_text("monkey")
    vs, fs = shader_texts("own")
    fs = f"#define SHOW_PASS {show}\n" + fs
    reference = r73.render(text, vs, fs, W, H).image
    image = renderer.render(toonshade.load(path, normals="file"), vertex_shader=vs, fragment_shader=fs)
    stem = f"r73_monkey_pass{show}"
    save(artifacts / f"{stem}_r73.png", reference)
    save(artifacts / f"{stem}_toonshade.png", image)
    if show == 1:
        def decode(img):
            return (img[..., 0].astype(np.float64) * 256 + img[..., 1]) / 65535
        err = np.abs(decode(reference) - decode(image))
        save(artifacts / f"{stem}_diff.png",
             diff_image(reference, np.where((err > 2e-3)[..., None], 0, reference).astype(np.uint8), 0))
        score = float((err <= 2e-3).mean())        # 2e-3 of the depth range = 1 cm
        print(f"{stem}: depth within 2e-3 on {score:.4%}; median error {np.median(err):.2e}")
    else:
        save(artifacts / f"{stem}_diff.png", diff_image(reference, image))
        score = agreement(reference[..., :3], image[..., :3])
        print(f"{stem}: {score:.4%} of pixels within {TOLERANCE}/255")
    assert score >= MIN_AGREEMENT, f"pass {show}: only {score:.2%} agree; {describe(reference, image)}"
