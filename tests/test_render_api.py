"""Renderer API: output format, options, resources reused, errors."""
import os

import numpy as np
import pytest
import trimesh

from toonshade import Mesh, Renderer, load, save_png
from toonshade.image import load_png
from toonshade.render import RenderError
from toonshade.styles import StyleError

from conftest import shared_path


def sphere(center=(0.0, 0.0, 0.0)):
    tm = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    return Mesh(positions=tm.vertices + center, indices=tm.faces, normals=tm.vertex_normals)


def test_output_format_and_size(renderer):
    img = renderer.render(sphere(), style="diffuse", size=(50, 30))
    assert img.shape == (30, 50, 4) and img.dtype == np.uint8 and img.flags.c_contiguous
    assert renderer.render(sphere(), style="diffuse").shape == (64, 64, 4)


def test_row_zero_is_the_top():
    with Renderer(40, 40) as r:
        from toonshade.camera import Camera
        cam = Camera(position=(0, 0, 10), near=1, far=20)
        img = r.render(sphere(center=(0, 2.5, 0)), style="diffuse", camera=cam, transparent=True)
    covered = img[:, :, 3] > 0
    assert covered[:20].sum() > 50 and covered[20:].sum() == 0


def test_yaw_turns_the_model_about_its_axis(renderer):
    box = Mesh(positions=trimesh.creation.box((1, 2, 0.5)).vertices, indices=trimesh.creation.box().faces)
    a = renderer.render(box, style="diffuse", size=(64, 64))
    b = renderer.render(box, style="diffuse", size=(64, 64), yaw=45)
    c = renderer.render(box, style="diffuse", size=(64, 64), yaw=360)              # degrees: a whole turn
    assert np.abs(a.astype(int) - b).max() > 50
    assert np.abs(a.astype(int) - c).max() <= 2
    d = renderer.render(box, style="diffuse", size=(64, 64), roll=90)
    assert (d[..., :3] != a[..., :3]).any(axis=2).mean() > 0.05          # about z: the tall box lies down
    with pytest.raises(RenderError, match="finite"):
        renderer.render(box, yaw=float("nan"))


def test_background_colour_and_transparency(renderer):
    img = renderer.render(sphere(), style="diffuse", background="#102030")
    assert img[0, 0].tolist() == [0x10, 0x20, 0x30, 255]
    img = renderer.render(sphere(), style="thesis", camera="fit", transparent=True)
    assert img[0, 0, 3] == 0 and img[32, 32, 3] == 255


def test_color_override_and_light(renderer):
    light_on_camera_axis = (0.0, 1.0, 2.5)
    img = renderer.render(sphere(), style="diffuse", color=(1.0, 0.0, 0.0), light=light_on_camera_axis)
    centre = img[32, 32]
    assert centre[0] > 240 and centre[1] == 0 and centre[2] == 0


def test_ssaa_smooths_edges_and_keeps_size(renderer):
    one = renderer.render(sphere(), style="diffuse", color="#ffffff", size=(48, 48), transparent=True)
    four = renderer.render(sphere(), style="diffuse", color="#ffffff", size=(48, 48), transparent=True, ssaa=4)
    assert four.shape == one.shape
    def levels(img):                       # coverage levels at the silhouette
        return len(np.unique(img[:, :, 3]))
    assert levels(one) == 2 and levels(four) > 8
    with pytest.raises(RenderError, match="ssaa"):
        renderer.render(sphere(), ssaa=5)


def test_transparent_ssaa_has_no_background_fringe(renderer):
    img = renderer.render(sphere(), style="diffuse", color="#ffffff", background="#ff0000", transparent=True,
                          light=(0, 1, 2.5), ssaa=3)
    edge = (img[..., 3] > 0) & (img[..., 3] < 255)
    assert edge.any()
    # partially covered pixels carry the model's colour, not the red background's
    assert (img[edge][:, 1] >= img[edge][:, 0] - 40).all()


