"""The studio end to end: the real `toonshade studio` server, driven in headless Chromium.

The steps build on each other (one server, one page), in file order:
first load (cel) -> the thesis protocol shaders from the top bar -> shader error -> fix ->
save + reload -> animate/stop -> upload -> resize -> the Style tab.
"""
from __future__ import annotations

import base64
import io
import re
import socket
import time

import numpy as np
import pytest
from PIL import Image

pytestmark = pytest.mark.browser

IMG = ".ts-image img"


def frame_src(page) -> str:
    return page.eval_on_selector(IMG, "e => e.src") or ""


def decode(src: str) -> np.ndarray:
    assert src.startswith("data:image/"), src[:60]
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(src.split(",", 1)[1]))).convert("RGB"))


def wait_for(predicate, timeout: float = 20.0, every: float = 0.1, what: str = "condition"):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(every)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def wait_new_frame(page, old: str, timeout: float = 20.0) -> str:
    return wait_for(lambda: (s := frame_src(page)) and s != old and s.startswith("data:") and s,
                    timeout, what="a new frame")


def not_background(img: np.ndarray) -> float:
    """Share of pixels that differ from the background (the frame's corner: #eeeefa for the
    thesis's shaders, white for cel)."""
    return float((np.abs(img.astype(int) - img[0, 0].astype(int)).sum(axis=2) > 30).mean())


def watch_reloads(pg) -> list[str]:
    """The reasons NiceGUI's page gives (on its console) each time it reloads itself: a lost
    connection it could not resume, which loses the page's unsaved edits."""
    reasons: list[str] = []
    pg.on("console", lambda m: m.text.startswith("reloading because") and reasons.append(m.text))
    return reasons


@pytest.fixture(scope="module")
def page(studio, browser):
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    pg = context.new_page()
    pg.reloads = watch_reloads(pg)
    pg.goto(studio.url)
    yield pg
    context.close()


@pytest.fixture(autouse=True)
def _the_page_never_reloads_itself(request, studio):
    """The steps share one page: one that reloaded itself midway fails here, with its reason
    (not three tests later, on state the reload lost)."""
    yield
    if "page" in request.fixturenames:
        pg = request.getfixturevalue("page")
        reasons, pg.reloads[:] = list(pg.reloads), []
        assert not reasons, f"the page reloaded itself: {reasons}; the server said:\n{studio.output()[-3000:]}"


def fragment_editor(page):
    page.get_by_role("tab", name="Fragment shader").click()
    return page.locator(".ts-fragment .cm-content")


def test_first_load_shows_the_cel_preview_and_a_style_picker_in_the_top_bar(page, screenshots):
    src = wait_for(lambda: frame_src(page).startswith("data:image/jpeg") and frame_src(page), what="first frame")
    img = decode(src)
    assert img.shape[0] > 100 and img.shape[1] > 100
    assert not_background(img) > 0.05, "the first frame shows no model"
    assert (img[0, 0].astype(int) > 245).all(), f"the cel style's white background, not {img[0, 0]}"
    page.locator(".ts-mode-chip", has_text="built-in style: cel").wait_for(timeout=10000)
    top = page.locator(".ts-top-style")
    assert "cel" in top.inner_text()
    header = page.locator(".q-header").bounding_box()
    assert header["height"] <= 60, f"the top bar wraps ({header['height']:.0f} px high)"
    preview = page.locator(".ts-preview").bounding_box()
    assert preview["y"] + preview["height"] <= 800 + 1, "the page is taller than the window"
    assert not page.locator(".q-dialog").count(), "an error dialog opened on first start"
    assert not page.locator(".ts-errors").is_visible()
    time.sleep(1.0)
    try:
        page.locator(".q-notification").first.wait_for(state="detached", timeout=5000)
    except Exception:                                   # noqa: BLE001 - a toast in the picture is no failure
        pass
    page.screenshot(path=str(screenshots / "studio-first-start.png"))
    top.click()
    options = page.locator(".q-menu .q-item")
    options.first.wait_for(timeout=10000)
    listed = [t.strip() for t in options.all_inner_texts()]
    assert {"cel", "ink", "sketch", "gooch", "thesis", "Thesis protocol shaders"} <= set(listed), listed
    page.keyboard.press("Escape")


