"""Golden images of toonshade's own presets on two shipped models (issue 6).

A change to a shader or preset that moves more than a few pixels fails here;
look at the pair written to tests/_artifacts/golden_styles/, and when the new
picture is the intended one, regenerate with

    TOONSHADE_UPDATE_GOLDEN=1 .venv/bin/pytest tests/test_styles_golden.py

Tolerances allow another GL driver's rounding (anti-aliasing, texture
filtering), not a different look: at most 1% of pixels off by more than
24/255, and a mean difference under 1.5/255.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from toonshade import Renderer, examples
from toonshade.image import load_png, save_png

GOLDEN = Path(__file__).resolve().parent / "golden" / "styles"
PRESETS = ("cel", "ink", "sketch", "gooch")
MODELS = {"spot": (-35.0, 12.0), "teapot": (-30.0, 18.0)}
SIZE = 160


@pytest.fixture(scope="module")
def renderer():
    r = Renderer(SIZE, SIZE)
    yield r
    r.close()


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("preset", PRESETS)
def test_golden(renderer, preset, model, artifacts):
    yaw, pitch = MODELS[model]
    img = renderer.render(examples.load(model), style=preset, yaw=yaw, pitch=pitch)
    path = GOLDEN / f"{preset}_{model}.png"
    if os.environ.get("TOONSHADE_UPDATE_GOLDEN"):
        save_png(img, path)
    if not path.exists():
        pytest.fail(f"no golden image {path.name}; make it with TOONSHADE_UPDATE_GOLDEN=1")
    want = load_png(path)
    assert want.shape == img.shape
    diff = np.abs(want.astype(int) - img.astype(int)).max(axis=2)
    if (diff > 24).mean() > 0.01 or diff.mean() > 1.5:
        out = artifacts / "golden_styles"
        save_png(img, out / f"{preset}_{model}_got.png")
        save_png(want, out / f"{preset}_{model}_want.png")
        pytest.fail(f"{preset} on {model}: {(diff > 24).mean():.2%} of pixels differ by more than 24/255, "
                    f"mean {diff.mean():.2f} (see {out})")
