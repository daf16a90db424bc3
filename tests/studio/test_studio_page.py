"""The studio page with NiceGUI's simulated user: layout, first render, errors, saving, uploads."""
from __future__ import annotations

import asyncio
import json

import pytest
from nicegui import ui


from .helpers import draw_with_shaders, session_of, until

pytestmark = pytest.mark.asyncio




async def test_first_start_has_shaders_a_model_and_a_frame(user, studio_app):
    studio, _ = studio_app
    await user.open("/")
    for tab in ("Vertex shader", "Fragment shader", "Model", "Style"):
        await user.should_see(tab)
    await user.should_see("Render")
    await user.should_see("Animate")
    vert = user.find(marker="vertex-editor").elements.pop()
    frag = user.find(marker="fragment-editor").elements.pop()
    assert "gl_Position" in vert.value and "pass" in frag.value
    model = user.find(marker="model-editor").elements.pop()
    assert model.value.strip(), "the Model tab is empty on first start"
    s = session_of(studio)
    await until(lambda: s.last_image is not None, what="the first frame")
    image = user.find(marker="preview").elements.pop()
    assert image.source.startswith("data:image/jpeg;base64,")
    assert s.shader_error is None and not s.status_text()


async def test_first_screen_is_the_cel_preview_with_a_style_picker_in_the_top_bar(user, studio_app):
    from toonshade.styles import names
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    assert s.uses_style and s.style_name == "cel"
    assert s.frame_request().shaders is None and s.frame_request().style.name == "cel"
    await user.should_see("built-in style: cel")
    top = user.find(marker="top-style").elements.pop()
    assert top.value == "cel"
    assert top.options == {**{n: n for n in names()}, "editor": "Thesis protocol shaders"}
    await until(lambda: s.last_image is not None, what="the first frame")
    top.set_value("editor")                                  # the thesis protocol: the editors' shaders draw
    await until(lambda: not s.uses_style, what="the user shaders")
    assert s.frame_request().shaders == (s.vertex, s.fragment)
    await user.should_see("user shaders")
    await user.should_see("Pick a built-in style in the top bar's Style")   # the Style tab follows the top bar
    top.set_value("gooch")
    await until(lambda: s.style_name == "gooch", what="gooch")
    await user.should_see("built-in style: gooch")
    for hostile in ("../../etc/passwd", "no-such-style", 3, None, ["cel"], {"x": 1}):
        StudioPage_pick(s, hostile)                          # what a browser may send: nothing changes
        assert s.style_name == "gooch", hostile
    assert all(isinstance(line, str) for line in s.status_text())


def StudioPage_pick(session, value) -> None:
    """The top bar's handler, called as a browser's event would call it."""
    import gc
    # by name: the simulation imports the page module afresh for its app
    page = next(o for o in gc.get_objects() if type(o).__name__ == "StudioPage" and o.s is session)
    page.pick_style(value)


async def test_a_workspace_saved_before_the_cel_default_still_restores_its_shaders(studio_app):
    """A workspace.json written by an earlier studio (no 'style': the editors' shaders drew) opens
    on those shaders, not on the new first style."""
    from toonshade.protocol import default_shaders
    studio, new_user = studio_app
    vs, fs = default_shaders()
    old = {"vertex": vs, "fragment": fs.replace("0.0, 0.6, 0.5", "0.7, 0.2, 0.2"), "model_name": "tri.obj",
           "model_text": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "version": 1, "saved_at": 1.7e9}
    root = studio.store.root
    for name in ("workspace.json", "current"):
        if (root / name).is_symlink() or (root / name).exists():
            (root / name).unlink()
    (root / "workspace.json").write_text(json.dumps(old))
    user = new_user()
    await user.open("/")
    s = session_of(studio)
    assert not s.uses_style and s.style_name == "editor"
    await until(lambda: s.model.name == "tri.obj", what="the saved model (read in a child process)")
    assert "0.7, 0.2, 0.2" in user.find(marker="fragment-editor").elements.pop().value
    assert user.find(marker="top-style").elements.pop().value == "editor"
    await until(lambda: s.last_image is not None, what="a frame of the old shaders")
    assert s.good == (s.vertex, s.fragment)


async def test_shader_error_is_shown_with_stage_and_line_and_fixing_clears_it(user, studio_app):
    studio, _ = studio_app
    s = await draw_with_shaders(user, studio)
    await until(lambda: s.last_image is not None, what="the first frame")
    frag = user.find(marker="fragment-editor").elements.pop()
    good = frag.value
    lines = good.splitlines()
    target = next(i for i, line in enumerate(lines) if "normalize(vNormal)" in line)
    frag.set_value("\n".join(lines[:target] + [lines[target].replace("vNormal", "vNormall")] + lines[target + 1:]))
    await until(lambda: s.shader_error is not None, what="the shader error")
    assert s.shader_error["stage"] == "fragment" and s.shader_error["line"] == target + 1
    await user.should_see(f"fragment shader, line {target + 1}")
    await user.should_see("vNormall")
    assert s.good is not None and s.good[1] == good, "the last good program is kept"
    frag.set_value(good)
    await until(lambda: s.shader_error is None, what="the error to clear")
    await user.should_not_see("vNormall")


