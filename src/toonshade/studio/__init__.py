"""The studio: the thesis's shader application in the browser, rendered by Python.

``toonshade studio`` (see ``cli/studio.py``) calls :func:`run`. Modules:
``app`` (server set-up), ``page`` (layout), ``style_tab``, ``session`` (one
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
