"""The 3x3 line search from four fetches a pixel (QUAD_FETCH, toon_lines.glsl):
2x2 quads share texels through fine derivatives. It must draw exactly what
the plain nine-fetch search draws, at odd image sizes too (quads aligned
however the driver aligns them)."""
from __future__ import annotations

import numpy as np
import pytest

from toonshade import Renderer
from toonshade.styles import apply_overrides, resolve_style
from toonshade.styles.toon_pipeline import ToonPipeline

from test_styles_lines import cube_mesh, sphere_mesh


@pytest.mark.parametrize("preset", ["cel", "gooch"])
@pytest.mark.parametrize("size", [(256, 256), (301, 257)])
def test_quad_fetch_draws_what_nine_fetches_draw(monkeypatch, preset, size):
    style = apply_overrides(resolve_style(preset), ["lines.method=image"])     # the G-buffer line pass
    defines = ToonPipeline.defines
    assert "QUAD_FETCH" in defines(style, 1, size, 1)[1]
    with Renderer(*size) as r:
        images = []
        for quad in (True, False):
            def patched(style, ssaa, output_size, materials=2, quad=quad):
                g, c, h = defines(style, ssaa, output_size, materials)
                if c is not None and not quad:
                    c = {k: v for k, v in c.items() if k != "QUAD_FETCH"}
                return g, c, h
            monkeypatch.setattr(ToonPipeline, "defines", staticmethod(patched))
            images.append([r.render(mesh, style=style, yaw=34, pitch=17) for mesh in (cube_mesh(), sphere_mesh())])
    for a, b in zip(*images):
        assert np.array_equal(a, b)