def test_size_beyond_the_gl_limit_is_a_clear_error(renderer):
    with pytest.raises(RenderError, match="exceeds this GL driver's limit"):
        renderer.render(sphere(), size=(renderer.max_size + 1, 10))
    with pytest.raises(RenderError, match="ssaa 4"):
        renderer.render(sphere(), size=(renderer.max_size // 2, 10), ssaa=4)


def test_resize_and_properties():
    r = Renderer(30, 20)
    try:
        assert (r.width, r.height) == (30, 20)
        r.resize(12, 10)
        assert r.render(sphere(), style="diffuse").shape == (10, 12, 4)
        assert "OpenGL" in r.device
    finally:
        r.close()
    r.close()                                       # idempotent
    with pytest.raises(RenderError, match="closed"):
        r.render(sphere())


def test_bad_options(renderer):
    with pytest.raises(StyleError, match="unknown style"):
        renderer.render(sphere(), style="nope")
    with pytest.raises(RenderError, match="camera"):
        renderer.render(sphere(), camera="fisheye")
    with pytest.raises(RenderError, match="both"):
        renderer.render(sphere(), vertex_shader="void main(){}")
    with pytest.raises(StyleError, match="colour"):
        renderer.render(sphere(), color="#12")
    with pytest.raises(StyleError):
        renderer.render(sphere(), light=(0, 0, 0))


def test_mesh_uploaded_once_and_freed_with_the_mesh(renderer):
    renderer.meshes.sweep()
    before = len(renderer.meshes)
    m = sphere()
    for k in range(5):
        renderer.render(m, style="diffuse", yaw=30 * k)
    assert len(renderer.meshes) == before + 1
    from toonshade.gl.context import current
    with current(renderer.ctx):
        buffers = renderer.meshes.get(m)
        renderer.render(m, style="thesis")
        assert renderer.meshes.get(m) is buffers
        m.positions = m.positions * 2                 # a replaced array invalidates
        assert renderer.meshes.get(m) is not buffers
        del m, buffers
        import gc
        gc.collect()
        renderer.meshes.sweep()
        assert len(renderer.meshes) == before


def test_texture_and_material_colours_are_used(renderer):
    spot = load(shared_path("models", "classic", "spot.obj"))
    img = renderer.render(spot, style="diffuse", size=(96, 96), light=(0, 1, 2.5))
    colours = img[img[..., :3].max(axis=2) > 0][:, :3]
    assert len(np.unique(colours // 32, axis=0)) > 4          # the texture's patches, not one flat colour


def test_save_png_keeps_alpha(tmp_path, renderer):
    img = renderer.render(sphere(), style="diffuse", transparent=True)
    path = save_png(img, tmp_path / "sub" / "x.png")
    assert np.array_equal(load_png(path), img)


def _rss_mb():
    with open(f"/proc/{os.getpid()}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    pytest.skip("no /proc RSS on this system")


def test_rss_flat_over_1000_renders():
    mesh = load(shared_path("models", "thesis", "monkey.json"))
    from toonshade.protocol import default_shaders
    vs, fs = default_shaders()
    cases = [dict(style="thesis"), dict(style="diffuse"), dict(vertex_shader=vs, fragment_shader=fs)]
    with Renderer(256, 256) as r:
        for k in range(60):                        # warm-up: programs, targets, driver caches
            r.render(mesh, yaw=k * 0.5, **cases[k % 3])
        start = _rss_mb()
        for k in range(1000):
            r.render(mesh, yaw=k * 0.5, **cases[k % 3])
        growth = _rss_mb() - start
    assert growth < 20, f"RSS grew {growth:.1f} MB over 1,000 renders"


def test_gpu_gbuffer_and_scratch_are_kept_and_resized(renderer):
    from toonshade.gl.context import current
    with current(renderer.ctx):
        gpu = renderer.gpu
        texs, depth, fbo = gpu.gbuffer("test", (8, 4), [(4, "f1"), (1, "f4")])
        assert [t.components for t in texs] == [4, 1] and depth.size == (8, 4)
        assert gpu.gbuffer("test", (8, 4), [(4, "f1"), (1, "f4")])[2] is fbo
        texs2, _, fbo2 = gpu.gbuffer("test", (16, 4), [(4, "f1"), (1, "f4")])
        assert fbo2 is not fbo and texs2[0].size == (16, 4)
        tex, _, sfbo = gpu.scratch("test", (5, 5))
        assert gpu.scratch("test", (5, 5))[2] is sfbo


def test_empty_mesh_renders_the_background(renderer):
    empty = Mesh(positions=np.zeros((0, 3)), indices=np.zeros((0, 3)))
    for style in ("thesis", "diffuse"):
        for camera in ("fit", "thesis"):
            img = renderer.render(empty, style=style, camera=camera, size=(8, 8))
            assert (img.reshape(-1, 4) == [0xEE, 0xEE, 0xFA, 255]).all()


def test_non_finite_positions_are_a_model_error(renderer):
    from toonshade import ModelError
    bad = Mesh(positions=[(0, 0, 0), (1, 0, 0), (np.nan, 1, 0)], indices=[(0, 1, 2)], name="bad")
    with pytest.raises(ModelError, match="bad: vertex 2: position is not a finite number"):
        renderer.render(bad)


def test_state_left_by_a_style_does_not_leak_into_the_next(renderer):
    import moderngl
    from toonshade.gl.context import current
    ref = renderer.render(sphere(), style="thesis", camera="fit")
    with current(renderer.ctx):
        renderer.ctx.enable(moderngl.BLEND)
        renderer.ctx.blend_func = moderngl.ONE, moderngl.ONE
        renderer.ctx.scissor = (0, 0, 3, 3)
    assert np.array_equal(renderer.render(sphere(), style="thesis", camera="fit"), ref)


def test_a_new_mesh_every_frame_does_not_pile_up_buffers(renderer):
    tm = trimesh.creation.icosphere(2)
    for k in range(60):            # each mesh dies when the name is rebound; the next render frees it
        m = Mesh(positions=tm.vertices, indices=tm.faces, normals=tm.vertex_normals)
        renderer.render(m, style="diffuse", size=(16, 16), yaw=30 * k)
    assert len(renderer.meshes) <= 3


@pytest.mark.parametrize("name", ["cel", "ink", "sketch", "gooch", "thesis", "diffuse"])
def test_drawing_with_a_style_leaves_it_as_it_was(renderer, name):
    """A Style is drawn as given, not copied first: drawing (render, strokes, scene_camera,
    with overrides of light, colour and background) must not change it."""
    import copy
    from toonshade import examples
    from toonshade.styles import resolve_style
    style = resolve_style(name)
    before = copy.deepcopy(style)
    mesh = examples.load("spot")
    renderer.render(mesh, style=style, yaw=17, size=(64, 48), light=(1, 2, 3), color="#808080",
                    background="#102030", ssaa=2)
    renderer.render(mesh, style=style, yaw=34, size=(64, 48))
    renderer.strokes(mesh, style=style, yaw=17, size=(64, 48), hidden=True)
    renderer.scene_camera(mesh, style=style, yaw=17, size=(64, 48))
    assert style == before


def test_a_mesh_without_normals_draws_faceted(renderer):
    """The GPU upload gives a mesh without normals its face normals, one
    vertex per corner: the picture of the same mesh split flat by hand."""
    s = sphere()
    bare = Mesh(positions=s.positions, indices=s.indices, normals=None)
    corner = s.indices.reshape(-1)
    tri = s.positions[s.indices].astype(np.float64)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n = np.repeat(n / np.linalg.norm(n, axis=1, keepdims=True), 3, axis=0)
    split = Mesh(positions=s.positions[corner], indices=np.arange(len(corner)).reshape(-1, 3), normals=n)
    a = renderer.render(bare, style="diffuse", size=(64, 64), camera="fit")
    b = renderer.render(split, style="diffuse", size=(64, 64), camera="fit")
    assert np.abs(a.astype(int) - b.astype(int)).max() <= 1
    smooth = renderer.render(s, style="diffuse", size=(64, 64), camera="fit")
    assert np.abs(a.astype(int) - smooth.astype(int)).max() > 10            # faceted, not the smooth sphere


OUT_OF_MEMORY = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, 3 * 2**30))
import toonshade
from toonshade.render import RenderError
mesh = toonshade.examples.load("spot")
with toonshade.Renderer(64, 64) as r:
    side = min(r.max_size, 16384)
    try:
        r.render(mesh, "cel", size=(side, side))
        print("drawn")
    except RenderError as exc:
        print("refused:", exc)
    print("small:", r.render(mesh, "cel").shape)
"""


def test_a_frame_beyond_memory_is_a_clear_error_and_the_renderer_goes_on():
    """Under a 3 GB address-space limit a 16384² cel frame does not fit on llvmpipe: a RenderError
    naming the size (not an internal error), after which the same Renderer draws a small frame."""
    import subprocess
    import sys
    run = subprocess.run([sys.executable, "-c", OUT_OF_MEMORY], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    lines = run.stdout.splitlines()
    assert lines[-1] == "small: (64, 64, 4)", run.stdout
    with Renderer(8, 8) as r:
        device = r.device
    if "llvmpipe" in device:
        assert lines[0].startswith("refused: a 16384x16384 frame does not fit in"), lines[0]
    else:
        assert lines[0] == "drawn" or lines[0].startswith("refused: a 16384x16384 frame does not fit in"), lines[0]
