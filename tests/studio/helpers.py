"""Helpers shared by the studio's user-fixture tests."""
from __future__ import annotations

import asyncio

from toonshade.studio.session import Session


def session_of(studio) -> Session:
    """The one tab's Session of a test that opened one page."""
    assert len(studio.sessions) == 1, studio.sessions
    return next(iter(studio.sessions))


async def until(predicate, timeout: float = 20.0, what: str = "condition"):
    """Wait for ``predicate()`` to hold, polling the event loop."""
    loop = asyncio.get_running_loop()
    deadline = loop.time() + timeout
    while loop.time() < deadline:
        if predicate():
            return
        await asyncio.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


async def draw_with_shaders(user, studio=None, session: Session | None = None) -> Session:
    """Pick "Thesis protocol shaders" in the top bar of an open page (a page starts on the cel
    style); ``studio``: open the page first (its one tab)."""
    if studio is not None:
        await user.open("/")
        session = session_of(studio)
    picker = user.find(marker="top-style").elements.pop()
    picker.set_value("editor")
    await until(lambda: not session.uses_style, what="the user shaders")
    # the shaders load models as three.js r73 did: the model is read again (in a child process)
    await until(lambda: session._model_task is None or session._model_task.done(), timeout=30,
                what="the model read again with the shaders' normals")
    return session
