"""toonshade's posed clips against three.js r187's (GLTFLoader + AnimationMixer in headless
Chromium): the model's coverage of the image at each sampled time agrees at IoU >= 0.98,
which checks the skinning, the morphing, the node transforms and the interpolations."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gltf_files import bent_cylinder, morph_box, moving_boxes

pytestmark = pytest.mark.browser

DATA = Path(__file__).parent / "data" / "gltf"
SIZE = (256, 224)
#: the issue's bar: coverage masks agree at every sampled time
MIN_IOU = 0.98


@pytest.fixture(scope="module")
def peer():
    from clip_reference import open_or_skip
    ref = open_or_skip()
    yield ref
    ref.close()


@pytest.fixture(scope="module")
def renderer():
    from toonshade import Renderer
    with Renderer(*SIZE) as r:
        yield r


CASES = {
    "tube, linear": (lambda: bent_cylinder("LINEAR"), None),
    "tube, cubic spline": (lambda: bent_cylinder("CUBICSPLINE", 120.0), None),
    "box, morph": (morph_box, "grow"),
    "box, morph step": (morph_box, "jump"),
    "boxes, nodes": (moving_boxes, None),
    "SimpleSkin (Khronos)": (lambda: (DATA / "SimpleSkin.gltf").read_bytes(), None),
}


@pytest.mark.parametrize("case", list(CASES))
def test_coverage_agrees_with_threejs_at_every_sampled_time(case, peer, renderer):
    from clip_reference import coverage_ious
    from toonshade.motion import load_animation
    make, clip = CASES[case]
    data = make()
    c = load_animation(data, "case.glb").clip(clip)
    times = list(np.linspace(c.start, c.duration, 7)) + [c.start + 0.37 * (c.duration - c.start)]
    for t, iou in zip(times, coverage_ious(peer, renderer, data, c.name, times)):
        assert iou >= MIN_IOU, f"{case} at {t:.3f} s: coverage IoU {iou:.4f} against three.js r{peer.revision}"
