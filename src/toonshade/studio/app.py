"""The studio server: render workers (preview, exports), the workspace directory, the page, the routes.

``install(config)`` sets everything up on NiceGUI's app (routes, middleware,
start-up and shut-down hooks) and returns the :class:`Studio`; ``run(config)``
also starts the server. Tests call ``install`` inside NiceGUI's simulation.
"""
from __future__ import annotations

import asyncio
import hashlib
import logging
import re
import threading
from collections import OrderedDict
from dataclasses import replace
from pathlib import Path
from typing import Any

from ..errors import ToonshadeError
from ..mesh.errors import ModelError
from .config import StudioConfig, exposure_warning, is_loopback, workspace_root
from .guard import RequestGuard, new_token
from .frames import ROUTE, FrameStore
from .model_options import ModelOptions
from .models import LoadedModel, open_server_model
from .reader import ModelReader
from .upload_limit import UploadLimit
from .pool import RenderPool
from .worker import RenderWorker
from .workspace import Workspace, WorkspaceError, WorkspaceStore

log = logging.getLogger("toonshade.studio")
WATCH_INTERVAL_S = 0.25
#: seconds the server waits for a browser that lost its connection before its page is gone
#: (NiceGUI's pings follow from it: every 0.8x, answered within 0.4x). A page whose
#: connection drops for longer reloads and loses its unsaved edits, so a browser busy for
#: a few seconds on a loaded machine must not count as gone.
RECONNECT_S = 20.0
#: packets one HTTP long-polling request may carry (engine.io's own default is 16). A
#: browser without a WebSocket (a proxy that blocks it, or socket.io's fallback after a
#: failed connect) sends each editor keystroke as a packet and batches those typed while
#: the previous request was under way; past the limit the server drops the connection
#: and the page reloads. The request's bytes stay capped by engine.io's buffer size.
POLLING_PACKETS = 4096


class StudioError(ToonshadeError):
    """The studio cannot start (missing shaders, unreadable model or workspace...)."""


def _shipped_shaders() -> tuple[str, str]:
    """The project's own thesis-protocol shaders (``toonshade.protocol.default_shaders``)."""
    from ..protocol import default_shaders
    try:
        return default_shaders("thesis")
    except OSError as exc:
        raise StudioError(f"the thesis-protocol shaders are missing from the package ({exc})") from None


EDITOR = "editor"          # Workspace.style of "draw with the editors' shaders"
FIRST_STYLE = "cel"        # what a new workspace draws (issue 11: a preset first, the shaders one pick away)


def style_names() -> list[str]:
    from ..styles import names
    return names()


def style_object(name: str) -> Any:
    """A preset style (a dataclass of its parameters), or None for the editors' shaders."""
    if name == EDITOR:
        return None
    from ..styles import StyleError, resolve_style
    try:
        return resolve_style(name) if name in style_names() else None
    except StyleError:
        return None


def _content_hash(ws: Workspace) -> str:
    """The sha256 of a workspace's model bytes (its text, or the stored model's hash)."""
    return hashlib.sha256(ws.model_text.encode("utf-8")).hexdigest() if ws.model_text is not None else ws.model_hash


def _stored_hash(ws: Workspace) -> str | None:
    """The hash the workspace stores its model by (None: the model is its text)."""
    return None if ws.model_text is not None else ws.model_hash


#: models read from a browser's bytes (saved workspaces, mostly) kept for the next tab that
#: opens the same: at most this many, of at most READ_CACHE_TRIANGLES triangles together
READ_CACHE_MODELS = 4
READ_CACHE_TRIANGLES = 4_000_000


