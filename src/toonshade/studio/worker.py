"""The render worker: one render process, requests from every tab, a watchdog.

* One child process (``render_child.py``) owns the headless GL context; a
  dispatcher thread here feeds it one request at a time.
* Latest request wins: each tab has at most one request waiting; a newer one
  replaces it (the replaced caller gets ``superseded``).
* Watchdog: a frame that takes longer than ``watchdog_s`` (a shader that never
  finishes) gets the process killed and a fresh one started; the caller gets
  ``error.kind == "watchdog"`` and renders on with its last good program. The
  verdict is the caller's own: that tab's (program, model, size) is not drawn
  again; other tabs, other models and other sizes still draw that program (the
  built-in default included), so a slow upload in one tab disables nothing for
  anyone else.
* Turntables report each frame (``FrameRequest.on_progress``); the studio
  draws them with a second worker of their own (``Studio.export_worker``), so
  an export never holds up any tab's preview.
"""
from __future__ import annotations

import asyncio
import hashlib
import logging
import subprocess
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

from .child import spawn

log = logging.getLogger("toonshade.studio")
#: a tab whose programs the watchdog stopped this many times within HANG_WINDOW_S seconds draws
#: its last good program until the window has passed (each variant of a hanging shader is a new
#: program, which the watchdog's per-program verdicts would try every time)
HANG_STRIKES = 3
HANG_WINDOW_S = 120.0
#: a model's first frame also finds what a style needs of it once (its lines' topology): the
#: watchdog allows it this many seconds more per million triangles
FIRST_FRAME_S_PER_MTRI = 5.0


@dataclass
class FrameRequest:
    session: str
    mesh_key: str
    mesh: Any                                    # toonshade.Mesh; sent to the process once per key
    width: int
    height: int
    shaders: tuple[str, str] | None = None       # (vertex, fragment) to try
    fallback: tuple[str, str] | None = None      # the last good program, drawn when `shaders` fail
    style: Any = "thesis"
    yaw: float = 0.0
    pitch: float = 0.0
    zoom: float = 1.0                            # a dolly of the Renderer's fit camera (the CLI's --camera fit)
    options: dict[str, Any] = field(default_factory=dict)   # light, color, background, ...
    format: str = "jpeg"
    quality: int = 85
    op: str = "render"                           # or "turntable": a whole turn, written by toonshade.export
    export: dict[str, Any] | None = None         # turntable: {"suffix": ".gif", "frames": n, "fps": f} (one turn)
    timeout: float | None = None                 # watchdog limit for this request (None: the worker's)
    budget: float | None = None                  # the most seconds the whole request may take (a turntable's
                                                 # frames together; the watchdog guards each frame too)
    on_start: Any = None                         # called (from the worker thread) when drawing begins
    on_progress: Any = None                      # turntable: called (worker thread) with (frames done, frames)
    clip: Any = None                             # the model's toonshade.motion.Animation, sent with its mesh
    clip_time: float | None = None               # draw the clip's pose at this time (Animate of a clip)
    clip_name: str | None = None                 # which of the file's clips (None: its first)

    def verdict_key(self) -> tuple[str, str, str, int, int] | None:
        """What a watchdog verdict on this request applies to: (tab, program, model, width, height)."""
        if self.shaders is None:
            return None
        return (self.session.split(":", 1)[0], program_key(self.shaders), self.mesh_key,
                int(self.width), int(self.height))

    def message(self) -> dict[str, Any]:
        return {"op": self.op, "export": self.export, "mesh_key": self.mesh_key, "width": int(self.width), "height": int(self.height),
                "shaders": self.shaders, "fallback": self.fallback, "style": self.style,
                "yaw": float(self.yaw), "pitch": float(self.pitch), "zoom": float(self.zoom),
                "options": self.options, "format": self.format, "quality": int(self.quality),
                "clip_time": self.clip_time, "clip_name": self.clip_name}


@dataclass
class FrameResult:
    ok: bool
    image: bytes | None = None
    error: dict[str, Any] | None = None
    superseded: bool = False
    used: str = ""                    # "requested" or "fallback"
    width: int = 0
    height: int = 0
    render_ms: float = 0.0
    encode_ms: float = 0.0
    total_ms: float = 0.0
    #: the FramingWarning texts of this frame (a camera that does not frame the model); the
    #: render process keeps them off its stderr and the tab shows them once in its status
    warnings: list[str] = field(default_factory=list)