def test_the_top_bar_picks_the_thesis_protocol_shaders_and_long_lines_wrap(page):
    before = frame_src(page)
    page.locator(".ts-top-style").click()
    page.get_by_role("option", name="Thesis protocol shaders").click()
    page.locator(".ts-mode-chip", has_text="user shaders").wait_for(timeout=10000)
    img = decode(wait_new_frame(page, before, timeout=30))
    assert tuple(img[0, 0]) != (255, 255, 255) and not_background(img) > 0.05
    text = fragment_editor(page).inner_text()
    assert "thesis" in text.lower() or "pass" in text
    # a line longer than the panel wraps inside it: nothing is cut off at the panel's edge
    page.get_by_role("tab", name="Vertex shader").click()
    content = page.locator(".ts-vertex .cm-content")
    assert "cm-lineWrapping" in (content.get_attribute("class") or "")
    page.locator(".ts-vertex .cm-line").last.click()
    page.keyboard.press("End")
    page.keyboard.press("Enter")
    page.keyboard.type("// a long comment line: " + "wrap " * 60)
    widest = page.evaluate("""() => {
        const ed = document.querySelector('.ts-vertex .cm-editor').getBoundingClientRect();
        const panel = document.querySelector('.ts-left').getBoundingClientRect();
        const line = [...document.querySelectorAll('.ts-vertex .cm-line')].find(l => l.textContent.includes('wrap wrap'));
        const r = line.getBoundingClientRect();
        const one = document.querySelector('.ts-vertex .cm-line').getBoundingClientRect().height;
        return {right: r.right, height: r.height, one, editor: ed.right, panel: panel.right};
    }""")
    assert widest["height"] > 2.5 * widest["one"], widest
    assert widest["right"] <= widest["editor"] + 1 <= widest["panel"] + 2, widest


def test_shader_error_shows_line_and_keeps_last_image_then_fix_updates(page, screenshots):
    good = decode(frame_src(page))
    fragment_editor(page)
    line = page.locator(".ts-fragment .cm-line", has_text="baseColor = vec3").first
    line.click()
    page.keyboard.press("End")
    for _ in range(len("0.0, 0.6, 0.5);")):
        page.keyboard.press("Backspace")
    page.keyboard.type("1.0, 0.1, 0.1)")            # no semicolon: a compile error
    errors = page.locator(".ts-errors")
    errors.wait_for(state="visible", timeout=20000)
    text = errors.inner_text()
    m = re.search(r"fragment shader, line (\d+)", text)
    assert m, text
    assert 12 <= int(m.group(1)) <= 16, text
    page.locator(".ts-fragment .ts-error-line").first.wait_for(timeout=10000)
    time.sleep(0.8)                                 # frames keep coming: the last good program
    kept = decode(frame_src(page))
    assert kept.shape == good.shape
    assert np.abs(kept.astype(int) - good.astype(int)).mean() < 2.0, "the preview lost the last good image"
    page.screenshot(path=str(screenshots / "studio-error.png"))

    before = frame_src(page)
    page.keyboard.press(";")
    errors.wait_for(state="hidden", timeout=20000)
    assert page.locator(".ts-fragment .ts-error-line").count() == 0
    fixed = decode(wait_new_frame(page, before))
    model = np.abs(fixed.astype(int) - (0xEE, 0xEE, 0xFA)).sum(axis=2) > 30
    r, g, b = (fixed[model].mean(axis=0))
    assert r > g + 40 and r > b + 40, f"the fixed shader's red base colour does not show (mean {r:.0f},{g:.0f},{b:.0f})"
    assert page.locator(".ts-unsaved").is_visible()


def test_save_then_reload_keeps_the_edits(page):
    page.get_by_role("button", name="Save").click()
    page.get_by_text("Success").first.wait_for(timeout=10000)
    wait_for(lambda: not page.locator(".ts-unsaved").is_visible(), what="unsaved mark to clear")
    stored = wait_for(lambda: page.evaluate("localStorage.getItem('toonshade.workspace')"), 5, what="local storage")
    assert stored.count("1.0, 0.1, 0.1") == 1
    page.reload()
    wait_for(lambda: frame_src(page).startswith("data:"), what="frame after reload")
    assert "1.0, 0.1, 0.1)" in fragment_editor(page).inner_text()
    page.locator(".ts-fragment .cm-line").first.click()
    page.keyboard.press("Control+s")                # the editors' shortcut saves too
    page.get_by_text("Success").first.wait_for(timeout=10000)


