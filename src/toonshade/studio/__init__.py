"""The studio: the thesis's shader application in the browser, rendered by Python.

``toonshade studio`` (see ``cli/studio.py``) calls :func:`run`; it needs the
``studio`` extra (NiceGUI, FastAPI): nothing outside this package and
``cli/studio.py`` imports them. Frames are ``Renderer.render(camera="fit",
yaw=, pitch=, zoom=, size=)`` and turntables ``Renderer.frames``, as on the
command line. Modules: ``app`` (server set-up), ``page`` (``StudioPage``: the
layout and its handlers), ``style_tab``, ``session`` (one
tab's state and render loop), ``worker`` / ``render_child`` (the render
process and its watchdog), ``workspace`` (saving), ``models``, ``params``,
``view``, ``frames``, ``upload_limit``, ``config``.
"""
from .config import StudioConfig

__all__ = ["StudioConfig", "run", "install"]


def run(config: StudioConfig) -> None:
    from .app import run as _run
    _run(config)


def install(config: StudioConfig):
    from .app import install as _install
    return _install(config)
