"""Renderer.strokes: the strokes a toon style's ribbons draw, as data."""
from __future__ import annotations

import numpy as np
import pytest

import toonshade
from toonshade import Renderer
from toonshade.styles import apply_overrides, resolve_style

from .meshes import cube


@pytest.fixture(scope="module")
def renderer(preview):
    r = Renderer(256, 256, context=preview.ctx)        # shares the session's context
    yield r
    r.close()
    preview.ctx.__enter__()          # the Renderer's calls left no context current; the engine tests need it


@pytest.fixture(scope="module")
def monkey():
    from conftest import shared_path
    return toonshade.load(shared_path("models", "thesis", "monkey.json"))


@pytest.mark.parametrize("ssaa", [1, 2])
def test_strokes_are_what_the_ribbons_draw(renderer, monkey, ssaa):
    s = renderer.strokes(monkey, style="ink", yaw=23, pitch=6, ssaa=ssaa)
    renderer.render(monkey, style="ink", yaw=23, pitch=6, ssaa=ssaa)
    drawn = renderer._pipeline(resolve_style("ink")).last_strokes
    assert len(s) > 10 and s.size == (256, 256)
    assert len(s) == len(drawn) and np.array_equal(s.offsets, drawn.offsets)
    assert np.allclose(s.points, drawn.points, atol=1e-6)
    assert np.allclose(s.width, drawn.width)
    assert s.stroke_visible.all()
    model, view, projection = s.matrices
    assert model.shape == view.shape == projection.shape == (4, 4)
    # in output pixels: inside the image, width lines.width with ink's pressure at most 35 % thinner
    assert (s.points > -2).all() and (s.points < 258).all()
    assert s.width.max() <= 2.0 + 1e-9 and s.width.min() >= 2.0 * 0.65 - 1e-9


def test_strokes_hidden(renderer):
    mesh = cube()
    vis = renderer.strokes(mesh, style="ink", yaw=34, pitch=29)
    both = renderer.strokes(mesh, style="ink", yaw=34, pitch=29, hidden=True)
    assert vis.stroke_visible.all()
    assert len(both) > len(vis) and not both.stroke_visible.all()
    assert np.array_equal(both.select(both.stroke_visible).points, vis.points)
    assert {st.kind for st in both} <= {"contour", "crease"}


def test_strokes_follow_the_style(renderer, monkey):
    style = apply_overrides(resolve_style("ink"), ["lines.width=5", "lines.pressure=0", "lines.creases=false",
                                                 "lines.boundaries=false"])
    s = renderer.strokes(monkey, style=style, size=(128, 96))
    assert s.size == (128, 96)
    assert np.allclose(s.width, 5.0)
    assert {st.kind for st in s} == {"contour"}
    # a style without lines of its own gets the default line parameters
    assert len(renderer.strokes(monkey, style="diffuse")) > 0
