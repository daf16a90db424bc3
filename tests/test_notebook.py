"""toonshade in Jupyter, without a kernel: show() pictures and animations,
Mesh's HTML, the Viewer's frame callback and its fallback without widgets."""
from __future__ import annotations

import base64
import io
import re
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image as PILImage

import toonshade
from toonshade.notebook import Animation, Image, NotebookError, settings_list


@pytest.fixture(scope="module")
def spot():
    return toonshade.examples.load("spot")


def _data_url(html: str, mimetype: str) -> bytes:
    m = re.search(rf'src="data:{re.escape(mimetype)};base64,([A-Za-z0-9+/=]+)"', html)
    assert m, f"no {mimetype} data URL in {html[:200]!r}"
    return base64.b64decode(m.group(1))


def test_show_png_round_trips_to_the_same_pixels(spot, tmp_path):
    img = toonshade.show(spot, style="cel", yaw=30, size=(200, 160))
    assert isinstance(img, Image) and img.shape == (160, 200, 4)
    direct = toonshade.notebook.shared_renderer().render(spot, style="cel", yaw=30, size=(200, 160))
    assert np.array_equal(np.asarray(img), direct)
    png = img._repr_png_()
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    decoded = np.asarray(PILImage.open(io.BytesIO(png)).convert("RGBA"))
    assert np.array_equal(decoded, np.asarray(img))
    path = img.save(tmp_path / "out.png")
    assert np.array_equal(toonshade.image.load_png(path), np.asarray(img))
    assert np.asarray(img).flags.writeable is False           # later renders cannot change a shown image
    assert (np.asarray(img)[..., 3] == 255).all()
    assert toonshade.show(spot, size=(64, 48), transparent=True).array[0, 0, 3] == 0


def test_show_takes_names_paths_and_set(spot, tmp_path):
    by_name = toonshade.show("spot", style="ink", size=(96, 96))
    assert np.array_equal(np.asarray(by_name), np.asarray(toonshade.show(spot, style="ink", size=(96, 96))))
    by_path = toonshade.show(toonshade.examples.path("teapot"), size=(96, 96))
    assert by_path.shape == (96, 96, 4)
    thin = np.asarray(toonshade.show(spot, style="ink", size=(128, 128)))
    thick = np.asarray(toonshade.show(spot, style="ink", size=(128, 128), set={"lines.width": 6}))
    dark = lambda a: int((a[..., :3].max(axis=2) < 60).sum())     # noqa: E731
    assert dark(thick) > 1.5 * dark(thin)
    assert settings_list({"lines.width": 3, "paper.enabled": False}, lines__color=(1, 0, 0)) == [
        "lines.width=3", "paper.enabled=false", "lines.color=1,0,0"]
    with pytest.raises(toonshade.ToonshadeError, match="no_such_key"):
        toonshade.show(spot, set={"no_such_key": 1})
    with pytest.raises(NotebookError, match="not an example"):
        toonshade.show(tmp_path / "missing.obj")
    with pytest.raises(NotebookError, match="cannot show a int"):
        toonshade.show(3)


def test_animation_mp4_decodes_to_the_asked_frame_count(spot, tmp_path):
    import imageio_ffmpeg
    anim = toonshade.show(spot, turns=1, frames=12, size=(96, 80), fps=24)
    assert isinstance(anim, Animation) and len(anim) == 12
    html = anim._repr_html_()
    assert "<video" in html and "loop" in html and "autoplay" in html and "muted" in html
    mp4 = tmp_path / "anim.mp4"
    mp4.write_bytes(_data_url(html, "video/mp4"))
    reader = imageio_ffmpeg.read_frames(str(mp4))
    meta = next(reader)
    assert tuple(meta["size"]) == (96, 80) and meta["codec"] == "h264" and "yuv420p" in meta["pix_fmt"]
    decoded = [np.frombuffer(f, np.uint8).reshape(80, 96, 3) for f in reader]
    assert len(decoded) == 12
    # the frames are the turntable's, in order (frame 3 looks like frame 3, not like frame 0)
    for k in (0, 3):
        err = np.abs(decoded[k].astype(int) - anim.frames[k][..., :3].astype(int)).mean()
        assert err < 6, (k, err)
    assert np.abs(decoded[3].astype(int) - anim.frames[0][..., :3].astype(int)).mean() > 2 * err
    gif = anim.save(tmp_path / "spin.gif")
    assert PILImage.open(gif).n_frames == 12