def test_animate_changes_the_image_and_stop_halts_it(page):
    page.get_by_role("button", name="Animate").click()
    seen = set()
    t0 = time.monotonic()
    while time.monotonic() - t0 < 2.0:
        seen.add(frame_src(page))
        time.sleep(0.05)
    assert len(seen) >= 5, f"only {len(seen)} distinct frames in 2 s of Animate"
    page.get_by_role("button", name="Stop").click()
    time.sleep(0.8)
    still = frame_src(page)
    time.sleep(1.0)
    assert frame_src(page) == still, "frames keep changing after Stop"


def test_drag_orbits_wheel_zooms_double_click_resets(page):
    page.get_by_role("button", name="Render").click()
    time.sleep(0.8)
    facing = frame_src(page)
    box = page.locator(".ts-preview").bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(cx, cy)
    page.mouse.down()
    for k in range(1, 11):
        page.mouse.move(cx + 12 * k, cy + 3 * k)
        time.sleep(0.03)
    page.mouse.up()
    turned = wait_new_frame(page, facing)
    time.sleep(0.5)
    assert np.abs(decode(frame_src(page)).astype(int) - decode(facing).astype(int)).mean() > 1.0
    page.mouse.dblclick(cx, cy)
    time.sleep(1.0)
    back = decode(frame_src(page))
    assert np.abs(back.astype(int) - decode(facing).astype(int)).mean() < 1.0, "double-click did not reset the view"
    before = frame_src(page)
    page.mouse.wheel(0, -300)
    zoomed = decode(wait_new_frame(page, before))
    assert not_background(zoomed) > not_background(back) * 1.1, "zooming in did not enlarge the model"
    assert turned


LEAVING = "(() => { const e = new Event('beforeunload', {cancelable: true}); window.dispatchEvent(e); " \
          "return e.defaultPrevented; })()"


def test_unsaved_changes_ask_before_leaving(page):
    # (headless Chromium does not show the prompt to Playwright, so the page's answer to the event is checked)
    assert page.evaluate(LEAVING) is False, "a saved workspace must not ask"
    editor = fragment_editor(page)
    page.locator(".ts-fragment .cm-line").first.click()
    page.keyboard.press("End")
    page.keyboard.type(" edited")
    wait_for(lambda: page.evaluate(LEAVING), 10, what="leaving to be questioned")
    assert page.locator(".ts-unsaved").is_visible()
    for _ in range(len(" edited")):
        page.keyboard.press("Backspace")
    wait_for(lambda: not page.evaluate(LEAVING), 10, what="the undone edit to count as saved")
    assert "edited" not in editor.inner_text()


def test_a_client_leaving_mid_animation_does_not_disturb_the_server(studio, browser, page):
    other = browser.new_context(viewport={"width": 900, "height": 700})
    p2 = other.new_page()
    p2.goto(studio.url)
    wait_for(lambda: frame_src(p2).startswith("data:"), what="the second tab's first frame")
    p2.get_by_role("button", name="Animate").click()
    time.sleep(1.0)
    other.close()                                 # gone mid-stream
    before = frame_src(page)
    page.get_by_role("button", name="Animate").click()
    wait_new_frame(page, before)
    page.get_by_role("button", name="Stop").click()
    assert studio.proc.poll() is None
    assert "Traceback" not in studio.output()


def test_upload_obj_renders_it(page, screenshots, tmp_path):
    from conftest import shared_path
    obj = shared_path("models", "classic", "fandisk.obj")
    before = frame_src(page)
    page.get_by_role("tab", name="Model").click()
    page.locator(".q-uploader input[type=file]").set_input_files(str(obj))
    page.locator(".ts-model-name", has_text="fandisk.obj").wait_for(timeout=30000)
    img = decode(wait_new_frame(page, before, timeout=30))
    assert not_background(img) > 0.05
    time.sleep(0.5)
    page.screenshot(path=str(screenshots / "studio-upload.png"))


