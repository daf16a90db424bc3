"""``toonshade.Viewer``: an orbiting viewer in a notebook, rendered on the
kernel and streamed to the browser by ``jupyter_rfb`` (the remote frame
buffer widget pygfx uses). Drag to orbit, wheel to zoom, double-click to
reset: the studio's own view (:mod:`toonshade.studio.view`).

Without ``jupyter_rfb`` / ``ipywidgets`` it shows a still picture instead."""
from __future__ import annotations

import sys

from .core import _lock, as_mesh, make_style, settings_list, shared_renderer, show
from .media import Image, png_bytes

VIEWER_SIZE = (480, 400)
MIN_SIDE = 16


def widgets_available() -> tuple[bool, str]:
    """(True, "") when jupyter_rfb and ipywidgets import, else (False, why)."""
    missing = []
    for name in ("jupyter_rfb", "ipywidgets"):
        try:
            __import__(name)
        except Exception:       # noqa: BLE001 - any failure to import means no widget
            missing.append(name)
    if missing:
        return False, (f"{' and '.join(missing)} not installed: showing a still picture "
                       "(pip install 'toonshade[notebook]' for the interactive viewer)")
    return True, ""


_VIEWER_CLASS = None


def _viewer_class():
    global _VIEWER_CLASS
    if _VIEWER_CLASS is not None:
        return _VIEWER_CLASS
    import jupyter_rfb

    from ..studio.view import View

    class RfbViewer(jupyter_rfb.RemoteFrameBuffer):
        """The interactive viewer (a ``jupyter_rfb.RemoteFrameBuffer``).

        ``viewer.style = "ink"`` changes the style (and drops the ``set``
        parameters), ``viewer.set(key=value)`` changes parameters as
        ``--set`` does (``viewer.set(**{"lines.width": 3})``, or
        ``lines__width=3``); both re-render. ``viewer.view`` is the
        orbit (``yaw`` and ``pitch`` in degrees, ``zoom``); ``viewer.reset()``;
        ``viewer.snapshot()`` is the current picture as a toonshade Image."""

        def __init__(self, mesh, style, size, settings, renderer, render_options):
            w, h = size
            super().__init__(css_width=f"{w}px", css_height=f"{h}px", resizable=True)
            self.mesh = mesh
            self.view = View()
            self._renderer = renderer
            self._options = dict(render_options)
            self._size = (int(w), int(h))
            self._base = make_style(style)
            self._settings: list[str] = []
            self._style = self._base
            self.set(settings)
            self._frame = None
            self._key = None
            self.cursor = "grab"

        # -- style
        @property
        def style(self):
            """The current Style (with the ``set`` parameters applied)."""
            return self._style

        @style.setter
        def style(self, value) -> None:
            base = make_style(value)
            self._base, self._style, self._settings = base, base, []
            self.request_draw()

        @property
        def settings(self) -> list[str]:
            """The ``key=value`` parameters set on the style so far."""
            return list(self._settings)

        def set(self, settings=None, **kwargs) -> None:
            """Change style parameters (``--set`` keys); a bad key or value raises
            and changes nothing."""
            items = settings_list(settings, **kwargs)
            if not items:
                return
            style = make_style(self._base, self._settings + items)
            self._settings += items
            self._style = style
            self.request_draw()

        # -- size
        @property
        def size(self) -> tuple[int, int]:
            return self._size

        def resize(self, width: int, height: int) -> None:
            w, h = max(MIN_SIDE, int(round(width))), max(MIN_SIDE, int(round(height)))
            limit = self._renderer.max_size
            self._size = (min(w, limit), min(h, limit))
            self.request_draw()

        def reset(self) -> None:
            """Back to the first view (as a double-click)."""
            self.view.reset()
            self.request_draw()

        # -- frames
        def render(self):
            """The current frame, (H, W, 4) uint8 RGBA (rendered when something changed)."""
            v = self.view
            key = (id(self._style), tuple(self._settings), v.current_yaw(), v.pitch, v.zoom, self._size)
            if self._frame is None or key != self._key:
                options = {"camera": "fit", **self._options}
                with _lock:
                    self._frame = self._renderer.render(self.mesh, style=self._style, yaw=key[2], pitch=v.pitch,
                                                        zoom=v.zoom, size=self._size, **options)
                self._key = key
            return self._frame

        def get_frame(self):
            return self.render()

        def handle_event(self, event: dict) -> None:
            kind = event.get("type") or event.get("event_type")
            if kind == "resize":
                self.resize(event.get("width", self._size[0]), event.get("height", self._size[1]))
            elif kind == "pointer_down":
                if event.get("button", 1) == 1:
                    self.view.press(float(event.get("x", 0)), float(event.get("y", 0)))
                    self.cursor = "grabbing"
            elif kind == "pointer_move":
                buttons = event.get("buttons", ())
                mask = 1 if (1 in buttons if isinstance(buttons, (tuple, list)) else int(buttons) & 1) else 0
                if self.view.drag(float(event.get("x", 0)), float(event.get("y", 0)), mask):
                    self.request_draw()
            elif kind == "pointer_up":
                self.view.release()
                self.cursor = "grab"
            elif kind == "wheel":
                self.view.wheel(float(event.get("dy", 0)))
                self.request_draw()
            elif kind == "double_click":
                self.reset()

        def snapshot(self, pixel_ratio=None) -> Image:      # noqa: ARG002 - jupyter_rfb's signature
            """The current picture, a toonshade Image (``_repr_png_``, ``.save``)."""
            return Image(self.render())

        def _repr_mimebundle_(self, **kwargs):
            # the widget where a frontend runs it; the picture (PNG) for everything else
            # (an exported or a static notebook), as jupyter_rfb's own snapshot does
            bundle = super(jupyter_rfb.RemoteFrameBuffer, self)._repr_mimebundle_(**kwargs)
            data = bundle[0] if isinstance(bundle, tuple) else bundle
            if isinstance(data, dict):
                try:
                    data["image/png"] = png_bytes(self.render())
                except Exception:       # noqa: BLE001 - the widget still shows
                    pass
            return bundle

        def __repr__(self) -> str:
            return (f"<toonshade.Viewer {self._size[0]}x{self._size[1]} style={self._style.name!r} "
                    f"yaw={self.view.yaw:.3g} pitch={self.view.pitch:.3g} zoom={self.view.zoom:.3g}>")

    _VIEWER_CLASS = RfbViewer
    return RfbViewer


