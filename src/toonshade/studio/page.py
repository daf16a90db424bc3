"""The studio page: the thesis's layout (editor tabs left, preview right) in NiceGUI widgets."""
from __future__ import annotations

import asyncio
import json
import logging
import re
from typing import Any

from nicegui import Client, app, events, ui
from nicegui.client import ClientConnectionTimeout

from ..mesh.errors import ModelError
from . import exports, style_tab
from .models import EDITABLE_LIMIT, language_for, summary
from .session import Session
from .upload_limit import human_size
from .workspace import Workspace, WorkspaceError

log = logging.getLogger("toonshade.studio")

LOCAL_KEY = "toonshade.workspace"
LOCAL_LIMIT = 4 * 1024 * 1024          # browsers keep about 5 MB per origin
_BROWSER_ID = re.compile(r"^[A-Za-z0-9_-]{1,64}$")

CSS = """
.nicegui-content { padding: 0 !important; }
.ts-main { height: calc(100vh - 48px); }
.ts-left { height: 100%; display: flex; flex-direction: column; }
.ts-panels { flex: 1 1 auto; min-height: 0; }
.ts-panels .q-tab-panel { height: 100%; padding: 0; }
.ts-editor { height: 100%; }
.ts-editor .cm-editor { height: 100%; }
.ts-error-line { background: rgba(255, 60, 60, 0.25); }
.ts-right { height: 100%; display: flex; flex-direction: column; }
.ts-preview { position: relative; flex: 1 1 auto; min-height: 0; overflow: hidden; background: #eeeefa; }
.ts-preview > .nicegui-interactive-image, .ts-preview > div { position: absolute; inset: 0; }
.ts-preview img { object-fit: contain; }
.ts-shader-panel { height: 100%; display: flex; flex-direction: column; }
.ts-shader-panel > .ts-editor { flex: 1 1 auto; min-height: 0; height: auto; }
.ts-unused .cm-editor { opacity: 0.55; }
.ts-preview > .ts-mode-chip { position: absolute; inset: 6px auto auto 8px; z-index: 2; pointer-events: none; }
"""

# Sizing and leaving hooks; the widgets are NiceGUI's.
JS = """
<script>
window.tsDirty = false;
window.addEventListener('beforeunload', (e) => { if (window.tsDirty) { e.preventDefault(); e.returnValue = ''; } });
window.tsObserve = (id) => {
  const el = document.getElementById(id);
  if (!el || el.tsObserved) return;
  el.tsObserved = true;
  let timer = null;
  new ResizeObserver(() => {
    clearTimeout(timer);
    timer = setTimeout(() => {
      const r = el.getBoundingClientRect();
      emitEvent('ts_resize', {width: Math.round(r.width), height: Math.round(r.height)});
    }, 60);
  }).observe(el);
  const r = el.getBoundingClientRect();
  emitEvent('ts_resize', {width: Math.round(r.width), height: Math.round(r.height)});
};
</script>
"""


def browser_id() -> str:
    bid = str(app.storage.browser.get("id", ""))
    return bid if _BROWSER_ID.match(bid) else "anonymous"


def register(studio) -> None:
    @ui.page("/", title="toonshade studio")
    async def index(client: Client) -> None:
        await build(studio, client)


