"""The studio's render processes: which one draws a request.

A shader that never finishes a frame holds its render process until the
watchdog kills it (:mod:`~toonshade.studio.worker`); every request queued
behind it waits that long. So a program no tab has drawn a frame with yet is
tried in a process of its own, the *trial* process: a visitor's new (maybe
hanging) shader stalls only the other untried programs, never the presets
and the programs already proven, which the *preview* process draws. A
program that draws a frame in the trial process is proven from then on (the
most recent :data:`PROVEN_PROGRAMS`); one that later stops the preview process
(a loop that only runs long at another size) is proven no more. Turntable
exports have a process of their own too (:attr:`RenderPool.export`). The
trial and export processes start on first use.
"""
from __future__ import annotations

from collections import OrderedDict

from .worker import FrameRequest, FrameResult, RenderWorker, program_key

#: programs (by their key) remembered as proven: drawn by the preview process
PROVEN_PROGRAMS = 256


class RenderPool:
    def __init__(self, watchdog_s: float, trusted: tuple[str, str] | None = None):
        self.watchdog_s = watchdog_s
        self.preview = RenderWorker(watchdog_s=watchdog_s)
        self._trial: RenderWorker | None = None
        self._export: RenderWorker | None = None
        self.proven: OrderedDict[str, None] = OrderedDict()
        if trusted is not None:                       # the studio's own shaders: proven from the start
            self.proven[program_key(trusted)] = None

    @property
    def trial(self) -> RenderWorker:
        """The process that tries programs no tab has drawn a frame with yet."""
        if self._trial is None:                       # (warm: a tried program gets the watchdog's limit)
            self._trial = RenderWorker(watchdog_s=self.watchdog_s, warm=True).start()
        return self._trial

    @property
    def export(self) -> RenderWorker:
        """The process for turntables (an export never holds up a tab's frames)."""
        if self._export is None:
            self._export = RenderWorker(watchdog_s=self.watchdog_s).start()
        return self._export

    def worker_for(self, req: FrameRequest) -> RenderWorker:
        """The preview process for presets and proven programs, the trial process for the rest."""
        if req.op != "render" or req.shaders is None:
            return self.preview
        key = program_key(req.shaders)
        if key in self.proven:
            self.proven.move_to_end(key)
            return self.preview
        return self.trial

    async def render(self, req: FrameRequest) -> FrameResult:
        worker = self.worker_for(req)
        result = await worker.render(req)
        if req.shaders is not None and req.op == "render":
            key = program_key(req.shaders)
            if worker is not self.preview and result.ok and result.used == "requested":
                self.proven[key] = None
                while len(self.proven) > PROVEN_PROGRAMS:
                    self.proven.popitem(last=False)
            elif worker is self.preview and (result.error or {}).get("kind") in ("watchdog", "crash"):
                self.proven.pop(key, None)            # it stopped the preview process: tried apart again
        return result

    def forget(self, session: str, mesh_keys: set[str] = frozenset()) -> None:
        for worker in (self.preview, self._trial, self._export):
            if worker is not None:
                worker.forget(session, mesh_keys)

    def start(self) -> None:
        self.preview.start()

    def close(self) -> None:
        for worker in (self.preview, self._trial, self._export):
            if worker is not None:
                worker.close()
