"""The toon presets' mesh strokes on real models at 512x512 (issue "Strokes"):
litter, black ink, and completeness against three.js r187's OutlineEffect
from the same camera. Side-by-side masks in tests/_artifacts/lines/
(outline_MODEL_PRESET.png: peer | ours | peer's pixels found (black) or
missed (red) over ours (grey))."""
from __future__ import annotations

import pytest

from toonshade import Renderer

from . import quality


@pytest.fixture(scope="module")
def renderer(preview):
    r = Renderer(quality.SIZE, quality.SIZE, context=preview.ctx)
    yield r
    r.close()
    preview.ctx.__enter__()          # the Renderer's calls left no context current; the engine tests need it


@pytest.fixture(scope="module")
def reference():
    ref = pytest.importorskip("outline_reference").open_or_skip()
    yield ref
    ref.close()


def _mesh(name):
    mesh = quality.load(name)
    if mesh is None:
        pytest.skip(f"{name}: not in ../shared/models")
    return mesh


@pytest.mark.parametrize("preset", ["ink", "cel"])
@pytest.mark.parametrize("name", list(quality.MODELS))
def test_litter_and_black_ink(renderer, artifacts, name, preset):
    m = quality.measure(renderer, _mesh(name), preset, artifacts=artifacts / "lines", name=name)
    print(name, preset, m)
    assert m["litter"] <= 5
    assert m["litter_lines"] <= 5
    assert m["p5"] <= 0.10


@pytest.mark.parametrize("preset", ["ink", "cel"])
@pytest.mark.parametrize("name", list(quality.MODELS))
def test_completeness_against_outline_effect(renderer, reference, artifacts, name, preset):
    m = quality.measure(renderer, _mesh(name), preset, reference, artifacts / "lines", name)
    print(name, preset, m)
    assert m["completeness"] >= 0.95


def test_completeness_fails_without_contours(renderer, reference):
    """The measure can fail: creases and borders alone miss the outline."""
    import numpy as np
    from outline_reference import completeness, line_mask
    mesh = _mesh("spot")
    s = renderer.strokes(mesh, style="ink", size=(quality.SIZE,) * 2)
    peer = reference.render(mesh, *s.matrices, quality.SIZE, quality.SIZE)
    ours = renderer.render(mesh, style=quality.lines_only("ink", "lines.silhouettes=false"), size=(quality.SIZE,) * 2)
    assert completeness(line_mask(peer), line_mask(ours)) < 0.5
    assert np.asarray(line_mask(peer)).any()
