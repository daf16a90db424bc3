"""User shaders in the thesis protocol: passes, uniforms, pass-3 plane, dialect."""
import numpy as np
import pytest

from toonshade import Mesh, load
from toonshade.gl.dialect import preamble, translate
from toonshade.image import difference
from toonshade.protocol import default_shaders, plane_matrices, plane_mesh

from conftest import shared_path

# pass 1/2: a full-viewport quad regardless of the matrices; pass 3: the protocol's plane
VS = """
uniform int pass;
varying vec2 vUv;
void main() {
    vUv = uv;
    if (pass == 3) {
        gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
    } else {
        gl_Position = vec4(position.xy, 0.0, 1.0);
    }
}
"""
SCREEN = Mesh(positions=[(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], indices=[(0, 1, 2), (0, 2, 3)],
              normals=[(0, 0, 1)] * 4, uv_layers=[[(0.25, 0.5), (0.25, 0.5), (0.25, 0.5), (0.25, 0.5)]])


def frag(pass1, pass2, pass3):
    return ("uniform int pass;\nuniform sampler2D tNormal;\nuniform sampler2D tToon;\nuniform vec2 aspect;\n"
            "varying vec2 vUv;\nvoid main() {\n"
            f"  if (pass == 1) {{ {pass1} }} else if (pass == 2) {{ {pass2} }} else {{ {pass3} }}\n}}\n")


def test_pass3_samples_texel_centres(renderer):
    # pass 1 writes a 1-pixel checkerboard; any off-centre linear sample would blend it
    fs = frag("gl_FragColor = vec4(mod(floor(gl_FragCoord.x), 2.0), mod(floor(gl_FragCoord.y), 2.0), 0.0, 1.0);",
              "gl_FragColor = vec4(0.0);", "gl_FragColor = texture2D(tNormal, vUv);")
    img = renderer.render(SCREEN, vertex_shader=VS, fragment_shader=fs, size=(37, 23))
    ys, xs = np.mgrid[0:23, 0:37]
    assert (img[:, :, 0] == (xs % 2) * 255).all()
    assert (img[:, :, 1] == ((22 - ys) % 2) * 255).all()           # row 0 = top = GL row 22


def test_pass3_uv_spans_the_plane_and_aspect_is_the_size(renderer):
    fs = frag("gl_FragColor = vec4(0.0);", "gl_FragColor = vec4(0.0);",
              "gl_FragColor = vec4(vUv, aspect / 1000.0);")
    w, h = 40, 30
    img = renderer.render(SCREEN, vertex_shader=VS, fragment_shader=fs, size=(w, h), transparent=True)
    xs = (np.arange(w) + 0.5) / w
    ys = 1 - (np.arange(h) + 0.5) / h
    assert np.abs(img[0, :, 0] / 255 - xs).max() <= 1 / 255 + 1e-6
    assert np.abs(img[:, 0, 1] / 255 - ys).max() <= 1 / 255 + 1e-6
    assert abs(img[5, 5, 2] - round(0.040 * 255)) <= 1 and abs(img[5, 5, 3] - round(0.030 * 255)) <= 1


def test_passes_see_their_number_and_images(renderer):
    # pass 1 red, pass 2 green; pass 3 combines both images; 1x1 dummies in passes 1-2 read 0
    fs = frag("gl_FragColor = vec4(1.0, texture2D(tNormal, vUv).a, 0.0, 1.0);",
              "gl_FragColor = vec4(0.0, 1.0, texture2D(tToon, vUv).a, 1.0);",
              "gl_FragColor = vec4(texture2D(tNormal, vUv).rg, texture2D(tToon, vUv).gb);")
    img = renderer.render(SCREEN, vertex_shader=VS, fragment_shader=fs, size=(8, 8), transparent=True)
    assert (img.reshape(-1, 4) == [255, 0, 255, 0]).all()


def test_missing_attribute_reads_zero(renderer):
    mesh = Mesh(positions=SCREEN.positions, indices=SCREEN.indices)             # no normals, no uv
    vs = VS.replace("vUv = uv;", "vUv = pass == 3 ? uv : uv + vec2(0.5, 0.25);")
    fs = frag("gl_FragColor = vec4(vUv, 0.5, 1.0);", "gl_FragColor = vec4(0.0);",
              "gl_FragColor = texture2D(tNormal, vUv);")
    img = renderer.render(mesh, vertex_shader=vs, fragment_shader=fs, size=(8, 8))
    assert (img.reshape(-1, 4) == [128, 64, 128, 255]).all()


def test_output_is_opaque_like_the_thesis_canvas(renderer):
    fs = frag("gl_FragColor = vec4(0.0);", "gl_FragColor = vec4(0.0);", "gl_FragColor = vec4(0.0);")
    assert (renderer.render(SCREEN, vertex_shader=VS, fragment_shader=fs, size=(8, 8))[..., 3] == 255).all()


def test_plane_is_r73_plane_geometry():
    m = plane_mesh(800, 700)
    assert m.positions.tolist()[0] == [-400, 350, 0] and m.indices.tolist() == [[0, 2, 1], [2, 3, 1]]
    view, proj = plane_matrices(800, 700)
    corner = proj @ view @ np.array([-400, 350, 0, 1.0])
    assert np.allclose(corner[:2] / corner[3], [-1, 1])


def test_dialect_is_a_preamble_not_a_rewrite():
    src = "attribute vec3 foo;\nvarying vec2 vUv;\nvoid main() { gl_Position = vec4(foo, 1.0); }\n"
    text, lines = translate(src, "vertex")
    assert text.endswith(src) and text[: -len(src)].count("\n") == lines
    assert "#define attribute in" in preamble("vertex") and "#define varying in" in preamble("fragment")
    with pytest.raises(ValueError):
        preamble("geometry")


def test_own_protocol_shaders_equal_the_builtin_thesis_style(renderer):
    mesh = load(shared_path("models", "thesis", "monkey.json"))
    vs, fs = default_shaders()
    size = (200, 175)
    a = renderer.render(mesh, style="thesis", size=size)
    b = renderer.render(mesh, vertex_shader=vs, fragment_shader=fs, size=size)
    assert difference(a, b, tolerance=8) <= 0.001
    c = renderer.render(mesh, style="thesis", size=size, yaw=40)
    d = renderer.render(mesh, vertex_shader=vs, fragment_shader=fs, size=size, yaw=40)
    assert difference(c, d, tolerance=8) <= 0.001 and difference(a, c) > 0.05


def test_user_program_cache_keeps_working_after_many_programs(renderer):
    for k in range(12):                      # more than the cache holds
        fs = frag("gl_FragColor = vec4(0.0);", "gl_FragColor = vec4(0.0);",
                  f"gl_FragColor = vec4({k}.0 / 255.0, 0.0, 0.0, 1.0);")
        assert renderer.render(SCREEN, vertex_shader=VS, fragment_shader=fs, size=(4, 4))[0, 0, 0] == k


def test_original_shaders_redraw_the_thesis_figure(renderer, artifacts):
    from toonshade import save_png
    from toonshade.image import load_png
    ref = load_png(shared_path("reference", "thesis", "monkey_final.png"))
    mesh = load(shared_path("models", "thesis", "monkey.json"))
    vs, fs = default_shaders("thesis_original")
    size = (ref.shape[1], ref.shape[0])
    img = renderer.render(mesh, vertex_shader=vs, fragment_shader=fs, size=size)
    builtin = renderer.render(mesh, style="thesis-original", size=size)
    save_png(img, artifacts / "protocol_thesis_original.png")
    assert difference(img, builtin, tolerance=8) <= 0.001
    assert difference(img, ref, tolerance=8) <= 0.005
    with pytest.raises(ValueError, match="known"):
        default_shaders("nope")


def test_user_uniforms_of_other_names_are_left_alone(renderer):
    # a user's own `viewport` / `lightDirection` of any type must not be set (or break) by toonshade
    fs = ("uniform int pass;\nuniform vec4 viewport;\nuniform float lightDirection;\nvarying vec2 vUv;\n"
          "void main() { gl_FragColor = vec4(viewport.xy, lightDirection, 1.0); }\n")
    img = renderer.render(SCREEN, vertex_shader=VS, fragment_shader=fs, size=(4, 4))
    assert (img.reshape(-1, 4) == [0, 0, 0, 255]).all()


def test_user_shaders_are_a_style_drawn_down_the_one_render_path():
    import toonshade
    from toonshade.protocol import ProtocolStyle, default_shaders
    from toonshade.styles import StyleError
    vs, fs = default_shaders()
    mesh = toonshade.examples.load("teapot")
    with toonshade.Renderer(96, 80) as r:
        by_keywords = r.render(mesh, vertex_shader=vs, fragment_shader=fs)
        as_style = r.render(mesh, style=ProtocolStyle(vertex=vs, fragment=fs))
        clear = r.render(mesh, style=ProtocolStyle(vertex=vs, fragment=fs), transparent=True)
        assert r._pipelines and all(type(p).__name__ != "ProtocolRunner" for p in r._pipelines.values())
    np.testing.assert_array_equal(by_keywords, as_style)
    assert (by_keywords[..., 3] == 255).all()                 # the thesis's canvas: opaque
    assert (clear[..., 3] < 255).any()                        # transparent: what pass 3 wrote is kept
    assert ProtocolStyle.default_camera == "thesis" and ProtocolStyle.default_normals == "file"
    with pytest.raises(StyleError, match="fragment shader is missing"):
        ProtocolStyle(vertex=vs)
