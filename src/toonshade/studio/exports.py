"""Export from the page: the current view as PNG, one turn (or the file's clip) as GIF or MP4 (written by toonshade.export)."""
from __future__ import annotations

import asyncio
from dataclasses import dataclass
from typing import Callable

from ..errors import ToonshadeError

TURNTABLE_SIDE = 480                       # turntables at most this many pixels on their long side
TURNTABLE_FPS = {".gif": 15, ".mp4": 30}
#: the most seconds one frame of a turntable may take, and the whole turntable: a slow shader
#: cannot hold the export process (which every tab's exports share) for hours
TURNTABLE_FRAME_S = 60.0
TURNTABLE_BUDGET_S = 600.0
MIME = {".png": "image/png", ".gif": "image/gif", ".mp4": "video/mp4"}


class ExportFailed(ToonshadeError):
    """Nothing could be exported; the message says why."""


@dataclass
class Export:
    data: bytes
    filename: str
    mime: str


def _stem(session) -> str:
    return session.model.name.rsplit(".", 1)[0] or "toonshade"


async def png(studio, session) -> Export:
    """The current view at the preview's size, lossless."""
    req = session.frame_request(format="png", session=session.token + ":export")
    result = await studio.workers.render(req)
    if result.image is None:
        raise ExportFailed("nothing to export: " + "; ".join(session.status_text() or ["the frame did not render"]))
    return Export(result.image, f"{_stem(session)}.png", MIME[".png"])


def turntable_size(width: int, height: int) -> tuple[int, int]:
    """The preview's aspect, at most TURNTABLE_SIDE px, even sides (video encoders want them)."""
    scale = min(1.0, TURNTABLE_SIDE / max(width, height))
    return max(16, int(width * scale) // 2 * 2), max(16, int(height * scale) // 2 * 2)


async def turntable(studio, session, suffix: str, progress: Callable[[int, int], None] | None = None) -> Export:
    """One full turn at 1 rad/s (2 pi seconds) from the current view, drawn by ``Renderer.frames``;
    of a model whose file has a clip, that clip, looping (``toonshade animate --loop``).

    It is drawn by the studio's export process (``studio.export_worker``), so
    every tab's preview keeps its frames meanwhile; ``progress(done, frames)``
    is called on the event loop after each frame.
    """
    if suffix not in TURNTABLE_FPS:
        raise ExportFailed(f"unknown turntable format {suffix!r} (use {', '.join(TURNTABLE_FPS)})")
    from ..animation import frame_count
    w, h = turntable_size(*session.size)
    fps = TURNTABLE_FPS[suffix]
    anim = session.model.animation
    if anim is not None:                            # a file with a clip exports its clip, looping, as Animate plays it
        frames, what = len(anim.times(session.clip_name, fps, loop=True)), "clip"
    else:                                           # one turn at the thesis's speed, as `toonshade turntable` counts it
        frames, what = frame_count(fps=fps, turns=1), "turntable"
    req = session.frame_request(op="turntable", width=w, height=h, session=session.token + ":export",
                                timeout=TURNTABLE_FRAME_S, budget=TURNTABLE_BUDGET_S,
                                export={"suffix": suffix, "frames": frames, "fps": fps, "clip": anim is not None})
    if progress is not None:
        loop = asyncio.get_running_loop()
        req.on_progress = lambda done, total: loop.call_soon_threadsafe(progress, done, total)
    result = await studio.export_worker.render(req)
    if result.image is None:
        raise ExportFailed(f"{what} failed: " + ((result.error or {}).get("text") or "no frames"))
    return Export(result.image, f"{_stem(session)}-{what}{suffix}", MIME[suffix])