def Viewer(model, style="cel", size=VIEWER_SIZE, *, set=None, renderer=None, **options):  # noqa: N802 - a widget
    """An interactive viewer of ``model`` (a Mesh, a path or an example name)
    in ``style`` at ``size`` (w, h): drag to orbit, wheel to zoom,
    double-click to reset; ``viewer.style = ...`` and ``viewer.set(key=value)``
    re-render; ``viewer.snapshot()`` is the current picture. ``options`` go to
    :meth:`Renderer.render` (``ssaa``, ``light``, ``background``...) or, for a
    path or a name, to :func:`toonshade.load`.

    Where jupyter_rfb or ipywidgets are not installed, returns the still
    picture (a :class:`toonshade.notebook.Image`) and says so in one line."""
    ok, why = widgets_available()
    if not ok:
        print(f"toonshade.Viewer: {why}", file=sys.stderr)
        return show(model, style, set=set, size=size, renderer=renderer, camera="fit", **options)
    from .core import LOAD_OPTIONS
    load_options = {k: options.pop(k) for k in LOAD_OPTIONS if k in options}
    mesh = as_mesh(model, make_style(style, set), **load_options)
    from ..render import parse_size
    return _viewer_class()(mesh, style, parse_size(size), set, renderer or shared_renderer(), options)