def test_animation_webp_keeps_alpha_and_frame_count(spot):
    anim = toonshade.show(spot, frames=5, size=(64, 64), transparent=True)
    assert anim.format == "webp"
    data = _data_url(anim._repr_html_(), "image/webp")
    with PILImage.open(io.BytesIO(data)) as im:
        assert im.n_frames == 5 and im.is_animated
        im.seek(0)
        assert np.asarray(im.convert("RGBA"))[0, 0, 3] == 0
    with pytest.raises(ValueError, match="transparency"):
        Animation(anim.frames, transparent=True, format="mp4")


def test_mesh_html_has_a_table_and_a_thumbnail(spot, monkeypatch):
    html = spot._repr_html_()
    assert "<table" in html and "5,856" in html
    png = _data_url(html, "image/png")
    assert PILImage.open(io.BytesIO(png)).size == (160, 160)

    def broken(*args, **kwargs):
        raise RuntimeError("no GL here")
    monkeypatch.setattr(toonshade.notebook.core, "shared_renderer", broken)
    html = spot._repr_html_()                    # never raises: the table alone
    assert "<table" in html and "<img" not in html


def _drag(viewer, x0, y0, x1, y1):
    viewer.handle_event({"type": "pointer_down", "x": x0, "y": y0, "button": 1, "buttons": (1,), "modifiers": ()})
    viewer.handle_event({"type": "pointer_move", "x": x1, "y": y1, "button": 0, "buttons": (1,), "modifiers": ()})
    viewer.handle_event({"type": "pointer_up", "x": x1, "y": y1, "button": 1, "buttons": (), "modifiers": ()})


def test_viewer_frame_after_orbit_and_style_change(spot):
    pytest.importorskip("jupyter_rfb", reason="jupyter_rfb is not installed (pip install 'toonshade[notebook]')")
    from toonshade.studio.view import View
    viewer = toonshade.Viewer(spot, style="cel", size=(160, 120))
    import jupyter_rfb
    assert isinstance(viewer, jupyter_rfb.RemoteFrameBuffer) and isinstance(viewer.view, View)
    first = np.array(viewer.get_frame())
    assert first.shape == (120, 160, 4)

    _drag(viewer, 20, 20, 70, 40)                # 50 px right, 20 down: the studio's 0.5 degrees/px
    assert viewer.view.yaw == pytest.approx(25.0) and viewer.view.pitch == pytest.approx(10.0)
    orbited = np.array(viewer.get_frame())
    assert orbited.shape == (120, 160, 4) and np.abs(orbited.astype(int) - first).mean() > 1
    expected = toonshade.notebook.shared_renderer().render(spot, style="cel", camera="fit", yaw=25.0, pitch=10.0,
                                                          size=(160, 120))
    assert np.array_equal(orbited, expected)

    viewer.style = "ink"
    viewer.set(**{"lines.width": 4})
    inked = np.array(viewer.get_frame())
    assert inked.shape == (120, 160, 4) and np.abs(inked.astype(int) - orbited).mean() > 1
    assert viewer.style.name == "ink" and viewer.style.lines.width == 4 and viewer.settings == ["lines.width=4"]
    with pytest.raises(toonshade.ToonshadeError):
        viewer.set(**{"lines.nope": 1})
    assert viewer.settings == ["lines.width=4"]  # a bad key changes nothing

    viewer.handle_event({"type": "wheel", "x": 80, "y": 60, "dx": 0, "dy": -100, "buttons": (), "modifiers": ()})
    assert viewer.view.zoom == pytest.approx(1.1)
    viewer.handle_event({"type": "resize", "width": 200, "height": 100, "ratio": 1})
    assert viewer.get_frame().shape == (100, 200, 4)
    viewer.handle_event({"type": "double_click", "x": 5, "y": 5, "button": 1, "buttons": (), "modifiers": ()})
    assert (viewer.view.yaw, viewer.view.pitch, viewer.view.zoom) == (0.0, 0.0, 1.0)

    snap = viewer.snapshot()
    assert isinstance(snap, Image) and np.array_equal(np.asarray(snap), viewer.get_frame())
    bundle = viewer._repr_mimebundle_()
    data = bundle[0] if isinstance(bundle, tuple) else bundle
    assert "application/vnd.jupyter.widget-view+json" in data and data["image/png"].startswith(b"\x89PNG")
    viewer.close()


