"""Attacks on the studio by one visitor, measured on another (issue 23, item 2): while Mallory
uploads models that cost seconds of CPU and hundreds of MB to read, Alice's animation keeps
its frame rate; afterwards the server's CPU returns to idle within 10 s and its memory to
within 100 MB of where it was."""
from __future__ import annotations

import asyncio
import os
import time

import numpy as np
import pytest

from toonshade.studio.config import StudioConfig

from .helpers import session_of, until

pytestmark = pytest.mark.asyncio


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20


def _cpu_s() -> float:
    t = os.times()
    return t.user + t.system


def _grid_obj(n: int) -> bytes:
    y, x = np.mgrid[0:n, 0:n].reshape(2, -1)
    verts = "\n".join(f"v {a} {b} {(a * b) % 7}" for a, b in zip(x.tolist(), y.tolist()))
    i = (np.arange(n - 1)[:, None] * n + np.arange(n - 1)[None, :]).reshape(-1) + 1
    faces = np.stack([i, i + 1, i + n, i + 1, i + n + 1, i + n], axis=1).reshape(-1, 3)
    return (verts + "\n" + "\n".join(f"f {a} {b} {c}" for a, b, c in faces.tolist()) + "\n").encode()


async def _frames_in(session, seconds: float) -> float:
    start = session.stats.frames
    await asyncio.sleep(seconds)
    return (session.stats.frames - start) / seconds


async def test_uploads_that_cost_seconds_do_not_stop_another_visitors_frames(tmp_path):
    from nicegui import ui
    from nicegui.elements.upload_files import SmallFileUpload

    import hostile_corpus
    from .conftest import studio_simulation
    heavy = _grid_obj(700)                                        # ~1M triangles of text: seconds to read
    bombs = [(files, label) for base, label, files in hostile_corpus.corpus(per_base=0)
             if label in ("amplified", "billion-laughs", "node-fan-1M", "placement-bomb", "deep-100000")]
    config = StudioConfig(workspace=tmp_path / "ws", show=False, max_triangles=500_000)
    async with studio_simulation(config) as (studio, new_user):
        alice = new_user()
        await alice.open("/")
        a = session_of(studio)
        await until(lambda: a.last_image is not None, what="alice's first frame")
        a.animate()
        await asyncio.sleep(2.0)                                  # the reader kept ready has started
        rss_before = _rss_mb()
        before = await _frames_in(a, 4.0)
        mallory = new_user()
        await mallory.open("/")
        m = next(s for s in studio.sessions if s is not a)
        upload = next(e for e in mallory.client.elements.values() if isinstance(e, ui.upload))
        done: list[str] = []

        async def attack():
            files = [("heavy.obj", heavy)] + [(next(iter(f)), next(iter(f.values()))) for f, _ in bombs]
            for name, data in files:
                await upload.handle_uploads([SmallFileUpload(name=name, content_type="application/octet-stream",
                                                             _data=data)])
                done.append(name)
        task = asyncio.ensure_future(attack())
        during = await _frames_in(a, 6.0)
        await asyncio.wait_for(task, 240)
        assert m.model.name != "heavy.obj"                        # refused: past the studio's triangle limit
        a.stop()
        await asyncio.sleep(1.0)
        idle_at = None
        t0 = time.monotonic()
        while time.monotonic() - t0 < 10.0:
            c0 = _cpu_s()
            await asyncio.sleep(1.0)
            if _cpu_s() - c0 < 0.25:                              # under a quarter of a core
                idle_at = time.monotonic() - t0
                break
        grown = _rss_mb() - rss_before
        print(f"alice {before:.1f} frames/s before, {during:.1f} during {len(done)} uploads; server idle after "
              f"{idle_at} s; RSS grew {grown:.0f} MB")
        assert before > 0 and during >= 0.5 * before, (before, during)
        assert idle_at is not None, "the server's CPU did not return to idle within 10 s"
        assert grown < 100, f"the server's RSS grew {grown:.0f} MB"