async def build(studio, client: Client) -> None:
    ui.add_css(CSS)
    ui.add_body_html(JS)
    bid = browser_id()
    ws, model, digest, problem = await asyncio.to_thread(studio.initial_workspace, bid)   # may parse a big model
    saved_at = ws.saved_at
    s = Session(studio, bid, ws, model, digest)

    # -- header: model picker, Render / Animate / Stop, live, Save, Export
    with ui.header().classes("items-center gap-2 py-1 px-3 bg-slate-800"):
        ui.label("toonshade studio").classes("text-lg font-bold mr-4")
        names = studio.example_names()
        picker = ui.select({n: n for n in names}, label="Example model", value=None,
                           on_change=lambda e: pick_example(e.value)).props("dense dark outlined options-dense") \
            .classes("w-40").mark("example-picker")
        ui.button("Render", icon="photo_camera", on_click=lambda: s.render_still()).props("unelevated") \
            .tooltip("a still, the model facing the camera (Ctrl+Enter in an editor)").mark("render")
        ui.button("Animate", icon="play_arrow", on_click=lambda: s.animate()).props("unelevated") \
            .tooltip("turn at 1 rad/s about the model's own axis").mark("animate")
        ui.button("Stop", icon="stop", on_click=lambda: s.stop()).props("unelevated").mark("stop")
        ui.switch("Live", value=True, on_change=lambda e: s.set_live(bool(e.value))) \
            .props("dark").tooltip("apply edits as you type; off: on Render").mark("live")
        ui.space()
        unsaved = ui.badge("unsaved changes", color="orange").classes("ts-unsaved").mark("unsaved")
        ui.button("Save", icon="save", on_click=lambda: save()).props("unelevated color=green") \
            .tooltip("browser storage + workspace directory (Ctrl+S in an editor)").mark("save")
        with ui.row().classes("items-center gap-1 no-wrap ts-export-progress").mark("export-progress") as progress_box:
            progress_label = ui.label("").classes("text-xs").mark("export-progress-label")
            progress_bar = ui.linear_progress(value=0.0, show_value=False, size="8px", color="amber") \
                .classes("w-32").mark("export-progress-bar")
        progress_box.set_visibility(False)
        with ui.button("Export", icon="download").props("unelevated").mark("export"):
            with ui.menu():
                ui.menu_item("PNG image", on_click=lambda: export_png()).mark("export-png")
                ui.menu_item("Turntable GIF", on_click=lambda: export_turntable(".gif")).mark("export-gif")
                ui.menu_item("Turntable MP4", on_click=lambda: export_turntable(".mp4")).mark("export-mp4")

    def unused_banner(stage: str):
        with ui.row().classes("w-full items-center gap-2 px-2 py-1 bg-amber-100 text-amber-900 text-sm "
                              f"ts-unused-banner ts-unused-{stage}").mark(f"shader-unused-{stage}") as row:
            label = ui.label("").classes("flex-1")
            ui.button("Draw with these shaders", on_click=lambda: use_shaders()) \
                .props("dense flat no-caps color=brown").mark(f"use-shaders-{stage}")
        row.label = label
        return row

    # Ctrl/Cmd+S saves, Ctrl/Cmd+Enter renders, from inside the editors
    keys = {"Mod-s": lambda _: save(), "Mod-Enter": lambda _: s.render_still()}

    # -- body: tabs left, preview right
    with ui.splitter(value=42).classes("w-full ts-main") as splitter:
        with splitter.before:
            with ui.element("div").classes("ts-left w-full"):
                with ui.tabs().props("dense align=left").classes("w-full") as tabs:
                    t_vert = ui.tab("Vertex shader")
                    t_frag = ui.tab("Fragment shader")
                    t_model = ui.tab("Model")
                    t_style = ui.tab("Style")
                with ui.tab_panels(tabs, value=t_frag).props("keep-alive").classes("w-full ts-panels"):
                    banners = []
                    with ui.tab_panel(t_vert):
                        with ui.element("div").classes("ts-shader-panel w-full") as vert_panel:
                            banners.append(unused_banner("vertex"))
                            vert = ui.codemirror(s.vertex, language="C++", on_change=lambda e: s.set_shader("vertex", e.value), keymap=keys) \
                                .classes("ts-editor ts-vertex").mark("vertex-editor")
                    with ui.tab_panel(t_frag):
                        with ui.element("div").classes("ts-shader-panel w-full") as frag_panel:
                            banners.append(unused_banner("fragment"))
                            frag = ui.codemirror(s.fragment, language="C++", on_change=lambda e: s.set_shader("fragment", e.value), keymap=keys) \
                                .classes("ts-editor ts-fragment").mark("fragment-editor")
                    with ui.tab_panel(t_model):
                        with ui.column().classes("w-full h-full gap-1 p-1"):
                            with ui.row().classes("w-full items-center gap-2"):
                                model_label = ui.label().classes("ts-model-name text-sm text-gray-700").mark("model-name")
                                ui.upload(label=f"Upload or drop a model (up to {human_size(studio.config.max_upload)})",
                                          auto_upload=True, max_file_size=studio.config.max_upload,
                                          on_upload=lambda e: on_upload(e), on_rejected=lambda: rejected()) \
                                    .props("dense flat bordered accept=.json,.js,.obj,.ply,.stl,.off,.gltf,.glb,.3mf") \
                                    .classes("w-80").mark("upload")
                            model_editor = ui.codemirror("", language="JSON", on_change=lambda e: model_edited(e.value)) \
                                .classes("ts-editor ts-model-editor w-full").style("flex: 1 1 auto; min-height: 0").mark("model-editor")
                            model_summary = ui.code("", language="text").classes("w-full").mark("model-summary")
                    with ui.tab_panel(t_style).style("overflow-y: auto"):
                        style_box = ui.column().classes("w-full p-3 gap-3")
                error_box = ui.label("").classes("ts-errors text-red-800 bg-red-50 border-t-2 border-red-400 "
                                                 "text-sm whitespace-pre-wrap px-2 py-1").mark("errors")
        with splitter.after:
            with ui.element("div").classes("ts-right w-full"):
                with ui.element("div").classes("ts-preview") as preview:
                    mode_chip = ui.badge("", color="indigo").classes("ts-mode-chip text-sm").mark("mode-chip")
                    image = ui.interactive_image(events=["mousedown", "dblclick"],
                                                 on_mouse=lambda e: mouse(e)).classes("ts-image").mark("preview")
                info = ui.label("").classes("ts-frame-info text-xs text-gray-600 px-2").mark("frame-info")

    # -- frame and status plumbing
    def show_frame(src: str) -> None:
        image.set_source(src)
        info.set_text(f"{s.size[0]}×{s.size[1]} · {s.stats.last_render_ms:.0f} ms render · "
                      f"{s.stats.last_total_ms:.0f} ms total · frame {s.seq} · "
                      f"drag: orbit, wheel: zoom, double-click: reset")

    shown_marks: dict[str, Any] = {"vertex": None, "fragment": None, "dirty": None}

    def show_status() -> None:
        lines = s.status_text()
        error_box.set_text("\n".join(lines))
        error_box.set_visibility(bool(lines))
        stage, line, message = s.error_lines()
        for name, editor in (("vertex", vert), ("fragment", frag)):
            want = line if stage == name and line else None
            if shown_marks[name] != want:
                shown_marks[name] = want
                # through the component's methods, not its props: a prop update re-sends the whole
                # editor value, which would undo keystrokes typed since (the user is typing right now)
                editor.run_method("setDecorations", [{"kind": "line", "line": want, "class": "ts-error-line"}] if want else [])
                editor.run_method("setLineTooltips", {str(want): message} if want else {})
        if shown_marks.get("model") != s.model.key:        # the Model tab's text was parsed again
            show_model_label()
        dirty = s.unsaved
        unsaved.set_visibility(dirty)
        if client.has_socket_connection and shown_marks.get("dirty") != dirty:
            shown_marks["dirty"] = dirty
            client.run_javascript(f"window.tsDirty = {'true' if dirty else 'false'};")
        show_mode()

    shown_mode: dict[str, Any] = {"mode": None}

    def show_mode() -> None:
        """Make plain what draws: a built-in style (the shader tabs say they are unused) or the user's shaders."""
        mode = s.style_name if s.uses_style else None
        if shown_mode.get("set") and shown_mode["mode"] == mode:
            return
        shown_mode["mode"], shown_mode["set"] = mode, True
        for banner in banners:
            banner.set_visibility(mode is not None)
            if mode is not None:
                banner.label.set_text(f"Not used: the built-in style '{mode}' draws the preview "
                                      f"(Style tab). These shaders draw again when you switch back.")
        for panel in (vert_panel, frag_panel):
            if mode is not None:
                panel.classes(add="ts-unused")
            else:
                panel.classes(remove="ts-unused")
        mode_chip.set_text(f"built-in style: {mode}" if mode is not None else "user shaders")
        mode_chip.props(f"color={'deep-orange' if mode is not None else 'indigo'}")

    def use_shaders() -> None:
        from .app import EDITOR
        s.set_style(EDITOR)
        style_tab.build(style_box, s, show_mode)
        show_mode()

    def show_shaders(vertex: str, fragment: str) -> None:
        vert.set_value(vertex)
        frag.set_value(fragment)

    s.show_frame, s.show_status, s.show_shaders = show_frame, show_status, show_shaders
    def notify_tab(text: str, kind: str) -> None:
        """A toast from the tab's background render loop: NiceGUI finds no slot there, so in the
        page's own client (its layout) explicitly."""
        if s.closed or client.is_deleted:
            return
        with client:
            ui.notify(text, type=kind, position="top", timeout=6000)

    s.notify = notify_tab

    def show_model_label() -> None:
        """The model's name, counts and the readers' warnings (a material library not found...)."""
        shown_marks["model"] = s.model.key
        notes = "".join(f" · {n}" for n in s.model.notes)
        model_label.set_text(f"{s.model.name}: {s.model.mesh.vertex_count:,} vertices, "
                             f"{s.model.mesh.triangle_count:,} triangles{notes}")

    def show_model() -> None:
        name = s.model.name
        show_model_label()
        if s.model_text is not None:
            model_editor.set_language(language_for(name))
            model_editor.set_value(s.model_text)
            model_editor.set_visibility(True)
            model_summary.set_visibility(False)
        else:
            model_summary.set_content(summary(s.model) + f"\n\n(the Model tab shows text models up to "
                                      f"{human_size(EDITABLE_LIMIT)}; this one is summarised)")
            model_editor.set_visibility(False)
            model_summary.set_visibility(True)

    model_updating = {"on": False}

    def model_edited(text: str) -> None:
        if model_updating["on"] or text == s.model_text:
            return
        s.set_model_text(text)

    def refresh_model_tab() -> None:
        model_updating["on"] = True
        try:
            show_model()
        finally:
            model_updating["on"] = False

    style_tab.build(style_box, s, show_mode)
    refresh_model_tab()
    show_status()
    show_mode()

    # -- events
    def mouse(e: events.MouseEventArguments) -> None:
        if e.type == "dblclick":
            s.view.reset()
            s.request()
        elif e.type == "mousedown":
            s.view.release()

    def drag(e: events.GenericEventArguments) -> None:
        a = e.args or {}
        if s.view.drag(float(a.get("clientX", 0)), float(a.get("clientY", 0)), int(a.get("buttons", 0))):
            s.request()

    def wheel(e: events.GenericEventArguments) -> None:
        s.view.wheel(float((e.args or {}).get("deltaY", 0)))
        s.request()

    image.on("mousemove", drag, ["clientX", "clientY", "buttons"], throttle=0.03)
    image.on("wheel", wheel, ["deltaY"], throttle=0.03)
    image.on("loaded", lambda _: s.frame_loaded(), ["width"])
    ui.on("ts_resize", lambda e: s.resize((e.args or {}).get("width", 640), (e.args or {}).get("height", 480)))

    async def pick_example(name: str | None) -> None:
        if not name:
            return
        try:
            model, digest = await asyncio.to_thread(studio.example, name)
        except ModelError as exc:
            ui.notify(str(exc), type="negative")
            return
        s.use_model(model, digest)
        refresh_model_tab()
        picker.set_value(None)

    async def on_upload(e: events.UploadEventArguments) -> None:
        f = e.file
        if f.size() > studio.config.max_upload:
            ui.notify(f"{f.name}: {human_size(f.size())} is over the upload limit of "
                      f"{human_size(studio.config.max_upload)}", type="negative")
            return
        data = await f.read()
        try:
            model = await asyncio.to_thread(studio.read_model, data, f.name)     # no side files: never the disk
        except ModelError as exc:
            ui.notify(f"could not read the upload: {exc}", type="negative", multi_line=True, timeout=10000)
            s.model_error = str(exc)
            show_status()
            return
        digest = await asyncio.to_thread(studio.store.store_model, data, model.name) if model.text is None else None
        s.use_model(model, digest)
        refresh_model_tab()
        ui.notify(f"loaded {model.name}: {model.mesh.triangle_count:,} triangles", type="positive")

    def rejected() -> None:
        ui.notify(f"that file is over the upload limit of {human_size(studio.config.max_upload)} "
                  f"(start the studio with --max-upload to allow more)", type="negative")

    async def save() -> None:
        ws = s.workspace()
        try:
            saved = await asyncio.to_thread(studio.store.save, ws, s.browser_id)
        except (OSError, WorkspaceError) as exc:
            ui.notify(f"could not save the workspace: {exc}", type="negative")
            return
        blob = json.dumps(saved.to_json())
        stored_locally = len(blob) <= LOCAL_LIMIT
        if stored_locally:
            client.run_javascript(f"localStorage.setItem({json.dumps(LOCAL_KEY)}, {json.dumps(blob)});")
        s.mark_saved()
        where = "browser storage and the workspace directory" if stored_locally else \
            "the workspace directory (too large for browser storage)"
        ui.notify(f"Success — workspace saved to {where}", type="positive", position="top")
        log.info("workspace saved to %s", studio.store.root)

    async def export_png() -> None:
        await deliver(exports.png(studio, s))

    async def export_turntable(suffix: str) -> None:
        what = suffix.lstrip(".").upper()
        if s.export_progress is not None:
            ui.notify(f"a turntable {s.export_progress[0]} is being rendered; wait for it to finish", type="warning")
            return
        ui.notify(f"rendering a turntable ({what}); the preview stays live meanwhile", type="info")

        def progress(done: int, total: int) -> None:
            s.export_progress = (what, done, total)
            progress_label.set_text(f"{what} {done}/{total}")
            progress_bar.set_value(done / total if total else 0.0)

        s.export_progress = (what, 0, 0)
        progress_label.set_text(f"{what} starting…")
        progress_bar.set_value(0.0)
        progress_box.set_visibility(True)
        try:
            await deliver(exports.turntable(studio, s, suffix, progress))
        finally:
            s.export_progress = None
            progress_box.set_visibility(False)

    async def deliver(job) -> None:
        try:
            out = await job
        except exports.ExportFailed as exc:
            ui.notify(str(exc), type="negative")
            return
        ui.download.content(out.data, out.filename, out.mime)

    async def apply_workspace(ws: Workspace) -> None:
        """Browser storage holds a newer save than the server (e.g. a new --workspace directory)."""
        try:
            model, digest = await asyncio.to_thread(studio.model_of, ws)
        except (ModelError, WorkspaceError) as exc:
            ui.notify(f"browser storage holds a workspace whose model does not read: {exc}", type="warning")
            return
        vert.set_value(ws.vertex)
        frag.set_value(ws.fragment)
        s.style_name = ws.style
        s.restore_params(ws.params)
        s.use_model(model, digest)
        s.model_text = ws.model_text if ws.model_text is not None else None
        refresh_model_tab()
        style_tab.build(style_box, s, show_mode)
        show_mode()
        s.mark_saved()
        ui.notify("restored the workspace saved in this browser", type="info")

    client.on_disconnect(lambda: s.set_connected(False))
    client.on_connect(lambda: s.set_connected(True))
    client.on_delete(s.close)
    s.start()

    # -- after the page is up: size, local storage, first-run notices. A page whose browser never
    # connects (a script that fetched it to post an upload) is closed with its model.
    try:
        await client.connected(timeout=studio.config.connect_timeout_s)
    except ClientConnectionTimeout:
        log.info("a page was never connected to within %g s: closed", studio.config.connect_timeout_s)
        if not client.is_deleted:
            client.delete()
        return
    if client.is_deleted:
        return
    s.set_connected(True)
    client.run_javascript(f"tsObserve('c{preview.id}')")
    if problem:
        ui.notify(problem, type="warning", multi_line=True, timeout=10000)
    try:
        stored = await client.run_javascript(f"localStorage.getItem({json.dumps(LOCAL_KEY)})", timeout=5)
    except TimeoutError:
        stored = None
    local = _local_workspace(stored) if stored else None
    if local is not None and local.saved_at > saved_at:
        await apply_workspace(local)


def _local_workspace(stored: str) -> Workspace | None:
    """A workspace from browser storage (untrusted: validated), or None."""
    try:
        return Workspace.from_json(json.loads(stored), "browser storage")
    except (ValueError, WorkspaceError):
        return None