class Studio:
    def __init__(self, config: StudioConfig):
        self.config = config
        self.store = WorkspaceStore(workspace_root(config))
        self.default_shaders = _shipped_shaders()
        #: the render processes: preview (presets, proven programs), trial (untried programs), export
        self.workers = RenderPool(config.watchdog_s, trusted=self.default_shaders)
        self.reader = ModelReader()                          # a browser's model bytes: read in a child, limited
        self.frames = FrameStore()
        self.sessions: set = set()
        self._watch_task: asyncio.Task | None = None
        self._watched: tuple[str, str] | None = None
        if config.watch:
            self._watched = self._read_watched()
        self._server_models: dict[str, LoadedModel] = {}     # content hash -> model the server opened itself
        self._read: OrderedDict[tuple, LoadedModel] = OrderedDict()   # (hash, name, options) -> model read
        self._read_lock = threading.Lock()
        self.default_model = self._default_model()

    def style_object(self, name: str) -> Any:
        return style_object(name)

    @property
    def worker(self) -> RenderWorker:
        """The preview's render process (presets and proven programs: :mod:`~toonshade.studio.pool`)."""
        return self.workers.preview

    @property
    def export_worker(self) -> RenderWorker:
        """The render process for turntables, beside the preview's (an export never holds up a tab's frames)."""
        return self.workers.export

    # -- models
    def _first_style(self) -> str:
        """What a new workspace draws: the first preset, or the editors' shaders with --watch."""
        return EDITOR if self.config.watch or FIRST_STYLE not in style_names() else FIRST_STYLE

    def _default_model(self) -> tuple[LoadedModel, str | None]:
        options = ModelOptions().load_kwargs(self.style_object(self._first_style()))
        if self.config.model is not None:
            path = Path(self.config.model)
            model, data = open_server_model(path.resolve(), self.config.max_triangles, options)
            model = self._opened(model)
            return model, (self.store.store_model(data, path.name) if model.text is None else None)
        return self.example(self.config.default_example, options)

    def example(self, name: str, load_options: dict | None = None) -> tuple[LoadedModel, str | None]:
        """A shipped example, read with ``load_options`` (the tab's normals and up: ModelOptions.load_kwargs)."""
        from .. import examples
        model, data = open_server_model(examples.path(name), self.config.max_triangles,
                                        examples.load_options(load_options))
        model = self._opened(model)
        return model, (self.store.store_model(data, model.name) if model.text is None else None)

    def _opened(self, model: LoadedModel) -> LoadedModel:
        """Remember a model the server opened itself, so that a workspace holding its
        text (unchanged, or edited) gets it back with its captured side files (textures)."""
        self._server_models[model.digest] = model
        return model

    def _captured_for(self, name: str):
        """The side files captured for the server-opened model of this display name, if any."""
        for model in reversed(list(self._server_models.values())):
            if model.name == name:
                return model.side_files
        return None

    def read_model(self, data: bytes, name: str, side_files=None, load_options: dict | None = None) -> LoadedModel:
        """Model bytes from a browser (upload, Model tab, saved workspace): no server path, the
        studio's triangle limit, side files only from ``side_files`` (captured by the server);
        ``load_options``: the tab's normals / crease angle / up (ModelOptions.load_kwargs, checked).
        Read in a child process with CPU and memory limits (:mod:`~toonshade.studio.reader`)."""
        return self.reader.read(data, name, side_files, self.config.max_triangles, load_options)

    @staticmethod
    def _read_key(digest: str, name: str, load_options: dict) -> tuple:
        return digest, name, repr(sorted(load_options.items()))

    def _read_saved(self, data: bytes, digest: str, name: str, side_files, load_options: dict) -> LoadedModel:
        """:meth:`read_model` of a saved workspace's model (``digest``: its bytes' sha256), kept for
        the next tab that opens it (bounded: READ_CACHE_MODELS, READ_CACHE_TRIANGLES; uploads are
        not kept; :meth:`model_at_hand` finds it)."""
        key = self._read_key(digest, name, load_options)
        model = self.read_model(data, name, side_files, load_options)
        with self._read_lock:
            self._read[key] = model
            while len(self._read) > READ_CACHE_MODELS or (
                    len(self._read) > 1 and sum(m.mesh.triangle_count for m in self._read.values()) > READ_CACHE_TRIANGLES):
                self._read.popitem(last=False)
        return model

    def example_names(self) -> list[str]:
        from .. import examples
        return examples.names()

    def initial_workspace(self, browser_id: str | None, wait: bool = True
                          ) -> tuple[Workspace, LoadedModel, str | None, str | None, Workspace | None]:
        """(workspace, its model, stored model hash, problem, pending) for a new tab.

        A saved workspace that no longer reads (a model gone, a file edited by
        hand) is reported and the defaults are used; the tab still renders.
        ``wait`` False: a saved model that is not at hand (the server's own, or
        one read lately) is not read here: the tab opens with the saved
        shaders, style and options on the default model, and ``pending`` is
        the saved workspace whose model the tab reads after it is shown (a
        slow model never holds up a new visitor's page).
        """
        problem = None
        try:
            saved = self.store.load(browser_id)
        except WorkspaceError as exc:
            saved, problem = None, str(exc)
        if saved is not None:
            at_hand = self.model_at_hand(saved)
            if at_hand is not None:
                return self._watch_override(saved), at_hand, _stored_hash(saved), None, None
            if not wait:
                default = self.default_workspace()
                shown = replace(saved, model_name=default.model_name, model_text=default.model_text,
                                model_hash=default.model_hash)
                return (self._watch_override(shown), self.default_model[0], self.default_model[1], None,
                        self._watch_override(saved))
            try:
                model, digest = self.model_of(saved)
                return self._watch_override(saved), model, digest, None, None
            except (ModelError, WorkspaceError) as exc:
                problem = f"the saved workspace's model does not read: {exc}"
        return (self._watch_override(self.default_workspace()), self.default_model[0], self.default_model[1],
                problem, None)

    def model_at_hand(self, ws: Workspace) -> LoadedModel | None:
        """The workspace's model where it needs no reading (opened by the server, or read lately)."""
        options = self.load_options_of(ws)
        digest = _content_hash(ws)
        known = self._server_models.get(digest)
        if known is not None and known.name == ws.model_name and known.load == options:
            return known
        key = self._read_key(digest, ws.model_name, options)
        with self._read_lock:
            known = self._read.get(key)
            if known is not None:
                self._read.move_to_end(key)
            return known

    def default_workspace(self) -> Workspace:
        model, digest = self.default_model
        vertex, fragment = self.default_shaders
        return Workspace(vertex=vertex, fragment=fragment, model_name=model.name, model_text=model.text,
                         model_hash=digest if model.text is None else None,
                         style=self._first_style())

    def load_options_of(self, ws: Workspace) -> dict:
        """``toonshade.load``'s options for a workspace: its Model tab's, the normals defaulting
        to its style's (r73's for thesis and the user shaders, as the CLI's)."""
        return ws.model_options.load_kwargs(self.style_object(ws.style))

    def model_of(self, ws: Workspace) -> tuple[LoadedModel, str | None]:
        """(the workspace's model, its stored hash or None for a text model): at hand, else read."""
        known = self.model_at_hand(ws)
        if known is not None:
            return known, _stored_hash(ws)
        options = self.load_options_of(ws)
        if ws.model_text is not None:
            data, captured = ws.model_text.encode("utf-8"), self._captured_for(ws.model_name)
        else:
            data = self.store.read_model(ws.model_hash, ws.model_name)
            server = self._server_models.get(ws.model_hash)       # the server's own, read with other options
            captured = server.side_files if server is not None and server.name == ws.model_name else None
        return self._read_saved(data, _content_hash(ws), ws.model_name, captured, options), _stored_hash(ws)

    # -- --watch
    def _read_watched(self) -> tuple[str, str]:
        texts = []
        for path in self.config.watch:
            try:
                texts.append(Path(path).read_text("utf-8"))
            except (OSError, UnicodeDecodeError) as exc:
                raise StudioError(f"{path}: cannot read the watched shader: {exc}") from None
        return texts[0], texts[1]

    def _watch_override(self, ws: Workspace) -> Workspace:
        if self._watched is not None:
            ws.vertex, ws.fragment = self._watched
        return ws

    async def _watch(self) -> None:
        paths = [Path(p) for p in self.config.watch]

        def stamp():
            out = []
            for p in paths:
                try:
                    st = p.stat()
                    out.append((st.st_mtime_ns, st.st_size))
                except OSError:
                    out.append(None)
            return tuple(out)

        last = stamp()
        while True:
            await asyncio.sleep(WATCH_INTERVAL_S)
            now = stamp()
            if now == last or None in now:
                continue
            last = now
            try:
                texts = self._read_watched()
            except StudioError as exc:
                log.warning("%s", exc)
                continue
            if texts == self._watched:
                continue
            self._watched = texts
            log.info("shader files changed: reloading %s", ", ".join(map(str, paths)))
            for session in list(self.sessions):
                session.external_shaders(*texts)

    # -- life cycle
    def startup(self) -> None:
        self.workers.start()
        self.reader.prepare_soon()
        if self.config.watch:
            self._watch_task = asyncio.get_running_loop().create_task(self._watch())

    def shutdown(self) -> None:
        if self._watch_task is not None:
            self._watch_task.cancel()
        for session in list(self.sessions):
            session.close()
        self.workers.close()
        self.reader.close()