def test_at_1024_pixels_tabs_fit_a_failed_upload_is_not_ticked_and_the_summary_wraps(studio, browser, tmp_path):
    context = browser.new_context(viewport={"width": 1024, "height": 768})
    pg = context.new_page()
    try:
        pg.goto(studio.url)
        pg.locator(".ts-image img").first.wait_for(timeout=30000)
        pane = pg.locator(".ts-left").bounding_box()
        for name in ("Vertex shader", "Fragment shader", "Model", "Style"):
            box = pg.get_by_role("tab", name=name).bounding_box()
            assert box["x"] >= pane["x"] - 0.5 and box["x"] + box["width"] <= pane["x"] + pane["width"] + 0.5, name
        pg.get_by_role("tab", name="Model").click()
        bad = tmp_path / "bad.obj"
        bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 9\n")
        pg.locator(".q-uploader input[type=file]").set_input_files(str(bad))
        pg.locator(".ts-errors", has_text="bad.obj").wait_for(timeout=30000)
        # the uploader's list empties: the file the studio refused is not left ticked off at 100 %
        wait_for(lambda: pg.locator(".q-uploader__file").count() == 0, 10, what="the refused file to leave the list")
        from conftest import shared_path
        pg.locator(".q-uploader input[type=file]").set_input_files(str(shared_path("models", "classic", "Duck.glb")))
        summary = pg.locator(".ts-model-summary")
        summary.wait_for(state="visible", timeout=30000)
        assert "bounds:" in summary.inner_text()
        clipped = summary.evaluate("el => [...el.querySelectorAll('pre, code')].some(e => e.scrollWidth > e.clientWidth + 1)")
        assert not clipped, "the model summary runs past the pane"
    finally:
        context.close()


def test_without_a_websocket_fast_typing_reaches_the_server_and_the_page_stays(studio, browser):
    """A browser whose WebSocket is refused (a proxy that blocks it; socket.io's own fallback
    after a failed connect) talks over HTTP long-polling, which batches the keystrokes typed
    while a request is under way: engine.io refused more than 16 packets in one request, the
    server dropped the connection and the page reloaded, losing the edits."""
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    context.route_web_socket(re.compile(".*"), lambda ws: ws.close())
    pg = context.new_page()
    reloads = watch_reloads(pg)
    try:
        pg.goto(studio.url)
        wait_for(lambda: frame_src(pg).startswith("data:"), 30, what="the first frame over polling")
        assert pg.evaluate("window.socket.io.engine.transport.name") == "polling"
        pg.locator(".ts-top-style").click()
        pg.get_by_role("option", name="Thesis protocol shaders").click()
        pg.locator(".ts-mode-chip", has_text="user shaders").wait_for(timeout=20000)
        fragment_editor(pg)
        line = pg.locator(".ts-fragment .cm-line", has_text="baseColor = vec3").first
        line.click()
        pg.keyboard.press("Home")
        pg.keyboard.type("// typed fast, a packet a key: " + "x" * 200 + "\n")
        line = pg.locator(".ts-fragment .cm-line", has_text="baseColor = vec3").first
        text = line.inner_text()
        line.click()
        pg.keyboard.press("End")
        for _ in range(len(text) - text.index("vec3(") - len("vec3(")):
            pg.keyboard.press("Backspace")
        time.sleep(1.0)                               # (the half-typed line's error, then the blue)
        before = frame_src(pg)
        pg.keyboard.type("0.1, 0.1, 1.0);")           # blue: neither the shipped colour nor the other tests'

        # the server compiled what the browser shows: every keystroke arrived, in order
        def blue():
            img = decode(wait_new_frame(pg, before, timeout=30))
            model = np.abs(img.astype(int) - (0xEE, 0xEE, 0xFA)).sum(axis=2) > 30
            r, g, b = img[model].mean(axis=0)
            return b > r + 40 and b > g + 40
        wait_for(blue, 60, what="the blue base colour typed over polling")
        assert not pg.locator(".ts-errors").is_visible()
        assert not reloads, reloads
        assert "Too many packets" not in studio.output()
    finally:
        context.close()