async def test_model_text_error_names_the_place_and_keeps_the_last_model(user, studio_app):
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    await until(lambda: s.last_image is not None, what="the first frame")
    old = s.model
    editor = user.find(marker="model-editor").elements.pop()
    editor.set_value("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    await until(lambda: s.model_error is not None, what="the model error")
    assert s.model_error == "spot.obj: line 4: vertex index 9 out of range (3 vertices)"
    assert s.model is old
    await user.should_see("model: spot.obj: line 4: vertex index 9 out of range")


async def test_save_writes_the_workspace_and_a_new_tab_restores_it(user, studio_app):
    studio, new_user = studio_app
    await user.open("/")
    s = session_of(studio)
    frag = user.find(marker="fragment-editor").elements.pop()
    frag.set_value(frag.value.replace("0.0, 0.6, 0.5", "0.9, 0.6, 0.5"))
    await user.should_see("unsaved changes")
    user.find(marker="save").click()
    await user.should_see("Success")
    saved = json.loads((studio.store.root / "workspace.json").read_text())
    assert "0.9, 0.6, 0.5" in saved["fragment"]
    assert (studio.store.root / "fragment.glsl").read_text() == saved["fragment"]
    assert not s.unsaved
    other = new_user()
    await other.open("/")
    restored = [e for e in other.find(marker="fragment-editor").elements]
    assert any("0.9, 0.6, 0.5" in e.value for e in restored)


async def test_upload_reads_any_format_and_rejects_bad_files_with_a_message(user, studio_app):
    from nicegui.elements.upload_files import SmallFileUpload
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    upload = user.find(ui.upload).elements.pop()
    obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
    await upload.handle_uploads([SmallFileUpload(name="../../etc/tetra.obj", content_type="text/plain", _data=obj)])
    await until(lambda: s.model.name == "tetra.obj", what="the uploaded model")
    assert s.model.mesh.triangle_count == 4
    await user.should_see("loaded tetra.obj")
    await upload.handle_uploads([SmallFileUpload(name="broken.obj", content_type="text/plain",
                                                 _data=b"v 0 0 0\nf 1 2 3\n")])
    await user.should_see("could not read the upload: broken.obj: line 2: vertex index 2 out of range")
    assert s.model.name == "tetra.obj"


async def test_export_png_and_turntable_gif_download(user, studio_app):
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    await until(lambda: s.last_image is not None, what="the first frame")
    user.find(marker="export-png").click()
    png = await user.download.next(timeout=20)
    assert png.content[:8] == b"\x89PNG\r\n\x1a\n"
    from PIL import Image
    import io
    assert Image.open(io.BytesIO(png.content)).size == s.size
    s.resize(96, 64)                               # a small turntable keeps the test fast
    user.find(marker="export-gif").click()
    gif = await user.download.next(timeout=120)
    assert gif.content[:6] in (b"GIF89a", b"GIF87a")
    frames = Image.open(io.BytesIO(gif.content)).n_frames
    assert frames == round(2 * 3.141592653589793 * 15), frames
    user.find(marker="export-mp4").click()
    mp4 = await user.download.next(timeout=120)
    assert mp4.content[4:8] == b"ftyp"


async def test_large_models_are_summarised_not_dumped(user, studio_app, monkeypatch):
    from nicegui.elements.upload_files import SmallFileUpload

    from toonshade.studio import models
    studio, _ = studio_app
    monkeypatch.setattr(models, "EDITABLE_LIMIT", 100)
    await user.open("/")
    s = session_of(studio)
    obj = b"# a tetrahedron\n" * 10 + b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
    upload = user.find(ui.upload).elements.pop()
    await upload.handle_uploads([SmallFileUpload(name="big.obj", content_type="text/plain", _data=obj)])
    await until(lambda: s.model.name == "big.obj", what="the upload")
    assert s.model_text is None and s.model_hash is not None
    summary = user.find(marker="model-summary").elements.pop()
    assert summary.visible and "too large to edit here" in summary.content and "4 triangles" in summary.content
    await user.should_not_see(marker="model-editor")
    saved = studio.store.save(s.workspace(), s.browser_id)
    assert saved.model_text is None
    assert studio.store.read_model(saved.model_hash, saved.model_name) == obj


async def test_style_tab_switches_to_a_built_in_style_with_live_parameters(user, studio_app):
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    await until(lambda: s.last_image is not None, what="the first frame")
    picker = user.find(marker="top-style").elements.pop()
    picker.set_value("thesis")
    await until(lambda: s.style_obj is not None, what="the thesis style")
    slider = user.find(marker="param-style-threshold").elements.pop()
    frames = s.stats.frames
    slider.set_value(0.2)
    await until(lambda: s.style_obj.threshold == pytest.approx(0.2), what="the threshold")
    req = s.frame_request()
    assert req.shaders is None and req.style.threshold == pytest.approx(0.2)
    await until(lambda: s.stats.frames > frames, what="a frame with the new threshold")
    assert s.unsaved
    user.find(marker="param-style-light-azimuth").elements.pop().set_value(90)
    await until(lambda: s.style_obj.light[0] > 0.5, what="the light to turn")


async def test_browser_storage_restores_a_workspace_the_server_lacks(user, studio_app):
    import re

    studio, _ = studio_app
    from toonshade.protocol import default_shaders
    vs, fs = default_shaders()
    stored = {"vertex": vs, "fragment": fs.replace("0.0, 0.6, 0.5", "0.3, 0.3, 0.9"), "model_name": "tri.obj",
              "model_text": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "style": "editor", "params": {},
              "saved_at": 2e9}
    user.javascript_rules[re.compile(r"localStorage\.getItem.*")] = lambda m: json.dumps(stored)
    await user.open("/")
    s = session_of(studio)
    await until(lambda: s.model.name == "tri.obj", what="the restored model")
    assert "0.3, 0.3, 0.9" in user.find(marker="fragment-editor").elements.pop().value
    assert not s.uses_style and user.find(marker="top-style").elements.pop().value == "editor"
    assert not s.unsaved
    await user.should_see("restored the workspace saved in this browser")


async def test_two_tabs_edit_independently_and_save_whole_workspaces(studio_app):
    studio, new_user = studio_app
    a, b = new_user(), new_user()
    await a.open("/")
    await b.open("/")
    assert len(studio.sessions) == 2
    fa = a.find(marker="fragment-editor").elements.pop()
    fb = b.find(marker="fragment-editor").elements.pop()
    original = fb.value
    fa.set_value(fa.value.replace("0.0, 0.6, 0.5", "0.1, 0.1, 0.1"))
    await asyncio.sleep(0.2)
    assert fb.value == original, "one tab's edit reached the other"
    fb.set_value(original.replace("0.0, 0.6, 0.5", "0.2, 0.2, 0.2"))
    a.find(marker="save").click()
    b.find(marker="save").click()
    await a.should_see("Success")
    await b.should_see("Success")
    saved = json.loads((studio.store.root / "workspace.json").read_text())
    assert ("0.1, 0.1, 0.1" in saved["fragment"]) != ("0.2, 0.2, 0.2" in saved["fragment"])
    assert (studio.store.root / "fragment.glsl").read_text() == saved["fragment"]


async def test_a_slow_saved_model_never_holds_up_a_new_tab(studio_app, monkeypatch):
    """A saved workspace whose model takes long to read: a new tab opens at once on the default
    model with the saved shaders, says it is reading, then shows the saved model, not unsaved;
    the next tab gets it from the read cache at once."""
    import time as _time
    studio, new_user = studio_app
    first = new_user()
    await first.open("/")
    s = session_of(studio)
    obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
    ws = s.workspace()
    ws.model_name, ws.model_text, ws.model_hash = "slow.obj", obj, None
    ws.fragment = ws.fragment + "\n// saved marker\n"
    studio.store.save(ws, "someone-else")
    studio.store.save(ws, s.browser_id)
    real = studio.read_model
    reads = []

    def slow(data, name, *a, **k):
        if name == "slow.obj":
            reads.append(name)
            _time.sleep(4.0)                       # past NiceGUI's 3 s for a page
        return real(data, name, *a, **k)
    monkeypatch.setattr(studio, "read_model", slow)
    other = new_user()
    t0 = _time.monotonic()
    await other.open("/")
    assert _time.monotonic() - t0 < 3.0
    tab = next(t for t in studio.sessions if t is not s)
    assert "// saved marker" in tab.fragment and tab.model.name != "slow.obj"
    await other.should_see("reading the saved model slow.obj")
    await until(lambda: tab.model.name == "slow.obj", what="the saved model")
    assert tab.model.mesh.triangle_count == 4 and not tab.unsaved and tab.model_text == obj
    assert reads == ["slow.obj"]
    monkeypatch.setattr(studio, "read_model", real)       # a third tab: from the cache, read at once
    third = new_user()
    await third.open("/")
    newest = [t for t in studio.sessions if t not in (s, tab)]
    assert newest and newest[0].model.name == "slow.obj"


async def test_the_example_picker_shows_the_example_on_screen(user, studio_app):
    """The top bar's Example model picker names the shipped example the tab shows, follows a
    pick, and clears for an upload (it used to stay empty with the example on screen)."""
    from nicegui.elements.upload_files import SmallFileUpload
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    picker = user.find(marker="example-picker").elements.pop()
    assert picker.value == studio.config.default_example and s.model.name == "spot.obj"
    picker.set_value("teapot")
    await until(lambda: s.model.name == "teapot.obj", what="the picked example")
    assert picker.value == "teapot"
    upload = user.find(ui.upload).elements.pop()
    obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
    await upload.handle_uploads([SmallFileUpload(name="tetra.obj", content_type="text/plain", _data=obj)])
    await until(lambda: s.model.name == "tetra.obj", what="the upload")
    assert picker.value is None
