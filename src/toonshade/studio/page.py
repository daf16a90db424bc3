"""The studio page: the thesis's layout (editor tabs left, preview right) in NiceGUI widgets."""
from __future__ import annotations

import asyncio
import json
import logging
import math
import re
from typing import Any

from nicegui import Client, app, events, ui
from nicegui.client import ClientConnectionTimeout

from ..mesh.errors import ModelError
from . import exports, style_tab
from .app import EDITOR, style_names
from ..mesh.load import AUTO_CREASE_ANGLE, NORMALS, normals_for
from ..mesh.orient import UP_AXES
from .model_options import DEFAULT, MAX_CREASE_ANGLE
from .models import EDITABLE_LIMIT, language_for, summary
from .session import Session
from .upload_limit import human_size
from .view import ANIMATE_DEG_PER_S
from .workspace import Workspace, WorkspaceError

log = logging.getLogger("toonshade.studio")

LOCAL_KEY = "toonshade.workspace"
#: how long a new tab waits for its saved model before it opens on the default one and reads on
QUICK_READ_S = 1.0
LOCAL_LIMIT = 4 * 1024 * 1024          # browsers keep about 5 MB per origin
_BROWSER_ID = re.compile(r"^[A-Za-z0-9_-]{1,64}$")
SHADERS_LABEL = "Thesis protocol shaders"
#: after the upload's request has been answered (the browser then marks the file done)
UPLOAD_LIST_CLEAR_S = 0.5