class RenderWorker:
    def __init__(self, *, watchdog_s: float = 5.0, first_frame_s: float = 60.0, warm: bool = False):
        self.watchdog_s = watchdog_s
        self.first_frame_s = first_frame_s      # a fresh process also creates its GL context
        #: draw a frame of its own in every new process before any request (:meth:`_warm_up`), so
        #: that a request's frame is judged by the watchdog, not by the first frame's allowance
        self.warm = warm
        self._cond = threading.Condition()
        self._pending: OrderedDict[str, tuple[FrameRequest, asyncio.AbstractEventLoop, asyncio.Future]] = OrderedDict()
        self._proc = None
        self._conn = None
        self._meshes: set[str] = set()
        self._drawn: set[str] = set()           # meshes the process has drawn a frame of
        self._forget: set[str] = set()          # meshes to drop from the render process (closed tabs)
        self._fresh = True
        self._closed = False
        self._thread: threading.Thread | None = None
        self.restarts = 0
        #: the watchdog's verdicts, each for one (tab, program, model, width, height): see verdict_key
        self.hung: set[tuple[str, str, str, int, int]] = set()
        #: tab -> when its programs hung the process (a tab cycling hanging variants is throttled)
        self.hangs: dict[str, list[float]] = {}

    # -- life cycle
    def start(self) -> "RenderWorker":
        if self._thread is None:
            self._spawn()
            self._thread = threading.Thread(target=self._run, name="toonshade-render", daemon=True)
            self._thread.start()
        return self

    def _spawn(self) -> None:
        self._proc, self._conn = spawn("toonshade.studio.render_child")
        self._meshes = set()
        self._drawn = set()
        self._fresh = True

    def _restart(self) -> None:
        self._kill()
        self._spawn()
        self.restarts += 1
        if self.warm:
            self._warm_up()

    def _warm_up(self) -> None:
        """A frame of a one-triangle model in the new process (its GL context made, its
        first program compiled): from then on every frame has the watchdog's limit."""
        from .models import released_model
        model = released_model()
        try:
            self._conn.send({"op": "mesh", "key": model.key, "mesh": model.mesh, "clip": None})
            if not self._conn.poll(self.first_frame_s) or "kept" not in self._conn.recv():
                return
            self._meshes.add(model.key)
            self._conn.send(FrameRequest(session="warm-up", mesh_key=model.key, mesh=model.mesh, width=8, height=8,
                                         style="diffuse").message())
            if self._conn.poll(self.first_frame_s) and self._conn.recv().get("ok"):
                self._drawn.add(model.key)
                self._fresh = False
        except (EOFError, OSError, BrokenPipeError):
            log.warning("render process %s did not warm up", self.pid)

    def _kill(self) -> None:
        proc, conn = self._proc, self._conn
        self._proc = self._conn = None
        if conn is not None:
            conn.close()
        if proc is not None and proc.poll() is None:
            proc.kill()
        if proc is not None:
            try:
                proc.wait(5)
            except subprocess.TimeoutExpired:
                log.warning("render process %s did not exit", proc.pid)

    def close(self) -> None:
        with self._cond:
            self._closed = True
            pending = list(self._pending.values())
            self._pending.clear()
            self._cond.notify_all()
        for _, loop, fut in pending:
            _resolve(loop, fut, FrameResult(ok=False, superseded=True))
        if self._conn is not None:
            try:
                self._conn.send({"op": "quit"})
            except (OSError, BrokenPipeError):
                pass
        if self._proc is not None:
            try:
                self._proc.wait(2)
            except subprocess.TimeoutExpired:
                pass
        self._kill()
        if self._thread is not None:
            self._thread.join(5)

    def forget(self, session: str, mesh_keys: set[str] = frozenset()) -> None:
        """A tab closed: drop its verdicts, and these meshes from the render process (they are
        sent again if another tab draws them)."""
        with self._cond:
            self.hung = {k for k in self.hung if k[0] != session}
            self.hangs.pop(session, None)
            self._forget |= set(mesh_keys)
            self._cond.notify()

    @property
    def pid(self) -> int | None:
        return self._proc.pid if self._proc is not None else None

    # -- requests
    async def render(self, req: FrameRequest) -> FrameResult:
        loop = asyncio.get_running_loop()
        fut: asyncio.Future = loop.create_future()
        with self._cond:
            if self._closed:
                return FrameResult(ok=False, superseded=True)
            old = self._pending.pop(req.session, None)
            self._pending[req.session] = (req, loop, fut)
            self._cond.notify()
        if old is not None:
            _resolve(old[1], old[2], FrameResult(ok=False, superseded=True))
        return await fut

    def _run(self) -> None:
        if self.warm:
            self._warm_up()
        while True:
            with self._cond:
                while not self._pending and not self._closed and not self._forget:
                    self._cond.wait()
                if self._closed:
                    return
                forget, self._forget = self._forget, set()
                self._drop_meshes(forget - {r.mesh_key for r, _, _ in self._pending.values()})
                if not self._pending:
                    continue
                _, (req, loop, fut) = self._pending.popitem(last=False)
            try:
                result = self._serve(req)
            except Exception as exc:        # noqa: BLE001 - keep the dispatcher alive whatever happens
                log.exception("render worker failed")
                result = FrameResult(ok=False, error={"kind": "render", "text": f"{type(exc).__name__}: {exc}"})
            _resolve(loop, fut, result)

    def _drop_meshes(self, keys: set[str]) -> None:
        keys &= self._meshes
        if not keys or self._conn is None:
            return
        self._meshes -= keys
        try:
            self._conn.send({"op": "forget", "keys": sorted(keys)})
        except (OSError, BrokenPipeError):
            pass                                  # the process is gone; the next frame starts a new one

    def _serve(self, req: FrameRequest) -> FrameResult:
        t0 = time.perf_counter()
        if req.on_start is not None:
            req.on_start()
        held = None                             # why the last good program is drawn instead of the asked one
        if req.verdict_key() in self.hung:      # e.g. a request queued before the watchdog fired
            if req.fallback is None:
                return FrameResult(ok=False, error=_hung_error())
            held = _hung_error()
        elif wait := self.throttled(req):       # a new program of a tab whose programs keep hanging
            held = {"kind": "hung", "text": f"this tab's programs stopped the renderer {HANG_STRIKES} times within "
                                            f"{HANG_WINDOW_S:g} s: a new program is tried in {wait:.0f} s; showing "
                                            f"the last good program"}
        if held is not None:
            req.shaders, req.fallback = req.fallback, None
        if self._proc is None or self._proc.poll() is not None:
            self._restart()
        triangles = getattr(req.mesh, "triangle_count", 0)
        for _attempt in range(2):
            try:
                if req.mesh_key not in self._meshes:
                    # moving a model into the process and uploading it (seconds for millions of
                    # triangles) is acknowledged on its own, within the first frame's limit: it
                    # is nobody's shader
                    self._conn.send({"op": "mesh", "key": req.mesh_key, "mesh": req.mesh, "clip": req.clip})
                    if not self._conn.poll(self.first_frame_s) or "kept" not in self._conn.recv():
                        self._restart()
                        return FrameResult(ok=False, total_ms=(time.perf_counter() - t0) * 1e3, error={
                            "kind": "render", "text": f"the model ({triangles:,} triangles) could not be moved into "
                                                      f"the render process within {self.first_frame_s:g} s"})
                    self._meshes.add(req.mesh_key)
                self._conn.send(req.message())
                limit = self.first_frame_s if self._fresh else (req.timeout or self.watchdog_s)
                if req.mesh_key not in self._drawn:
                    limit += FIRST_FRAME_S_PER_MTRI * triangles / 1e6
                reply = self._answer(req, limit)
                if reply is None:
                    if req.shaders is not None and req.op == "render":
                        self.hung.add(req.verdict_key())
                        self.hangs.setdefault(req.session.split(":", 1)[0], []).append(time.monotonic())
                    self._restart()
                    spent = time.perf_counter() - t0
                    text = (f"stopped after {spent:.0f} s, its budget of {req.budget:g} s (render process restarted)"
                            if req.budget is not None and spent >= req.budget else
                            f"the shader did not finish a frame within {limit:g} s and was stopped "
                            f"(render process restarted); showing the last good program"
                            if req.shaders is not None and req.fallback is not None and req.shaders != req.fallback else
                            f"a frame of this model ({triangles:,} triangles at {req.width}x{req.height}) did not "
                            f"finish within {limit:g} s and was stopped (render process restarted)")
                    return FrameResult(ok=False, total_ms=spent * 1e3, error={"kind": "watchdog", "text": text})
            except (EOFError, OSError, BrokenPipeError):
                if req.shaders is not None and req.fallback is not None and req.op == "render":
                    self.hung.add(req.verdict_key())   # a new program that kills the process: not again
                self._restart()
                return FrameResult(ok=False, total_ms=(time.perf_counter() - t0) * 1e3, error={
                    "kind": "crash", "text": "the render process stopped unexpectedly and was restarted"})
            self._fresh = False
            if reply.get("need_mesh"):            # the process lost it (cache eviction)
                self._meshes.discard(req.mesh_key)
                self._drawn.discard(req.mesh_key)
                continue
            self._drawn.add(req.mesh_key)
            if held is not None:
                reply["ok"], reply["error"], reply["used"] = False, held, "fallback"
            return FrameResult(ok=bool(reply.get("ok")), image=reply.get("image"), error=reply.get("error"),
                               used=reply.get("used", ""), width=reply.get("width", 0),
                               height=reply.get("height", 0), render_ms=reply.get("render_ms", 0.0),
                               encode_ms=reply.get("encode_ms", 0.0),
                               total_ms=(time.perf_counter() - t0) * 1e3,
                               warnings=[str(w) for w in reply.get("warnings") or ()][:4])
        return FrameResult(ok=False, error={"kind": "render", "text": "the render process could not keep the model"})

    def throttled(self, req: FrameRequest) -> float:
        """Seconds until ``req``'s tab may try a new program again (0: now): a tab whose programs
        stopped the process HANG_STRIKES times within HANG_WINDOW_S draws its last good one until
        the oldest of those leaves the window (the other tabs keep their frame rate)."""
        if req.op != "render" or req.shaders is None or req.fallback is None:
            return 0.0
        tab = req.session.split(":", 1)[0]
        now = time.monotonic()
        times = [t for t in self.hangs.get(tab, ()) if now - t < HANG_WINDOW_S]
        self.hangs[tab] = times
        return HANG_WINDOW_S - (now - times[-HANG_STRIKES]) if len(times) >= HANG_STRIKES else 0.0

    def _answer(self, req: FrameRequest, limit: float) -> dict | None:
        """The process's answer to ``req``, or None when it gave none within ``limit`` s.

        A turntable sends ``{"progress": k, "total": n}`` after each frame; those
        go to ``req.on_progress`` and restart the watchdog (it guards each frame);
        ``req.budget`` bounds them all together.
        """
        deadline = None if req.budget is None else time.monotonic() + req.budget
        while True:
            wait = limit if deadline is None else min(limit, max(0.0, deadline - time.monotonic()))
            if not self._conn.poll(wait):
                return None
            reply = self._conn.recv()
            if "progress" not in reply:
                return reply
            self._fresh = False
            limit = req.timeout or self.watchdog_s
            if req.on_progress is not None:
                try:
                    req.on_progress(int(reply["progress"]), int(reply.get("total", 0)))
                except Exception:           # noqa: BLE001 - a progress display must not stop the export
                    log.exception("progress callback failed")


def program_key(shaders: tuple[str, str]) -> str:
    return hashlib.sha256("\0".join(shaders).encode("utf-8")).hexdigest()


def _hung_error() -> dict[str, Any]:
    return {"kind": "hung", "text": "this shader was stopped by the watchdog (it did not finish a frame); "
                                    "showing the last good program"}


def _resolve(loop: asyncio.AbstractEventLoop, fut: asyncio.Future, result: FrameResult) -> None:
    def setter() -> None:
        if not fut.done():
            fut.set_result(result)
    try:
        loop.call_soon_threadsafe(setter)
    except RuntimeError:               # the loop is closed: nobody waits any more
        pass
