"""One browser tab's studio: what it edits, what it shows, and its render loop.

Nothing here knows about widgets: the page (``page.py``) hands in callbacks
(``show_frame``, ``show_status``) and calls the methods below from its events,
which keeps this testable and the page a layout.
"""
from __future__ import annotations

import asyncio
import json
import logging
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from ..mesh.errors import ModelError
from .frames import data_url
from .models import LoadedModel, released_model
from .params import ParamError, SceneOptions, values_of, with_params, with_value
from .view import View
from .worker import FrameRequest, FrameResult, program_key
from .model_options import ModelOptionError, ModelOptions
from .workspace import Workspace, WorkspaceError

log = logging.getLogger("toonshade.studio")

MAX_SIDE = 2048                 # the preview is rendered at its on-page size, up to this
MIN_SIDE = 16
FLOW_FRAMES = 2                 # frames sent to the browser and not yet shown, at most
FLOW_WAIT_S = 0.25


@dataclass
class Stats:
    frames: int = 0
    loaded: int = 0
    last_render_ms: float = 0.0
    last_total_ms: float = 0.0
    started: float = field(default_factory=time.monotonic)


class Session:
    def __init__(self, studio, browser_id: str, workspace: Workspace, model: LoadedModel,
                 model_bytes_hash: str | None = None):
        self.studio = studio
        self.browser_id = browser_id
        self.vertex, self.fragment = workspace.vertex, workspace.fragment
        self.applied: tuple[str, str] = (workspace.vertex, workspace.fragment)
        self.model = model
        self.model_text: str | None = workspace.model_text if workspace.model_text is not None else model.text
        self.model_hash = workspace.model_hash if workspace.model_text is None else model_bytes_hash
        self.style_name = workspace.style
        self.model_options: ModelOptions = workspace.model_options
        self.reading: str | None = None        # the saved model's name while it is read after the page opened
        self.restore_params(workspace.params)
        self.saved = self._snapshot()
        self.good: tuple[str, str] | None = None
        #: the watchdog's verdicts for this tab only: (program, model, width, height) that did not finish
        self.hung: set[tuple[str, str, int, int]] = set()
        self.shader_error: dict[str, Any] | None = None
        self.model_error: str | None = None
        #: models chosen (picked, uploaded, restored) so far: a read that began before the last one is stale
        self.model_choices = 0
        self.notice: str | None = None          # watchdog / render failures, shown with the errors
        self.param_error: str | None = None     # a style value the style refused (the last good one is drawn)
        self.option_error: str | None = None    # a normals / crease angle / up value refused (Model tab)
        self.framing: str | None = None         # the last frame's FramingWarning, shown once in the status
        self.export_progress: tuple[str, int, int] | None = None   # (what, frames done, frames) while exporting
        self.view = View()
        self.clip_name: str | None = None          # the file's clip Animate plays (None: its first)
        self.size = (640, 480)
        self.live = True
        self.format = studio.config.frame_format
        self.transport = studio.config.transport
        self.token = studio.frames.new_token()
        self.seq = 0
        self.last_image: bytes | None = None
        self.stats = Stats()
        self.show_frame: Callable[[str], None] = lambda src: None
        self.show_status: Callable[[], None] = lambda: None
        self.notify: Callable[[str, str], None] = lambda text, kind: None
        self.show_shaders: Callable[[str, str], None] = lambda vertex, fragment: None
        self._dirty = True
        self.connected = False                   # frames only while the tab's browser is connected (set by the page)
        self._wake = asyncio.Event()
        self._loaded = asyncio.Event()
        self._model_task: asyncio.Task | None = None
        self._task: asyncio.Task | None = None
        self.closed = False

    # -- life cycle
    def start(self) -> None:
        self._task = asyncio.get_running_loop().create_task(self._loop())
        self.studio.sessions.add(self)
        self.reload_if_needed()                 # e.g. the shaders or thesis draw: r73's normals

    def set_connected(self, connected: bool) -> None:
        self.connected = connected
        if connected:
            self.request()

    def close(self) -> None:
        """The tab left (or never connected): stop, and free its model here and in the render process."""
        if self.closed:
            return
        self.closed = True
        self.studio.sessions.discard(self)
        self.studio.frames.drop(self.token)
        in_use = {s.model.key for s in self.studio.sessions}
        self.studio.workers.forget(self.token, {self.model.key} - in_use)
        # whatever still refers to this tab (its widgets' handlers until NiceGUI lets go of them)
        # holds no model and no image any more
        self.model, self.model_text, self.last_image = released_model(), None, None
        for task in (self._task, self._model_task):
            if task is not None:
                task.cancel()
        self._wake.set()

    # -- what the user edits
    def _snapshot(self) -> tuple:
        return (self.vertex, self.fragment, self.model.name, self.model_text, self.model_hash,
                self.style_name, json.dumps(self.params(), sort_keys=True),
                json.dumps(self.model_options.to_json(), sort_keys=True))

    @property
    def unsaved(self) -> bool:
        return self._snapshot() != self.saved

    def restore_params(self, params: dict[str, Any]) -> None:
        """Style and scene values from a saved workspace (untrusted: checked field by field)."""
        style = self.studio.style_object(self.style_name)
        scene_values = params.get("scene") if isinstance(params.get("scene"), dict) else {}
        style_values = params.get("style") if isinstance(params.get("style"), dict) else {}
        self.style_obj = with_params(style, style_values) if style is not None else None
        self.scene = with_params(SceneOptions(), scene_values)

    def params(self) -> dict[str, Any]:
        out: dict[str, Any] = {"scene": values_of(self.scene)}
        if self.style_obj is not None:
            out["style"] = values_of(self.style_obj)
        return out

    def workspace(self) -> Workspace:
        return Workspace(vertex=self.vertex, fragment=self.fragment, model_name=self.model.name,
                         model_text=self.model_text, model_hash=None if self.model_text is not None else self.model_hash,
                         style=self.style_name, params=self.params(), model_options=self.model_options)

    def mark_saved(self) -> None:
        self.saved = self._snapshot()
        self.show_status()

    def set_shader(self, stage: str, text: str) -> None:
        if stage == "vertex":
            self.vertex = text
        else:
            self.fragment = text
        if self.live:
            self.apply()
        self.show_status()

    def apply(self) -> None:
        """Take the editors' shaders into use (live mode does this on every edit)."""
        self.applied = (self.vertex, self.fragment)
        self.request()

    def set_live(self, live: bool) -> None:
        self.live = live
        if live:
            self.apply()

    def set_model_text(self, text: str, debounce: float = 0.3) -> None:
        """The Model tab changed: parse it (after a pause in typing) and draw it when it reads."""
        self.model_text = text
        if self._model_task is not None:
            self._model_task.cancel()
        self._model_task = asyncio.get_running_loop().create_task(
            self._parse_model(text.encode("utf-8"), self.model.name, debounce, self.model.side_files))
        self.show_status()

    # -- how the model is loaded: normals, crease angle, up (the Model tab)
    def load_kwargs(self) -> dict[str, Any]:
        """``toonshade.load``'s options for this tab: the Model tab's, the normals defaulting to
        the drawing style's (r73's for thesis and the user shaders, as the CLI's)."""
        return self.model_options.load_kwargs(self.style_obj)

    def set_model_option(self, name: Any, value: Any) -> bool:
        """A Model tab control changed (``normals``, ``crease_angle``, ``up``; the value is a
        browser's: checked). A refused value is reported in one line and the model stays."""
        try:
            self.model_options = self.model_options.with_value(name, value)
        except ModelOptionError as exc:
            self.option_error = str(exc)
            self.show_status()
            return False
        self.option_error = None
        self.reload_if_needed(0.3 if name == "crease_angle" else 0.0)    # (an angle is typed digit by digit)
        self.show_status()
        return True

    def reload_if_needed(self, debounce: float = 0.0) -> None:
        """Read the model again when it was loaded with other options than this tab's now."""
        if self.closed or self.model.load == self.load_kwargs():
            return
        if self._model_task is not None:
            self._model_task.cancel()
        self._model_task = asyncio.get_running_loop().create_task(
            self._parse_model(None, self.model.name, debounce, self.model.side_files))

    def _source(self) -> bytes:
        """The bytes the model is read from: the Model tab's text, or the stored model (by hash)."""
        if self.model_text is not None:
            return self.model_text.encode("utf-8")
        if self.model_hash is None:
            raise ModelError(self.model.name, None, "the model's source is not kept (open it again)")
        try:
            return self.studio.store.read_model(self.model_hash, self.model.name)
        except WorkspaceError as exc:
            raise ModelError(self.model.name, None, str(exc)) from None

    def _read(self, data: bytes | None, name: str, side_files, options: dict[str, Any]) -> LoadedModel:
        return self.studio.read_model(self._source() if data is None else data, name, side_files, options)

    async def _parse_model(self, data: bytes | None, name: str, debounce: float, side_files=None) -> None:
        """The edited text names side files only among those captured when the server opened
        the model (``side_files``); an upload's text has none. Nothing is read from disk but
        the workspace's own stored model (``data`` None: the model's source, read again)."""
        await asyncio.sleep(debounce)
        before = self.model_choices
        try:
            model = await asyncio.to_thread(self._read, data, name, side_files, self.load_kwargs())
        except ModelError as exc:
            if self.model_choices != before:   # another model came meanwhile: this text's error is stale
                return
            self.model_error = str(exc)
        else:
            if self.closed or self.model_choices != before:    # gone, or a model chosen meanwhile
                return
            self.model, self.model_error = model, None
            if self.live:
                self.request()
        self.show_status()

    def use_model(self, model: LoadedModel, stored_hash: str | None) -> None:
        """A model picked or uploaded (already read)."""
        if self.closed:                        # an upload that finished after its tab left
            return
        self.model_choices += 1
        self.model = model
        self.clip_name = None
        self.model_text = model.text
        self.model_hash = stored_hash if model.text is None else None
        self.model_error = None
        self.view.reset()
        self.reload_if_needed()                # read with other options than this tab's (a safety net)
        self.request()
        self.show_status()

    @property
    def uses_style(self) -> bool:
        """True when a built-in style draws (the editors' shaders are not used)."""
        return self.style_obj is not None

    def set_style(self, name: str) -> None:
        """Draw with the editors' shaders ("editor") or a preset style."""
        self.style_name = name
        self.param_error = None
        self.restore_params({"scene": values_of(self.scene)})
        if self.uses_style:                  # the user shaders' errors do not apply to a style
            self.shader_error = None
        self.reload_if_needed()              # thesis and the user shaders load r73's normals by default
        self.request()
        self.show_status()

    def set_param(self, group: str, name: str, value: Any) -> bool:
        """One control changed (``name`` dotted for nested groups: ``lines.width``).

        A value the style refuses is reported (``param_error``, naming the key)
        and the last good style keeps drawing; returns whether it was taken.
        """
        try:
            if group == "scene":
                self.scene = with_value(self.scene, name, value)
            elif self.style_obj is not None:
                self.style_obj = with_value(self.style_obj, name, value)
            else:
                return False
        except ParamError as exc:
            self.param_error = str(exc)
            self.show_status()
            return False
        self.param_error = None
        self.request()
        self.show_status()
        return True

    # -- view
    def render_still(self) -> None:
        """Render: a still image, the model facing the camera, with the editors' shaders."""
        self.view.stop()
        self.view.yaw = self.view.pitch = 0.0
        self.apply()

    def set_clip(self, name: Any) -> bool:
        """Which of the file's clips Animate plays (a browser's value: one of the model's clip
        names, else refused)."""
        anim = self.model.animation
        if anim is None or not isinstance(name, str) or name not in anim.clips:
            return False
        self.clip_name = name
        self.request()
        return True

    def animate(self) -> None:
        """Animate: the model's clip when its file has one (as ``toonshade animate``), else the
        thesis's turning (as ``toonshade turntable``)."""
        self.view.clip = self.model.animation is not None
        self.view.start()
        self.apply()

    def stop(self) -> None:
        self.view.stop()
        self.request()

    def resize(self, width: float, height: float) -> None:
        w = int(max(MIN_SIDE, min(MAX_SIDE, width)))
        h = int(max(MIN_SIDE, min(MAX_SIDE, height)))
        if (w, h) != self.size:
            self.size = (w, h)
            self.request()

    def frame_loaded(self) -> None:
        self.stats.loaded += 1
        self._loaded.set()

    # -- rendering
    def request(self) -> None:
        self._dirty = True
        self._wake.set()

    def frame_request(self, **overrides: Any) -> FrameRequest:
        applied = self.applied
        good = self.good or self.studio.default_shaders
        shaders: tuple[str, str] | None = applied
        w, h = self.size
        if (program_key(applied), self.model.key, w, h) in self.hung:
            shaders = good
        fallback = good if shaders != good else None
        if self.style_obj is not None:            # a preset style: its parameters, no user shaders
            shaders = fallback = None
            style, options = self.style_obj, {}
        else:
            style, options = "thesis", {"background": self.scene.background}
        anim = self.model.animation
        clip_time = None
        if anim is not None and self.view.clip:
            c = anim.clip(self.clip_name)
            clip_time = self.view.clip_time(c.start, c.duration - c.start)
        req = FrameRequest(session=self.token, mesh_key=self.model.key, mesh=self.model.mesh, width=w, height=h,
                           shaders=shaders, fallback=fallback, style=style, yaw=self.view.current_yaw(),
                           pitch=self.view.pitch, zoom=self.view.zoom, options=options, format=self.format,
                           clip=anim, clip_time=clip_time, clip_name=self.clip_name)
        for key, value in overrides.items():
            setattr(req, key, value)
        return req

    async def _loop(self) -> None:
        """Ask for frames while something changed or Animate runs.

        The next request is made as soon as the render process starts on the
        previous one (not when it is finished), so the process never waits
        for this loop; at most one request per tab waits behind it.
        """
        loop = asyncio.get_running_loop()
        pending: set[asyncio.Task] = set()
        try:
            while not self.closed:
                if not (self._dirty or self.view.animating) or not self.connected:
                    self._wake.clear()
                    await self._wake.wait()
                    continue
                self._dirty = False
                if self.seq - self.stats.loaded >= FLOW_FRAMES:      # the browser is behind: let it catch up
                    self._loaded.clear()
                    try:
                        await asyncio.wait_for(self._loaded.wait(), FLOW_WAIT_S)
                    except asyncio.TimeoutError:
                        self.stats.loaded = self.seq - FLOW_FRAMES + 1   # a lost "loaded" must not stall us
                started = asyncio.Event()
                req = self.frame_request(on_start=lambda: loop.call_soon_threadsafe(started.set))
                task = loop.create_task(self._one(req))
                pending.add(task)
                task.add_done_callback(pending.discard)
                starting = loop.create_task(started.wait())
                await asyncio.wait({task, starting}, return_when=asyncio.FIRST_COMPLETED)
                starting.cancel()
                if len(pending) > 1:                 # one drawing, one queued: wait for the older
                    await asyncio.wait(pending, return_when=asyncio.FIRST_COMPLETED)
        finally:
            for task in pending:
                task.cancel()

    async def _one(self, req: FrameRequest) -> None:
        try:
            result = await self.studio.workers.render(req)
        except asyncio.CancelledError:
            raise
        except Exception:                # noqa: BLE001 - the loop must survive anything
            log.exception("render failed")
            await asyncio.sleep(0.5)
            return
        if not result.superseded and not self.closed:
            self._take(req, result)

    def _take(self, req: FrameRequest, result: FrameResult) -> None:
        changed = framed = False
        if result.image is not None:         # a camera that does not frame the model: said once, in the status
            framing = result.warnings[0] if result.warnings else None
            framed = framing != self.framing
            self.framing = framing
        error = result.error
        if error is not None and error.get("kind") == "shader":
            changed = self.shader_error != error or self.notice is not None
            self.shader_error, self.notice = error, None
        elif error is not None and error.get("kind") == "hung":
            changed = self.notice != error["text"]
            self.shader_error, self.notice = None, error["text"]
        elif error is not None and error.get("kind") == "watchdog":
            if req.shaders is not None:
                self.hung.add((program_key(req.shaders), req.mesh_key, req.width, req.height))
            self.shader_error, self.notice = None, error["text"]
            self.notify(error["text"], "warning")
            self._dirty = True                     # draw again now, with the last good program
            changed = True
        elif error is not None:
            self.notice = error.get("text", "render failed")
            changed = True
        elif result.ok and result.used == "requested":
            if req.shaders is None or req.shaders == self.applied:
                changed = self.shader_error is not None or self.notice is not None
                self.shader_error = self.notice = None
            self.good = req.shaders
        if result.image is not None:
            self.seq += 1
            self.last_image = result.image
            self.stats.frames += 1
            self.stats.last_render_ms, self.stats.last_total_ms = result.render_ms, result.total_ms
            if self.transport == "route":
                src = self.studio.frames.put(self.token, result.image, req.format, self.seq)
            else:
                src = data_url(result.image, req.format)
            self.show_frame(src)
        if changed or framed:
            self.show_status()

    def external_shaders(self, vertex: str, fragment: str) -> None:
        """--watch: the shader files changed on disk."""
        self.vertex, self.fragment = vertex, fragment
        self.show_shaders(vertex, fragment)
        self.apply()
        self.show_status()

    def error_lines(self) -> tuple[str | None, int | None, str]:
        """(stage, line, message) of the current shader error, for marking the editor."""
        e = self.shader_error
        if not e:
            return None, None, ""
        return e.get("stage"), e.get("line"), e.get("message") or e.get("text", "")

    def status_text(self) -> list[str]:
        out = []
        if self.param_error:
            out.append(f"style parameter {self.param_error} (drawing with the last good value)")
        if self.option_error:
            out.append(f"model option {self.option_error} (the model stays as it was)")
        if self.shader_error and not self.uses_style:
            e = self.shader_error
            where = f"{e.get('stage') or 'shader'} shader" if e.get("stage") != "link" else "program link"
            if e.get("line"):
                where += f", line {e['line']}"
            out.append(f"{where}: {e.get('message') or e.get('text')} (showing the last good program)")
        if self.model_error:
            out.append(f"model: {self.model_error} (showing the last good model)")
        if self.reading:
            out.append(f"reading the saved model {self.reading}… (showing {self.model.name} meanwhile)")
        if self.notice:
            out.append(self.notice)
        if self.framing:
            out.append(f"framing: {self.framing}")
        return out
