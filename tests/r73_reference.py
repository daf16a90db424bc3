"""Render through the thesis application's own pipeline: three.js r73 in headless Chromium.

``tests/js/r73_app/`` reproduces the original application's three passes with
three@0.73.0 (see the comment at the top of its app.js); this module serves
that page from 127.0.0.1, drives Debian's ``chromium`` with Playwright for
Python (SwiftShader WebGL, no browser is ever downloaded) and returns the
canvas pixels as numpy arrays, row 0 at the top like ``toonshade.Renderer``.

    with R73Reference() as ref:
        result = ref.render(model_text, vertex_shader, fragment_shader, 400, 350)
        result.image        # (350, 400, 4) uint8, what the canvas showed

Raises :class:`R73Unavailable` when Chromium, Playwright or three.js is missing
(tests turn it into a skip with the reason) and :class:`R73Error` when the
page ran but three.js did not render (a shader error, no WebGL context).
"""
from __future__ import annotations

import base64
import functools
import http.server
import json
import shutil
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

JS_ROOT = Path(__file__).resolve().parent / "js"
APP_PAGE = "r73_app/index.html"
THREE_JS = JS_ROOT / "node_modules" / "three" / "three.js"

CHROMIUM_ARGS = [
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]


class R73Unavailable(RuntimeError):
    """Something the reference needs is not installed here."""


class R73Error(RuntimeError):
    """The page ran, but three.js r73 did not produce an image."""


@dataclass
class R73Result:
    image: np.ndarray                   # (H, W, 4) uint8, row 0 = top: the canvas
    pass1: np.ndarray | None            # the pass-1 render target, when asked for
    pass2: np.ndarray | None            # the pass-2 render target, when asked for
    gl: dict[str, Any]                  # WebGL version, renderer, context attributes
    info: dict[str, Any]                # three.js revision, faces drawn, link status
    log: list[str] = field(default_factory=list)   # three.js console warnings/errors


def find_chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: Any) -> None:   # noqa: A002 - the base class's name
        pass


def _decode(b64: str, width: int, height: int) -> np.ndarray:
    """gl.readPixels bytes (row 0 = bottom) -> (H, W, 4), row 0 = top."""
    flat = np.frombuffer(base64.b64decode(b64), dtype=np.uint8)
    if flat.size != width * height * 4:
        raise R73Error(f"expected {width * height * 4} bytes of pixels, got {flat.size}")
    return flat.reshape(height, width, 4)[::-1].copy()


class BrowserPage:
    """A page of ``tests/js`` served from 127.0.0.1 and loaded in one headless
    Chromium (Playwright, SwiftShader WebGL); ``ready`` is the JavaScript
    condition that says the page is set up. Subclasses add ``render``."""

    page_path: str = APP_PAGE
    ready: str = "() => window.r73app && window.r73app.ready === true"
    revision_expr: str = "() => window.r73app.revision"
    needs: tuple[tuple[Path, str], ...] = ((THREE_JS, "three@0.73.0"),)

    def __init__(self, chromium: str | None = None, timeout_ms: int = 60_000):
        self.chromium = chromium or find_chromium()
        if self.chromium is None:
            raise R73Unavailable("Chromium is not installed (apt-get install chromium; .ci/run installs it)")
        for path, what in self.needs:
            if not path.exists():
                raise R73Unavailable(f"{what} is not installed: {path} is missing (npm install in tests/js)")
        try:
            from playwright.sync_api import sync_playwright
        except ImportError:
            raise R73Unavailable("Playwright for Python is not installed (pip install -e '.[test]')") from None
        self.timeout_ms = timeout_ms
        self.console: list[str] = []
        self._server = http.server.ThreadingHTTPServer(
            ("127.0.0.1", 0), functools.partial(_QuietHandler, directory=str(JS_ROOT)))
        self._thread = threading.Thread(target=self._server.serve_forever, name="js-http", daemon=True)
        self._thread.start()
        self._playwright = None
        self._browser = None
        try:
            self._playwright = sync_playwright().start()
            self._browser = self._playwright.chromium.launch(
                executable_path=self.chromium, args=CHROMIUM_ARGS, headless=True)
            self.page = self._browser.new_page(device_scale_factor=1)
            self.page.set_default_timeout(timeout_ms)
            self.page.on("console", lambda msg: self.console.append(f"{msg.type}: {msg.text}"))
            self.page.on("pageerror", lambda exc: self.console.append(f"pageerror: {exc}"))
            port = self._server.server_address[1]
            self.page.goto(f"http://127.0.0.1:{port}/{self.page_path}")
            self.page.wait_for_function(self.ready)
            self.revision = self.page.evaluate(self.revision_expr)
        except Exception as exc:
            self.close()
            if "Executable doesn't exist" in str(exc) or "Failed to launch" in str(exc):
                raise R73Unavailable(f"Chromium at {self.chromium} did not start: {exc}") from exc
            raise

    def close(self) -> None:
        for step in (lambda: self._browser and self._browser.close(),
                     lambda: self._playwright and self._playwright.stop()):
            try:
                step()
            except Exception:
                pass
        self._browser = self._playwright = None
        if self._server is not None:
            self._server.shutdown()
            self._server.server_close()
            self._server = None

    def __enter__(self):
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class R73Reference(BrowserPage):
    """One headless Chromium with the r73 page loaded; reuse it for many renders."""

    def render(self, model: str | dict, vertex_shader: str, fragment_shader: str,
               width: int, height: int, *, yaw: float = 0.0, passes: bool = False) -> R73Result:
        """Run the three passes on ``model`` (three.js JSON text or dict) and read the canvas back."""
        text = model if isinstance(model, str) else json.dumps(model)
        out = self.page.evaluate(
            "(o) => window.r73app.render(o)",
            {"model": text, "vertexShader": vertex_shader, "fragmentShader": fragment_shader,
             "width": int(width), "height": int(height), "yaw": float(yaw), "passes": bool(passes)})
        if not out.get("ok"):
            raise R73Error(f"three.js r73 failed: {out.get('error')}\n" + "\n".join(out.get("log", [])))
        shader_errors = [line for line in out.get("log", [])
                         if "shader error" in line.lower() or "couldn't compile" in line.lower()]
        if shader_errors or not out["info"].get("programLinked"):
            raise R73Error("three.js r73 could not build the program:\n" + "\n".join(out.get("log", [])))
        return R73Result(
            image=_decode(out["image"], width, height),
            pass1=_decode(out["pass1"], width, height) if passes else None,
            pass2=_decode(out["pass2"], width, height) if passes else None,
            gl=out["gl"], info=out["info"], log=out.get("log", []))