def test_a_large_paste_into_the_model_tab_reads_and_a_too_large_one_is_said(studio, browser):
    """Up to the Model tab's limit a paste reaches the server; past it (where NiceGUI's page would
    drop the message over 1 MB) the page says so instead of losing it silently."""
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    pg = context.new_page()
    try:
        pg.goto(studio.url)
        pg.locator(".ts-image img").first.wait_for(timeout=30000)
        pg.get_by_role("tab", name="Model").click()
        pg.locator(".ts-model-editor .cm-content").wait_for(timeout=10000)
        n = 130
        rows = [f"v {x} {y} {(x * y) % 5}.123456" for y in range(n) for x in range(n)]
        rows += [f"f {y * n + x + 1} {y * n + x + 2} {(y + 1) * n + x + 1}" for y in range(n - 1) for x in range(n - 1)]
        text = "\n".join(rows) + "\n"
        from toonshade.studio.models import EDITABLE_LIMIT
        assert 0.7 * EDITABLE_LIMIT < len(text) < EDITABLE_LIMIT, len(text)
        paste = """([t]) => { const el = document.querySelector('.ts-model-editor .cm-content'); el.focus();
            const dt = new DataTransfer(); dt.setData('text/plain', t);
            el.dispatchEvent(new ClipboardEvent('paste', {clipboardData: dt, bubbles: true, cancelable: true})); }"""
        pg.locator(".ts-model-editor .cm-content").press("Control+a")
        pg.evaluate(paste, [text])
        triangles = f"{(n - 1) * (n - 1):,} triangles"
        pg.locator(".ts-model-name", has_text=triangles).wait_for(timeout=60000)
        pg.locator(".ts-model-editor .cm-content").press("Control+a")
        pg.evaluate(paste, [text * 2])
        pg.locator(".q-notification", has_text="more than the Model tab edits").wait_for(timeout=30000)
    finally:
        context.close()


def pick(page, label: str, option: str) -> None:
    page.locator(".ts-model-options").get_by_label(label).click()
    page.get_by_role("option", name=option, exact=True).click()


def test_model_tab_normals_and_up_axis_reload_the_model(page, studio, screenshots):
    """bunny.ply has no normals: the shaders draw r73's (flat) by default, auto smooths it; up z turns it."""
    from conftest import shared_path
    page.get_by_role("tab", name="Model").click()
    before = frame_src(page)
    page.locator(".q-uploader input[type=file]").set_input_files(str(shared_path("models", "classic", "bunny.ply")))
    page.locator(".ts-model-name", has_text="bunny.ply").wait_for(timeout=30000)
    wait_new_frame(page, before, timeout=30)
    options = page.locator(".ts-model-options")
    assert "default (file)" in options.inner_text()          # the user shaders: r73's normals
    time.sleep(0.5)
    flat = decode(frame_src(page))
    before = frame_src(page)
    pick(page, "Normals", "auto")
    time.sleep(1.0)
    smooth = decode(wait_new_frame(page, before, timeout=30))
    assert np.abs(smooth.astype(int) - flat.astype(int)).mean() > 0.5
    time.sleep(0.8)                                    # (the frame for the final size)
    try:
        page.locator(".q-notification").first.wait_for(state="detached", timeout=10000)
    except Exception:                                   # noqa: BLE001 - a toast in the picture is no failure
        pass
    page.screenshot(path=str(screenshots / "studio-model.png"))
    before = frame_src(page)
    pick(page, "Up axis", "z")
    turned = decode(wait_new_frame(page, before, timeout=30))
    assert np.abs(turned.astype(int) - smooth.astype(int)).mean() > 2.0
    pick(page, "Up axis", "the file's (y)")
    pick(page, "Normals", "default (file)")
    out = studio.output()
    assert "Traceback" not in out and "FramingWarning" not in out and "--camera fit" not in out, out[-2000:]


def test_preview_follows_the_window_size(page):
    def natural():
        return page.eval_on_selector(IMG, "e => [e.naturalWidth, e.naturalHeight]")
    w0, h0 = natural()
    page.set_viewport_size({"width": 1000, "height": 620})
    w1, h1 = wait_for(lambda: (n := natural()) and n[0] < w0 - 50 and n, what="a smaller frame")
    box = page.locator(".ts-preview").bounding_box()
    assert abs(w1 - box["width"]) <= 2 and abs(h1 - box["height"]) <= 2, (w1, h1, box)
    page.set_viewport_size({"width": 1280, "height": 800})


