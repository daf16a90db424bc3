"""Animate plays a glTF's clip in the studio, as `toonshade animate` draws it: the pose at the
clip's time under the clip's camera (the render process poses it)."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import toonshade
from toonshade.motion import clip_camera

from .helpers import session_of, until
from .test_studio_render_path import H, W, png_pixels, studio_frame

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from gltf_files import morph_box  # noqa: E402


async def with_box(user, studio):
    """The open page's tab, showing the morphing box (read through the reader process)."""
    await user.open("/")
    s = session_of(studio)
    model = studio.read_model(morph_box(), "box.glb")
    assert model.animation is not None and model.animation.clips == ["grow", "jump"]
    s.use_model(model, None)
    return s


@pytest.mark.asyncio
async def test_animate_plays_the_files_clip_as_toonshade_animate_draws_it(user, studio_app):
    studio, _ = studio_app
    s = await with_box(user, studio)
    s.view.clip_time = lambda start, length, now=None: 0.5          # the clock stopped half way
    s.animate()
    assert s.view.animating and s.view.clip
    frame = await studio_frame(s)
    anim = toonshade.load_animation(morph_box(), "box.glb")
    with toonshade.Renderer(W, H) as r:
        cam = clip_camera(anim, None, 30.0, W / H)
        expected = r.render(anim.mesh_at(0.5), style=s.style_obj, camera=cam)
        again = r.render(anim.mesh_at(0.5), style=s.style_obj, camera=cam)
        rest = r.render(anim.mesh_at(0.0), style=s.style_obj, camera=cam)
    assert np.array_equal(frame, expected) or np.array_equal(frame, again)
    assert not np.array_equal(frame, rest)
    assert s.view.current_yaw() == 0.0                             # a clip plays; the model does not turn
    s.stop()
    still = await studio_frame(s)
    assert not s.view.animating and still.shape == frame.shape


@pytest.mark.asyncio
async def test_the_clock_moves_the_clip(user, studio_app):
    studio, _ = studio_app
    s = await with_box(user, studio)
    s.format = "png"
    s.resize(W, H)
    s.animate()
    seen = set()
    for _ in range(40):
        seq = s.seq
        await until(lambda: s.seq > seq, timeout=30, what="a frame")
        seen.add(png_pixels(s.last_image).tobytes())
        if len(seen) >= 3:
            break
    s.stop()
    assert len(seen) >= 3, "Animate of a clip shows one picture"


@pytest.mark.asyncio
async def test_the_model_tab_names_the_clip(user, studio_app):
    studio, _ = studio_app
    await with_box(user, studio)
    await until(lambda: "Animate plays its clip 'grow' (1 s)" in user.find(marker="model-name").elements.pop().text,
                what="the clip named in the Model tab")


@pytest.mark.asyncio
async def test_export_of_a_clip_model_is_its_clip(user, studio_app):
    import io

    import imageio.v3 as iio

    from toonshade.studio import exports
    studio, _ = studio_app
    s = await with_box(user, studio)
    s.resize(W, H)
    out = await exports.turntable(studio, s, ".gif")
    assert out.filename == "box-clip.gif"
    frames = iio.imread(io.BytesIO(out.data))
    assert len(frames) == 15                                       # 1 s at 15 fps, looping: the end left out
    heights = [(f[..., :3].min(axis=2) < 200).any(axis=1).sum() for f in frames]
    widths = [(f[..., :3].min(axis=2) < 200).any(axis=0).sum() for f in frames]
    assert heights[-1] - heights[0] > 2 * abs(widths[-1] - widths[0])         # it grows up: the morph, not a turn


@pytest.mark.asyncio
async def test_the_clip_picker_lists_the_files_clips_and_picks_what_animate_plays(user, studio_app):
    from nicegui import ui
    from nicegui.elements.upload_files import SmallFileUpload
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    with pytest.raises(AssertionError):
        user.find(marker="model-clip")                              # hidden: spot.obj has no clips
    upload = user.find(ui.upload).elements.pop()
    await upload.handle_uploads([SmallFileUpload(name="box.glb", content_type="model/gltf-binary", _data=morph_box())])
    await until(lambda: s.model.name == "box.glb", timeout=30, what="the uploaded clip")
    picker = user.find(marker="model-clip").elements.pop()
    assert list(picker.options) == ["grow", "jump"] and picker.value == "grow"
    picker.set_value("jump")
    await until(lambda: s.clip_name == "jump", what="the picked clip")
    assert s.set_clip("../../etc/passwd") is False and s.set_clip(["grow"]) is False and s.clip_name == "jump"
    s.view.clip_time = lambda start, length, now=None: 0.25
    s.animate()
    frame = await studio_frame(s)
    anim = toonshade.load_animation(morph_box(), "box.glb")
    with toonshade.Renderer(W, H) as r:
        cam = clip_camera(anim, "jump", 30.0, W / H)
        jump = [r.render(anim.mesh_at(0.25, "jump"), style=s.style_obj, camera=cam) for _ in range(2)]
    assert any(np.array_equal(frame, j) for j in jump)
