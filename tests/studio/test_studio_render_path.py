"""The studio draws with the command line's own calls: its preview is `toonshade render --camera fit`
(yaw, pitch and a zoom of that camera), its turntable `Renderer.frames`."""
from __future__ import annotations

import io
import math
import warnings

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import toonshade
from toonshade.cli import main
from toonshade.render import RenderError

from .helpers import draw_with_shaders, session_of, until

W, H = 200, 150


def png_pixels(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"))


def cli_render(tmp_path, *args) -> np.ndarray:
    out = tmp_path / "cli.png"
    result = CliRunner().invoke(main, ["render", "--example", "spot", "--size", f"{W}x{H}", "-o", str(out), *args],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return np.asarray(Image.open(out).convert("RGBA"))


async def studio_frame(s, **view) -> np.ndarray:
    """The tab's next preview frame (lossless), through the session, the worker and the render process."""
    s.format = "png"
    s.resize(W, H)
    for key, value in view.items():
        setattr(s.view, key, value)
    seq = s.seq
    s.request()
    await until(lambda: s.seq > seq and s.last_image is not None and png_pixels(s.last_image).shape[:2] == (H, W),
                timeout=30, what="a frame at the test's size")
    seq = s.seq                                   # a frame requested before the resize may come first
    s.request()
    await until(lambda: s.seq > seq, timeout=30, what="the next frame")
    return png_pixels(s.last_image)


def bbox(img: np.ndarray, background) -> tuple[int, int]:
    """(width, height) of the pixels that are not the background."""
    ys, xs = np.nonzero((np.abs(img[..., :3].astype(int) - background).sum(axis=2) > 30))
    return int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)


@pytest.mark.asyncio
@pytest.mark.parametrize("style", ["cel", "thesis"])
async def test_the_studio_frame_is_toonshade_render_camera_fit_pixel_for_pixel(user, studio_app, tmp_path, style):
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    assert s.model.name == "spot.obj"
    if style != s.style_name:
        user.find(marker="top-style").elements.pop().set_value(style)
        await until(lambda: s.style_name == style, what=style)
    frame = await studio_frame(s)
    expected = cli_render(tmp_path, "--style", style, "--camera", "fit")
    assert frame.shape == expected.shape
    if np.array_equal(frame, expected):
        return
    # The only difference allowed is the Renderer's own: a parameter set drawn before draws with
    # its values compiled in (the studio's steady state), the first draw (the CLI's) with uniforms.
    # Then the studio's frame is exactly a second draw, and the CLI's exactly a first.
    with toonshade.Renderer(W, H) as r:
        mesh = toonshade.examples.load("spot")
        first = r.render(mesh, style=style, camera="fit")
        second = r.render(mesh, style=style, camera="fit")
    assert np.array_equal(first, expected), "the CLI is not Renderer.render(camera='fit')"
    assert np.array_equal(frame, second), f"{(frame != second).any(axis=2).mean():.3%} of the pixels differ"


@pytest.mark.asyncio
async def test_orbit_and_zoom_are_yaw_pitch_and_zoom_of_the_fit_camera(user, studio_app, tmp_path):
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    frame = await studio_frame(s, yaw=34, pitch=-17, zoom=1.7)
    mesh = toonshade.examples.load("spot")
    with toonshade.Renderer(W, H) as r:
        expected = r.render(mesh, style=s.style_obj, camera="fit", yaw=34, pitch=-17, zoom=1.7)
        plain = r.render(mesh, style=s.style_obj, camera="fit", yaw=34, pitch=-17)
    assert np.array_equal(frame, expected)
    assert not np.array_equal(frame, plain)


@pytest.mark.asyncio
async def test_the_user_shaders_under_the_fit_camera_match_the_thesis_style(user, studio_app, tmp_path):
    """The thesis protocol's shaders find edges in 8-bit depth: under the fit camera they see the
    depth the thesis camera gives (no black bands from the fitted planes), as the thesis style does."""
    studio, _ = studio_app
    s = await draw_with_shaders(user, studio)
    frame = await studio_frame(s)
    thesis = cli_render(tmp_path, "--style", "thesis", "--camera", "fit")
    off = (np.abs(frame.astype(int) - thesis.astype(int)).max(axis=2) > 8).mean()
    assert off < 0.002, f"{off:.2%} of the pixels differ from the thesis style by more than 8/255"


def test_zoom_dollies_the_named_camera_and_is_checked(renderer):
    mesh = toonshade.examples.load("torus_knot")
    bg = np.array([255, 255, 255])
    base = renderer.render(mesh, style="cel", camera="fit", size=(160, 160))
    assert np.array_equal(renderer.render(mesh, style="cel", camera="fit", size=(160, 160), zoom=1.0), base)
    near = renderer.render(mesh, style="cel", camera="fit", size=(160, 160), zoom=1.25)
    far = renderer.render(mesh, style="cel", camera="fit", size=(160, 160), zoom=0.5)
    (bw, bh), (nw, nh), (fw, fh) = bbox(base, bg), bbox(near, bg), bbox(far, bg)
    assert 1.15 < nw / bw < 1.4 and 1.15 < nh / bh < 1.4, (bw, nw)
    assert 0.4 < fw / bw < 0.6 and 0.4 < fh / bh < 0.6, (bw, fw)
    # the thesis camera too (the model as stored, about the origin; it cuts the knot off, and says so)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t1 = renderer.render(mesh, style="diffuse", camera="thesis", size=(160, 160))
        t2 = renderer.render(mesh, style="diffuse", camera="thesis", size=(160, 160), zoom=0.5)
    assert bbox(t2, np.array([0xEE, 0xEE, 0xFA]))[0] < bbox(t1, np.array([0xEE, 0xEE, 0xFA]))[0] * 0.7
    # a turntable takes it as well (its fit camera is the bounding sphere's: the scale does not pump)
    first = next(renderer.frames(mesh, style="cel", camera="fit", size=(160, 160), zoom=1.25, count=4, turns=1))
    assert np.array_equal(first, renderer.render(mesh, style="cel", camera="sphere", size=(160, 160), zoom=1.25))
    assert not np.array_equal(first, renderer.render(mesh, style="cel", camera="sphere", size=(160, 160)))
    for bad in (0, -1, math.nan, math.inf, "two", None):
        with pytest.raises(RenderError, match="zoom"):
            renderer.render(mesh, style="cel", camera="fit", size=(16, 16), zoom=bad)


def test_a_zoomed_in_camera_cuts_nothing_it_saw(renderer):
    """Near follows the dolly: at zoom 1.2 (the model still inside the image) nothing is clipped
    at the front; the pixels covered only grow."""
    mesh = toonshade.examples.load("spot")
    base = renderer.render(mesh, style="ink", camera="fit", size=(120, 120), transparent=True)
    near = renderer.render(mesh, style="ink", camera="fit", size=(120, 120), transparent=True, zoom=1.2)
    assert (near[..., 3] > 0).sum() > 1.3 * (base[..., 3] > 0).sum()