def install(config: StudioConfig) -> Studio:
    """Set the studio up on NiceGUI's app; the page is ``/``."""
    from nicegui import app

    from . import page

    studio = Studio(config)
    app.on_startup(studio.startup)
    app.on_shutdown(studio.shutdown)
    app.add_middleware(UploadLimit, max_bytes=config.max_upload)
    app.add_middleware(RequestGuard, host=config.host, port=config.port, token=config.token,   # outermost
                       extra_hosts=tuple(config.allowed_hosts))

    token_ok = re.compile(r"^[A-Za-z0-9_-]{10,64}$")

    @app.get(ROUTE, include_in_schema=False)
    def frame(token: str, name: str):
        from fastapi import HTTPException
        if not token_ok.match(token):
            raise HTTPException(status_code=404, detail="no such frame")
        return studio.frames.response(token)

    page.register(studio)
    return studio


def _check_port(host: str, port: int) -> None:
    """Fail with one clear line when the address is taken (before anything starts)."""
    import socket
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise StudioError(f"cannot listen on {host}: {exc.strerror}") from None
    family, _, _, _, address = infos[0]
    with socket.socket(family, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(address)
        except OSError as exc:
            raise StudioError(f"cannot listen on {host}:{port}: {exc.strerror} (choose another --port)") from None


def run(config: StudioConfig) -> None:
    """Start the studio server (blocks until it stops)."""
    from nicegui import ui

    _check_port(config.host, config.port)
    warning = exposure_warning(config.host, config.port)
    if warning:
        import click
        click.echo(warning, err=True)
    if config.token is None and not is_loopback(config.host):
        config.token = new_token()             # beyond loopback a token is required (printed in the URL)
    from engineio.payload import Payload
    Payload.max_decode_packets = POLLING_PACKETS
    from nicegui import app
    from nicegui.storage import Storage
    Storage.path = Path(config.workspace).expanduser().resolve() / ".nicegui"   # never the current directory
    app.storage = Storage()
    studio = install(config)
    import click
    shown = config.host if ":" not in config.host else f"[{config.host}]"
    if config.host.strip("[]") in ("0.0.0.0", "::"):
        import socket
        shown = socket.gethostname()
    query = f"?token={config.token}" if config.token else ""
    click.echo(f"toonshade studio on http://{shown}:{config.port}/{query} (workspace {studio.store.root}; Ctrl+C stops)")
    ui.run(host=config.host, port=config.port, show=config.show, reload=False, title="toonshade studio",
           storage_secret=studio.store.secret(), show_welcome_message=False, favicon="🎨",
           reconnect_timeout=RECONNECT_S)