CSS = """
.nicegui-content { padding: 0 !important; }
.ts-main { height: calc(100vh - 48px); }
.ts-header { min-height: 48px; }
.ts-left { height: 100%; display: flex; flex-direction: column; min-width: 0; overflow: hidden; }
.ts-panels { flex: 1 1 auto; min-height: 0; }
.ts-panels .q-tab-panel { height: 100%; padding: 0; }
.ts-editor { height: 100%; width: 100%; min-width: 0; }
.ts-editor .cm-editor { height: 100%; max-width: 100%; }
.ts-editor .cm-scroller { overflow: auto; }
.ts-error-line { background: rgba(255, 60, 60, 0.25); }
.ts-right { height: 100%; display: flex; flex-direction: column; }
.ts-preview { position: relative; flex: 1 1 auto; min-height: 0; overflow: hidden; background: #eeeefa; }
.ts-preview > .nicegui-interactive-image, .ts-preview > div { position: absolute; inset: 0; }
.ts-preview img { object-fit: contain; }
.ts-shader-panel { height: 100%; display: flex; flex-direction: column; }
.ts-shader-panel > .ts-editor { flex: 1 1 auto; min-height: 0; height: auto; }
.ts-unused .cm-editor { opacity: 0.55; }
.ts-left .q-tab { padding: 0 10px; min-width: 0; }
.ts-model-summary pre, .ts-model-summary code { white-space: pre-wrap; overflow-wrap: anywhere; }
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
        await StudioPage(studio, client).build()


class StudioPage:
    """One tab's page: the widgets and their handlers, over that tab's :class:`Session`.

    :meth:`build` lays the page out and starts the session; every handler is a
    method here that turns a widget's event into a Session call (the Session
    holds what the user edits and draws; the page only shows it). What the
    page itself remembers is what it last showed (``_shown``), so that it sends
    the browser only what changed.
    """

    def __init__(self, studio, client: Client):
        self.studio = studio
        self.client = client
        self.s: Session | None = None
        self.saved_at = 0.0
        self.problem: str | None = None
        self.banners: list = []
        self._shown: dict[str, Any] = {"vertex": None, "fragment": None, "dirty": None, "model": None}
        self._mode_shown = False
        self._mode: str | None = None
        self._model_updating = False
        self._options_updating = False

    # -- layout
    async def build(self) -> None:
        studio = self.studio
        ui.add_css(CSS)
        ui.add_body_html(JS)
        bid = browser_id()
        # the saved workspace's own model: read now if it takes under QUICK_READ_S, else the page
        # opens on the default model and the read goes on (a slow model holds up no new visitor)
        ws, model, digest, self.problem, pending = await asyncio.to_thread(studio.initial_workspace, bid, False)
        self.pending = None
        if pending is not None:
            read = asyncio.ensure_future(asyncio.to_thread(studio.model_of, pending))
            await asyncio.wait({read}, timeout=QUICK_READ_S)
            if not read.done():
                self.pending = (pending, read)
            elif read.exception() is not None:
                self.problem = f"the saved workspace's model does not read: {read.exception()}"
            else:
                ws, (model, digest) = pending, read.result()
        self.saved_at = ws.saved_at
        self.s = s = Session(studio, bid, ws, model, digest)
        self._header()
        self._body()
        s.show_frame, s.show_status, s.show_shaders = self.show_frame, self.show_status, self.show_shaders
        s.notify = self.notify_tab
        self.rebuild_style_tab()
        self.refresh_model_tab()
        self.show_status()
        self.show_mode()
        self._events()
        s.start()
        await self._after_connect()

    def _header(self) -> None:
        """Style picker, model picker, Render / Animate / Stop, live, Save, Export."""
        s = self.s
        with ui.header().classes("items-center gap-2 py-1 px-3 bg-slate-800 no-wrap ts-header"):
            ui.label("toonshade studio").classes("text-lg font-bold mr-2 whitespace-nowrap")
            self.style_picker = ui.select(self.style_options(), label="Style", value=self._drawn_style(),
                                          on_change=lambda e: self.pick_style(e.value)) \
                .props("dense dark outlined options-dense").classes("w-52 ts-top-style").style("min-width: 11rem").mark("top-style")
            self.picker = ui.select({n: n for n in self.studio.example_names()}, label="Example model",
                                    value=self.shown_example(),
                                    on_change=lambda e: self.pick_example(e.value)) \
                .props("dense dark outlined options-dense").classes("w-40").style("min-width: 9rem").mark("example-picker")
            ui.button("Render", icon="photo_camera", on_click=lambda: s.render_still()).props("unelevated dense no-caps").classes("px-2") \
                .tooltip("a still, the model facing the camera (Ctrl+Enter in an editor)").mark("render")
            ui.button("Animate", icon="play_arrow", on_click=lambda: s.animate()).props("unelevated dense no-caps").classes("px-2") \
                .tooltip(f"turn at the thesis's {ANIMATE_DEG_PER_S:.3g} degrees a second (1 rad/s) about the "
                         "model's own axis; a glTF with an animation clip plays its clip").mark("animate")
            ui.button("Stop", icon="stop", on_click=lambda: s.stop()).props("unelevated dense no-caps").classes("px-2").mark("stop")
            ui.switch("Live", value=True, on_change=lambda e: s.set_live(bool(e.value))) \
                .props("dark").tooltip("apply edits as you type; off: on Render").mark("live")
            ui.space()
            self.unsaved = ui.badge("unsaved changes", color="orange").classes("ts-unsaved").mark("unsaved")
            ui.button("Save", icon="save", on_click=self.save).props("unelevated dense no-caps color=green").classes("px-2") \
                .tooltip("browser storage + workspace directory (Ctrl+S in an editor)").mark("save")
            with ui.row().classes("items-center gap-1 no-wrap ts-export-progress").mark("export-progress") \
                    as self.progress_box:
                self.progress_label = ui.label("").classes("text-xs").mark("export-progress-label")
                self.progress_bar = ui.linear_progress(value=0.0, show_value=False, size="8px", color="amber") \
                    .classes("w-32").mark("export-progress-bar")
            self.progress_box.set_visibility(False)
            with ui.button("Export", icon="download").props("unelevated dense no-caps").classes("px-2").mark("export"):
                with ui.menu():
                    ui.menu_item("PNG image", on_click=self.export_png).mark("export-png")
                    ui.menu_item("Turntable GIF", on_click=lambda: self.export_turntable(".gif")).mark("export-gif")
                    ui.menu_item("Turntable MP4", on_click=lambda: self.export_turntable(".mp4")).mark("export-mp4")

    def _unused_banner(self, stage: str):
        with ui.row().classes("w-full items-center gap-2 px-2 py-1 bg-amber-100 text-amber-900 text-sm "
                              f"ts-unused-banner ts-unused-{stage}").mark(f"shader-unused-{stage}") as row:
            row.label = ui.label("").classes("flex-1")
            ui.button("Draw with these shaders", on_click=self.use_shaders) \
                .props("dense flat no-caps color=brown").mark(f"use-shaders-{stage}")
        self.banners.append(row)
        return row

    def _shader_editor(self, stage: str):
        s = self.s
        # Ctrl/Cmd+S saves, Ctrl/Cmd+Enter renders, from inside the editors
        keys = {"Mod-s": lambda _: self.save(), "Mod-Enter": lambda _: s.render_still()}
        with ui.element("div").classes("ts-shader-panel w-full") as panel:
            self._unused_banner(stage)
            editor = ui.codemirror(getattr(s, stage), language="C++", line_wrapping=True, keymap=keys,
                                   on_change=lambda e: s.set_shader(stage, e.value)) \
                .classes(f"ts-editor ts-{stage}").mark(f"{stage}-editor")
        return panel, editor

    def _body(self) -> None:
        """Tabs left (shaders, model, style, errors), preview right."""
        studio = self.studio
        with ui.splitter(value=42).classes("w-full ts-main") as splitter:
            with splitter.before:
                with ui.element("div").classes("ts-left w-full"):
                    # no capitals, narrow padding: the four tabs fit the left pane of a 1024-pixel window
                    with ui.tabs().props("dense no-caps align=left").classes("w-full ts-tabs") as tabs:
                        t_vert = ui.tab("Vertex shader")
                        t_frag = ui.tab("Fragment shader")
                        t_model = ui.tab("Model")
                        t_style = ui.tab("Style")
                    first = t_style if self.s.uses_style else t_frag
                    with ui.tab_panels(tabs, value=first).props("keep-alive").classes("w-full ts-panels"):
                        with ui.tab_panel(t_vert):
                            self.vert_panel, self.vert = self._shader_editor("vertex")
                        with ui.tab_panel(t_frag):
                            self.frag_panel, self.frag = self._shader_editor("fragment")
                        with ui.tab_panel(t_model):
                            with ui.column().classes("w-full h-full gap-1 p-1"):
                                with ui.row().classes("w-full items-center gap-2"):
                                    self.model_label = ui.label().classes("ts-model-name text-sm text-gray-700") \
                                        .mark("model-name")
                                    self.uploader = ui.upload(label=f"Upload or drop a model (up to {human_size(studio.config.max_upload)})",
                                              auto_upload=True, max_file_size=studio.config.max_upload,
                                              on_upload=self.on_upload, on_rejected=self.rejected) \
                                        .props("dense flat bordered accept=.json,.js,.obj,.ply,.stl,.off,.gltf,.glb,.3mf") \
                                        .classes("w-80").mark("upload")
                                self._model_options_row()
                                self.model_editor = ui.codemirror("", language="JSON", on_change=lambda e: self.model_edited(e.value)) \
                                    .classes("ts-editor ts-model-editor w-full").style("flex: 1 1 auto; min-height: 0") \
                                    .mark("model-editor")
                                # a paste past the tab's limit is said, not lost on the way: the page
                                # drops a message over 1 MB (the editor sends its whole text, JSON-
                                # escaped), so the browser measures it and the server tells
                                self.model_editor.on("paste", lambda e: self.paste_too_large(e.args),
                                                     js_handler="(e) => { const t = (e.clipboardData && "
                                                                "e.clipboardData.getData('text')) || ''; "
                                                                "const n = t.length + (t.match(/[\\n\"\\\\]/g) || []).length; "
                                                                f"if (n > {EDITABLE_LIMIT}) emit(t.length); }}")
                                self.model_summary = ui.code("", language="text").classes("w-full ts-model-summary") \
                                    .mark("model-summary")
                        with ui.tab_panel(t_style).style("overflow-y: auto"):
                            self.style_box = ui.column().classes("w-full p-3 gap-3")
                    self.error_box = ui.label("").classes("ts-errors text-red-800 bg-red-50 border-t-2 border-red-400 "
                                                          "text-sm whitespace-pre-wrap px-2 py-1").mark("errors")
            with splitter.after:
                with ui.element("div").classes("ts-right w-full"):
                    with ui.element("div").classes("ts-preview") as self.preview:
                        self.mode_chip = ui.badge("", color="indigo").classes("ts-mode-chip text-sm").mark("mode-chip")
                        self.image = ui.interactive_image(events=["mousedown", "dblclick"], on_mouse=self.mouse) \
                            .classes("ts-image").mark("preview")
                    self.info = ui.label("").classes("ts-frame-info text-xs text-gray-600 px-2").mark("frame-info")

    def _model_options_row(self) -> None:
        """Normals, crease angle and up axis: how the model is loaded (``toonshade.load``'s options)."""
        o = self.s.model_options
        with ui.row().classes("w-full items-center gap-2 no-wrap ts-model-options"):
            self.normals_select = ui.select(self._normals_choices(), label="Normals", value=o.normals or DEFAULT,
                                            on_change=lambda e: self.model_option("normals", e.value)) \
                .props("dense outlined options-dense").classes("w-44").mark("model-normals") \
                .tooltip("auto: the file's normals, else smooth split at the crease angle; file: as read "
                         "(flat where none, three.js r73); smooth; flat")
            self.crease_input = ui.number("Crease °", value=o.crease_angle, min=0, max=MAX_CREASE_ANGLE,
                                          step=5, placeholder="default",
                                          on_change=lambda e: self.model_option("crease_angle", e.value)) \
                .props("dense outlined clearable").classes("w-32").mark("model-crease") \
                .tooltip(f"auto and smooth split the normals at edges sharper than this "
                         f"(default: {AUTO_CREASE_ANGLE:g} for auto, 180 for smooth)")
            self.up_select = ui.select(self._up_choices(), label="Up axis", value=o.up or DEFAULT,
                                       on_change=lambda e: self.model_option("up", e.value)) \
                .props("dense outlined options-dense").classes("w-40").mark("model-up") \
                .tooltip("the model's up axis (3MF, and Blender's STL and PLY, are Z up)")
            self.clip_select = ui.select(self._clip_choices(), label="Clip", value=self._clip_value(),
                                         on_change=lambda e: self.pick_clip(e.value)) \
                .props("dense outlined options-dense").classes("w-40").mark("model-clip") \
                .tooltip("the file's animation clip that Animate plays (and Export writes)")
            self.clip_select.set_visibility(bool(self._clip_choices()))

    def _clip_choices(self) -> dict[str, str]:
        anim = self.s.model.animation
        if anim is None:
            return {}
        return {c.name: f"{c.name} ({c.duration - c.start:.3g} s)" for c in anim.rig.clips}

    def _clip_value(self) -> str | None:
        anim = self.s.model.animation
        return None if anim is None else (self.s.clip_name or anim.clips[0])

    def pick_clip(self, value: Any) -> None:
        """The Clip picker (a browser's value: the Session checks it)."""
        if self._options_updating:
            return
        if self.s.set_clip(value):
            self.show_model_label()

    def _normals_choices(self) -> dict[str, str]:
        s = self.s
        default = normals_for(None, s.style_obj, user_shaders=s.style_obj is None)
        return {DEFAULT: f"default ({default})", **{n: n for n in NORMALS}}

    def _up_choices(self) -> dict[str, str]:
        return {DEFAULT: f"the file's ({self.s.model.file_up})", **{a: a for a in UP_AXES}}

    def model_option(self, name: str, value: Any) -> None:
        """A Model tab control (a browser's value: the Session checks it)."""
        if self._options_updating:
            return
        self.s.set_model_option(name, value)

    def show_model_options(self) -> None:
        """The Model tab's controls: the tab's values, and the defaults of this style and file in words."""
        o = self.s.model_options
        self._options_updating = True
        try:
            for widget, choices in ((self.normals_select, self._normals_choices()), (self.up_select, self._up_choices())):
                if widget.options != choices:
                    widget.set_options(choices)
            for widget, value in ((self.normals_select, o.normals or DEFAULT), (self.up_select, o.up or DEFAULT),
                                  (self.crease_input, o.crease_angle)):
                if widget.value != value:
                    widget.set_value(value)
            clips = self._clip_choices()
            if self.clip_select.options != clips:
                self.clip_select.set_options(clips, value=self._clip_value())
            self.clip_select.set_visibility(bool(clips))
        finally:
            self._options_updating = False

    def _events(self) -> None:
        s, client = self.s, self.client
        self.image.on("mousemove", self.drag, ["clientX", "clientY", "buttons"], throttle=0.03)
        self.image.on("wheel", self.wheel, ["deltaY"], throttle=0.03)
        self.image.on("loaded", lambda _: s.frame_loaded(), ["width"])
        ui.on("ts_resize", self.resize)
        client.on_disconnect(lambda: s.set_connected(False))
        client.on_connect(lambda: s.set_connected(True))
        client.on_delete(s.close)

    async def _after_connect(self) -> None:
        """After the page is up: size, local storage, first-run notices. A page whose browser never
        connects (a script that fetched it to post an upload) is closed with its model."""
        studio, client, s = self.studio, self.client, self.s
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
        # the DOM id: ng-<id> in NiceGUI 4 (html_id since 2.16), c<id> before
        client.run_javascript(f"tsObserve('{getattr(self.preview, 'html_id', f'c{self.preview.id}')}')")
        if self.problem:
            ui.notify(self.problem, type="warning", multi_line=True, timeout=10000)
        if self.pending is not None:
            await self.open_saved_model(*self.pending)
        try:
            stored = await client.run_javascript(f"localStorage.getItem({json.dumps(LOCAL_KEY)})", timeout=5)
        except TimeoutError:
            stored = None
        local = _local_workspace(stored) if isinstance(stored, str) else None
        if local is not None and local.saved_at > self.saved_at:
            await self.apply_workspace(local)

    # -- what the page shows
    def show_frame(self, src: str) -> None:
        s = self.s
        self.image.set_source(src)
        self.info.set_text(f"{s.size[0]}×{s.size[1]} · {s.stats.last_render_ms:.0f} ms render · "
                           f"{s.stats.last_total_ms:.0f} ms total · frame {s.seq} · "
                           f"drag: orbit, wheel: zoom, double-click: reset")

    def show_status(self) -> None:
        s, shown = self.s, self._shown
        lines = s.status_text()
        self.error_box.set_text("\n".join(lines))
        self.error_box.set_visibility(bool(lines))
        stage, line, message = s.error_lines()
        for name, editor in (("vertex", self.vert), ("fragment", self.frag)):
            want = line if stage == name and line else None
            if shown[name] != want:
                shown[name] = want
                # through the component's methods, not its props: a prop update re-sends the whole
                # editor value, which would undo keystrokes typed since (the user is typing right now)
                editor.run_method("setDecorations", [{"kind": "line", "line": want, "class": "ts-error-line"}] if want else [])
                editor.run_method("setLineTooltips", {str(want): message} if want else {})
        if shown["model"] != s.model.key:        # the Model tab's text was parsed again, or read with new options
            self.show_model_label()
            if s.model_text is None:
                self.show_summary()
        dirty = s.unsaved
        self.unsaved.set_visibility(dirty)
        if self.client.has_socket_connection and shown["dirty"] != dirty:
            shown["dirty"] = dirty
            self.client.run_javascript(f"window.tsDirty = {'true' if dirty else 'false'};")
        self.show_model_options()                 # the defaults follow the style and the file
        self.show_mode()

    def show_mode(self) -> None:
        """Make plain what draws: a built-in style (the shader tabs say they are unused) or the user's shaders."""
        s = self.s
        mode = s.style_name if s.uses_style else None
        if self._mode_shown and self._mode == mode:
            return
        self._mode, self._mode_shown = mode, True
        for banner in self.banners:
            banner.set_visibility(mode is not None)
            if mode is not None:
                banner.label.set_text(f"Not used: the built-in style '{mode}' draws the preview "
                                      f"(Style tab). These shaders draw again when you switch back.")
        for panel in (self.vert_panel, self.frag_panel):
            if mode is not None:
                panel.classes(add="ts-unused")
            else:
                panel.classes(remove="ts-unused")
        self.mode_chip.set_text(f"built-in style: {mode}" if mode is not None else "user shaders")
        self.mode_chip.props(f"color={'deep-orange' if mode is not None else 'indigo'}")
        top = s.style_name if s.uses_style else EDITOR
        if self.style_picker.value != top:
            self.style_picker.set_value(top)          # its handler sees the style already drawn: nothing more

    def show_shaders(self, vertex: str, fragment: str) -> None:
        self.vert.set_value(vertex)
        self.frag.set_value(fragment)

    def notify_tab(self, text: str, kind: str) -> None:
        """A toast from the tab's background render loop: NiceGUI finds no slot there, so in the
        page's own client (its layout) explicitly."""
        if self.s.closed or self.client.is_deleted:
            return
        with self.client:
            ui.notify(text, type=kind, position="top", timeout=6000)

    def show_model_label(self) -> None:
        """The model's name, counts and the readers' warnings (a material library not found...)."""
        model = self.s.model
        self._shown["model"] = model.key
        notes = "".join(f" · {n}" for n in model.notes)
        anim = model.animation
        if anim is not None:
            c = anim.clip(self.s.clip_name)
            notes = f" · Animate plays its clip {c.name!r} ({c.duration - c.start:.3g} s)" + notes
        self.model_label.set_text(f"{model.name}: {model.mesh.vertex_count:,} vertices, "
                                  f"{model.mesh.triangle_count:,} triangles{notes}")

    def show_model(self) -> None:
        s = self.s
        self.show_model_label()
        if s.model_text is not None:
            self.model_editor.set_language(language_for(s.model.name))
            self.model_editor.set_value(s.model_text)
            self.model_editor.set_visibility(True)
            self.model_summary.set_visibility(False)
        else:
            self.show_summary()
            self.model_editor.set_visibility(False)
            self.model_summary.set_visibility(True)

    def show_summary(self) -> None:
        self.model_summary.set_content(summary(self.s.model) + f"\n\n(the Model tab shows text models up to "
                                       f"{human_size(EDITABLE_LIMIT)}; this one is summarised)")

    def refresh_model_tab(self) -> None:
        self._model_updating = True
        try:
            self.show_model()
            self.show_model_options()                  # (the Clip picker follows the model)
            shown = self.shown_example()
            if self.picker.value != shown:
                self.picker.set_value(shown)           # (pick_example ignores the example already shown)
        finally:
            self._model_updating = False

    def shown_example(self) -> str | None:
        """The shipped example the tab shows (its file, unedited), for the top bar's picker; else None."""
        from .. import examples
        model = self.s.model
        for name in self.studio.example_names():
            if examples.path(name).name == model.name and self.s.model_text == model.text:
                return name
        return None

    def rebuild_style_tab(self) -> None:
        style_tab.build(self.style_box, self.s, self.show_mode)

    # -- what draws
    def style_options(self) -> dict[str, str]:
        """The top bar's style picker: the presets, then the editors' shaders."""
        options = {name: name for name in style_names()}
        options[EDITOR] = SHADERS_LABEL
        return options

    def pick_style(self, name: Any) -> None:
        """The top bar's style picker (a browser can send anything: only a listed name is taken)."""
        if not isinstance(name, str) or name not in self.style_options() or name == self._drawn_style():
            return
        self.s.set_style(name)
        self.rebuild_style_tab()
        self.show_mode()

    def _drawn_style(self) -> str:
        return self.s.style_name if self.s.uses_style else EDITOR

    def use_shaders(self) -> None:
        self.pick_style(EDITOR)

    def model_edited(self, text: str) -> None:
        if self._model_updating or text == self.s.model_text:
            return
        if not isinstance(text, str) or len(text) > EDITABLE_LIMIT:
            self.paste_too_large(len(text) if isinstance(text, str) else None)
            return
        self.s.set_model_text(text)

    def paste_too_large(self, size: Any) -> None:
        """Text past what the Model tab edits (a browser's number: only shown, checked)."""
        shown = human_size(int(size)) if isinstance(size, (int, float)) and 0 < size < 1e15 else "text"
        ui.notify(f"that paste ({shown}) is more than the Model tab edits ({human_size(EDITABLE_LIMIT)}): "
                  "upload the file instead", type="warning", multi_line=True, timeout=10000)

    # -- the preview's mouse and size (numbers from the browser: checked)
    def mouse(self, e: events.MouseEventArguments) -> None:
        if e.type == "dblclick":
            self.s.view.reset()
            self.s.request()
        elif e.type == "mousedown":
            self.s.view.release()

    def drag(self, e: events.GenericEventArguments) -> None:
        a = e.args if isinstance(e.args, dict) else {}
        x, y, buttons = _number(a.get("clientX")), _number(a.get("clientY")), _number(a.get("buttons"))
        if x is None or y is None or buttons is None:
            return
        if self.s.view.drag(x, y, int(buttons) if abs(buttons) < 2**31 else 0):
            self.s.request()

    def wheel(self, e: events.GenericEventArguments) -> None:
        delta = _number((e.args if isinstance(e.args, dict) else {}).get("deltaY"))
        if delta is None:
            return
        self.s.view.wheel(delta)
        self.s.request()

    def resize(self, e: events.GenericEventArguments) -> None:
        a = e.args if isinstance(e.args, dict) else {}
        w, h = _number(a.get("width")), _number(a.get("height"))
        if w is not None and h is not None:
            self.s.resize(w, h)

    # -- models
    async def pick_example(self, name: str | None) -> None:
        if not name or name == self.shown_example():
            return
        try:
            model, digest = await asyncio.to_thread(self.studio.example, name, self.s.load_kwargs())
        except ModelError as exc:
            ui.notify(str(exc), type="negative")
            return
        self.s.use_model(model, digest)
        self.refresh_model_tab()

    async def on_upload(self, e: events.UploadEventArguments) -> None:
        studio, s = self.studio, self.s
        f = e.file
        if f.size() > studio.config.max_upload:
            ui.notify(f"{f.name}: {human_size(f.size())} is over the upload limit of "
                      f"{human_size(studio.config.max_upload)}", type="negative")
            return
        data = await f.read()
        # the uploader's list is emptied once the browser has marked the file sent: a file
        # the studio could not read must not stay there ticked off as done at 100 %
        ui.timer(UPLOAD_LIST_CLEAR_S, self.uploader.reset, once=True)
        try:
            model = await asyncio.to_thread(studio.read_model, data, f.name, None,     # no side files: never the disk
                                            s.load_kwargs())
        except ModelError as exc:
            if self.client.is_deleted:
                return
            ui.notify(f"could not read the upload: {exc}", type="negative", multi_line=True, timeout=10000)
            s.model_error = str(exc)
            self.show_status()
            return
        if s.closed or self.client.is_deleted:      # the page went while the model was read
            return
        digest = await asyncio.to_thread(studio.store.store_model, data, model.name) if model.text is None else None
        s.use_model(model, digest)
        self.refresh_model_tab()
        ui.notify(f"loaded {model.name}: {model.mesh.triangle_count:,} triangles", type="positive")

    def rejected(self) -> None:
        ui.notify(f"that file is over the upload limit of {human_size(self.studio.config.max_upload)} "
                  f"(start the studio with --max-upload to allow more)", type="negative")

    # -- saving
    async def save(self) -> None:
        studio, s = self.studio, self.s
        ws = s.workspace()
        try:
            saved = await asyncio.to_thread(studio.store.save, ws, s.browser_id)
        except (OSError, WorkspaceError) as exc:
            ui.notify(f"could not save the workspace: {exc}", type="negative")
            return
        blob = json.dumps(saved.to_json())
        stored_locally = len(blob) <= LOCAL_LIMIT
        if stored_locally:
            self.client.run_javascript(f"localStorage.setItem({json.dumps(LOCAL_KEY)}, {json.dumps(blob)});")
        s.mark_saved()
        where = "browser storage and the workspace directory" if stored_locally else \
            "the workspace directory (too large for browser storage)"
        ui.notify(f"Success — workspace saved to {where}", type="positive", position="top")
        log.info("workspace saved to %s", studio.store.root)

    async def open_saved_model(self, ws: Workspace, read: asyncio.Future) -> None:
        """The saved workspace's model, whose ``read`` goes on after the page is shown (the tab
        draws the default model meanwhile); a model the user opened meanwhile stays."""
        s = self.s
        before, unsaved = s.model_choices, s.unsaved
        s.reading = ws.model_name
        self.show_status()
        try:
            model, digest = await read
        except (ModelError, WorkspaceError) as exc:
            ui.notify(f"the saved workspace's model does not read: {exc}", type="warning", multi_line=True,
                      timeout=10000)
            return
        finally:
            s.reading = None
            if not s.closed:
                self.show_status()
        if s.closed or s.model_choices != before:
            return
        s.use_model(model, digest)
        s.model_text = ws.model_text
        self.refresh_model_tab()
        if not unsaved:
            s.mark_saved()

    async def apply_workspace(self, ws: Workspace) -> None:
        """Browser storage holds a newer save than the server (e.g. a new --workspace directory)."""
        s = self.s
        before = s.model_choices
        try:
            model, digest = await asyncio.to_thread(self.studio.model_of, ws)
        except (ModelError, WorkspaceError) as exc:
            ui.notify(f"browser storage holds a workspace whose model does not read: {exc}", type="warning")
            return
        if s.model_choices != before:         # the user opened a model meanwhile: theirs stays
            return
        self.vert.set_value(ws.vertex)
        self.frag.set_value(ws.fragment)
        s.style_name = ws.style
        s.model_options = ws.model_options
        s.restore_params(ws.params)
        s.use_model(model, digest)
        s.model_text = ws.model_text if ws.model_text is not None else None
        self.refresh_model_tab()
        self.rebuild_style_tab()
        self.show_mode()
        s.mark_saved()
        ui.notify("restored the workspace saved in this browser", type="info")

    # -- exports
    async def export_png(self) -> None:
        await self.deliver(exports.png(self.studio, self.s))

    async def export_turntable(self, suffix: str) -> None:
        s = self.s
        what = suffix.lstrip(".").upper()
        if s.export_progress is not None:
            ui.notify(f"a turntable {s.export_progress[0]} is being rendered; wait for it to finish", type="warning")
            return
        ui.notify(f"rendering a turntable ({what}); the preview stays live meanwhile", type="info")

        def progress(done: int, total: int) -> None:
            s.export_progress = (what, done, total)
            self.progress_label.set_text(f"{what} {done}/{total}")
            self.progress_bar.set_value(done / total if total else 0.0)

        s.export_progress = (what, 0, 0)
        self.progress_label.set_text(f"{what} starting…")
        self.progress_bar.set_value(0.0)
        self.progress_box.set_visibility(True)
        try:
            await self.deliver(exports.turntable(self.studio, s, suffix, progress))
        finally:
            s.export_progress = None
            self.progress_box.set_visibility(False)

    async def deliver(self, job) -> None:
        try:
            out = await job
        except exports.ExportFailed as exc:
            ui.notify(str(exc), type="negative")
            return
        ui.download.content(out.data, out.filename, out.mime)


def _number(value: Any) -> float | None:
    """A finite number from a browser's event, or None (strings, NaN, objects... are not taken)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    number = float(value)
    return number if math.isfinite(number) else None


def _local_workspace(stored: str) -> Workspace | None:
    """A workspace from browser storage (untrusted: validated), or None."""
    try:
        return Workspace.from_json(json.loads(stored), "browser storage")
    except (ValueError, WorkspaceError):
        return None