def dark_share(img: np.ndarray) -> float:
    """Share of nearly black pixels (ink lines)."""
    return float((img.astype(int).sum(axis=2) < 3 * 90).mean())


def test_a_nested_style_parameter_changes_the_image(page, screenshots):
    before = frame_src(page)
    page.get_by_label("Example model").click()
    page.get_by_role("option", name="spot").click()
    wait_new_frame(page, before, timeout=30)
    page.get_by_role("tab", name="Style").click()
    before = frame_src(page)
    page.locator(".ts-top-style").click()                                  # the one style picker
    page.get_by_role("option", name="cel", exact=True).click()
    page.locator(".ts-mode-chip", has_text="built-in style: cel").wait_for(timeout=10000)
    cel = decode(wait_new_frame(page, before, timeout=30))
    time.sleep(1.0)                                     # the frame for the final size and view
    cel = decode(frame_src(page))
    group = page.locator(".ts-group-lines")
    group.wait_for(timeout=10000)
    assert group.get_by_text("line width in output pixels").is_visible(), "the Lines group is not open"
    for name in ("tone", "hatching", "paper"):
        assert page.locator(f".ts-group-{name}").count() == 1, f"no {name} group"
    track = page.locator(".ts-param-lines-width .q-slider__track-container")
    box = track.bounding_box()
    before = frame_src(page)
    track.click(position={"x": box["width"] * 0.98, "y": box["height"] / 2})    # lines.width to ~12 px
    wide = decode(wait_new_frame(page, before, timeout=20))
    time.sleep(0.8)
    wide = decode(frame_src(page))
    assert dark_share(wide) > 1.3 * dark_share(cel) + 0.005, (dark_share(cel), dark_share(wide))
    # a refused value: named, and the preview keeps the last good image
    field = page.locator(".ts-param-tone-thresholds input")
    page.locator(".ts-group-tone .q-expansion-item__container > .q-item").first.click()
    field.wait_for(state="visible", timeout=10000)
    field.fill("0.9, 0.1")
    errors = page.locator(".ts-errors")
    errors.wait_for(state="visible", timeout=10000)
    assert "tone.thresholds" in errors.inner_text()
    kept = decode(frame_src(page))
    assert np.abs(kept.astype(int) - wide.astype(int)).mean() < 2.0
    field.fill("")
    errors.wait_for(state="hidden", timeout=10000)
    before = frame_src(page)
    page.get_by_role("button", name="Reset").click()              # the preset's own values again
    wait_new_frame(page, before)
    page.locator(".ts-group-general .q-expansion-item__container > .q-item").first.click()   # the nested groups
    page.evaluate("document.querySelector('.ts-style-heading').scrollIntoView({block: 'start'})")
    time.sleep(1.0)
    try:
        page.locator(".q-notification").first.wait_for(state="detached", timeout=10000)
    except Exception:                                   # noqa: BLE001 - a toast in the picture is no failure
        pass
    page.screenshot(path=str(screenshots / "studio-style.png"))
    page.get_by_role("tab", name="Fragment shader").click()
    banner = page.locator(".ts-unused-fragment")
    banner.wait_for(state="visible", timeout=10000)
    assert "built-in style 'cel'" in banner.inner_text()
    before = frame_src(page)
    banner.get_by_role("button", name="Draw with these shaders").click()
    banner.wait_for(state="hidden", timeout=10000)
    page.locator(".ts-mode-chip", has_text="user shaders").wait_for(timeout=10000)
    wait_new_frame(page, before)


def non_loopback_address() -> str | None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(("10.255.255.255", 1))          # no packet is sent; picks the outgoing interface
            addr = s.getsockname()[0]
        except OSError:
            return None
    return None if addr.startswith("127.") else addr


def test_default_server_does_not_answer_beyond_loopback(studio):
    addr = non_loopback_address()
    if addr is None:
        pytest.skip("this machine has no non-loopback IPv4 address")
    with socket.socket() as s:
        s.settimeout(2)
        assert s.connect_ex((addr, studio.port)) != 0, f"the studio answers on {addr}:{studio.port}"
    with socket.create_connection(("127.0.0.1", studio.port), timeout=2):
        pass