def test_viewer_streams_frames_through_jupyter_rfb(spot):
    """The widget's own path: messages as the browser sends them (JSON lists),
    jupyter_rfb's draw scheduling, the encoded frame it sends."""
    import asyncio
    pytest.importorskip("jupyter_rfb", reason="jupyter_rfb is not installed (pip install 'toonshade[notebook]')")
    viewer = toonshade.Viewer(spot, style="cel", size=(144, 112))
    sent = []
    viewer.send = lambda msg, buffers=None: sent.append((msg, buffers))
    viewer._has_visible_views = True

    async def run():
        viewer._rfb_handle_msg(viewer, {"type": "resize", "width": 144, "height": 112, "ratio": 1}, [])
        await asyncio.sleep(0.05)
        for kind, x in (("pointer_down", 10), ("pointer_move", 90), ("pointer_up", 90)):
            viewer._rfb_handle_msg(viewer, {"type": kind, "x": x, "y": 30, "button": 1 if kind != "pointer_move" else 0,
                                            "buttons": [1] if kind != "pointer_up" else [], "modifiers": [],
                                            "ntouches": 0, "touches": {}, "timestamp": 0}, [])
        viewer._frame_feedback = {"index": viewer._rfb_frame_index, "timestamp": 0, "localtime": 0}
        await asyncio.sleep(0.05)

    asyncio.run(run())
    frames = [(m, b) for m, b in sent if m.get("type") == "framebufferdata"]
    assert len(frames) == 2 and viewer.view.yaw == pytest.approx(40.0)
    msg, buffers = frames[-1]
    shown = np.asarray(PILImage.open(io.BytesIO(bytes(buffers[0]))).convert("RGB"))
    assert shown.shape == (112, 144, 3)
    expected = toonshade.notebook.shared_renderer().render(spot, style="cel", camera="fit", yaw=40.0,
                                                          size=(144, 112))[..., :3]
    assert np.abs(shown.astype(int) - expected).mean() < 4        # JPEG while interacting
    viewer.close()


def test_viewer_without_widgets_is_a_still_picture(spot, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "jupyter_rfb", None)        # import jupyter_rfb raises ImportError
    still = toonshade.Viewer(spot, style="cel", size=(100, 80))
    assert isinstance(still, Image) and still.shape == (80, 100, 4)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "jupyter_rfb" in err[0] and "toonshade[notebook]" in err[0]


def test_notebook_module_does_not_import_nicegui():
    code = ("import sys, toonshade; v = toonshade.Viewer('teapot', size=(32, 32)); v.get_frame(); "
            "print(type(v).__name__, 'nicegui' in sys.modules, any(m.startswith('fastapi') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1].split()[1:] == ["False", "False"]


def test_show_plays_a_gltf_clip(tmp_path):
    from gltf_files import morph_box
    path = tmp_path / "box.glb"
    path.write_bytes(morph_box())
    anim = toonshade.show(str(path), "cel", clip="grow", fps=8, size=(64, 64))
    assert isinstance(anim, Animation) and len(anim) == 8          # 0 .. 1 s at 8 fps, looping: the end left out
    heights = [(np.asarray(anim[k])[..., :3].min(axis=2) < 200).any(axis=1).sum() for k in range(len(anim))]
    assert heights[-1] > heights[0]                                  # the box grows, the camera holds
    again = toonshade.show(toonshade.load_animation(path), clip=True, fps=8, size=(64, 64))
    assert np.array_equal(np.asarray(again[3]), np.asarray(anim[3]))
