"""The render process: owns the one headless GL context and draws what it is sent.

It runs in a child process so that a shader that never finishes (a draw of an
infinite loop cannot be interrupted inside the GL driver) can be stopped by
killing the process; the parent (``worker.py``) then starts a fresh one.

Messages (dicts over a ``multiprocessing`` pipe):

* ``{"op": "mesh", "key": k, "mesh": Mesh, "clip": Animation | None}``: keep a mesh (and the
  file's clips) under a key (a few are cached) and upload it; answers ``{"kept": k}``;
* ``{"op": "forget", "keys": [k, ...]}``: drop these meshes (their tabs closed);
* ``{"op": "render", ...}``: draw a frame (see :class:`~toonshade.studio.worker.FrameRequest`);
* ``{"op": "turntable", ...}``: a whole turn, encoded; ``{"progress": k, "total": n}`` after each frame;
* ``{"op": "quit"}``.

Each render answers ``{"ok": bool, "image": bytes | None, "error": dict | None, ...}``.
"""
from __future__ import annotations

import io
import time
import traceback
import warnings
from collections import OrderedDict
from typing import Any

MESH_CACHE = 4


def encode(img, fmt: str, quality: int = 85) -> bytes:
    """(H, W, 4) uint8 RGBA -> JPEG (opaque) or PNG bytes."""
    if fmt != "jpeg":
        from ..image import png_bytes
        return png_bytes(img)
    from PIL import Image
    buf = io.BytesIO()
    Image.fromarray(img[..., :3]).save(buf, "JPEG", quality=quality)
    return buf.getvalue()


def shader_error_info(exc: Exception) -> dict[str, Any]:
    return {
        "kind": "shader",
        "stage": getattr(exc, "stage", None),
        "line": getattr(exc, "line", None),
        "column": getattr(exc, "column", None),
        "message": getattr(exc, "message", None) or str(exc),
        "text": str(exc),
    }


class Painter:
    """The render loop's state: one Renderer, cached meshes.

    Every frame is ``Renderer.render(mesh, style=..., camera="fit", yaw=, pitch=,
    zoom=, size=)`` and every turntable ``Renderer.frames``: the calls
    ``toonshade render --camera fit`` and ``toonshade turntable`` make, so the
    studio shows what the command line writes; a frame of a clip (``clip_time``)
    is its pose at that time under the clip's camera, as ``toonshade animate``
    draws it.
    """

    def __init__(self) -> None:
        self.renderer = None
        self.meshes: OrderedDict[str, Any] = OrderedDict()
        self.clips: dict[str, Any] = {}

    def _renderer(self):
        import toonshade
        if self.renderer is None:
            self.renderer = toonshade.Renderer()
        return self.renderer

    def keep_mesh(self, key: str, mesh: Any, clip: Any = None) -> None:
        """Keep ``mesh`` (and its file's clips) under ``key`` and upload it now, with what every
        camera asks of it (its bounds and hull): its first frame is then a frame."""
        self.meshes[key] = mesh
        self.meshes.move_to_end(key)
        if clip is not None:
            self.clips[key] = clip
        while len(self.meshes) > MESH_CACHE:
            self.clips.pop(self.meshes.popitem(last=False)[0], None)
        from ..gl.context import current
        renderer = self._renderer()
        with current(renderer.ctx):
            renderer.meshes.get(mesh)
        mesh.bounding_sphere()
        mesh.hull_points()

    @staticmethod
    def render_kwargs(req: dict, shaders: tuple[str, str] | None) -> dict:
        """The keyword arguments of ``Renderer.render`` for a request (and these shaders)."""
        kwargs = dict(req.get("options") or {})
        kwargs.update(style=req["style"], camera="fit", yaw=req["yaw"], pitch=req["pitch"],
                      zoom=req.get("zoom", 1.0), size=(req["width"], req["height"]))
        if shaders:
            kwargs["vertex_shader"], kwargs["fragment_shader"] = shaders
        return kwargs

    def _subject(self, req: dict, kwargs: dict) -> Any:
        """What a request draws: its mesh, or its clip's pose at ``clip_time`` under the clip's
        camera (the view's yaw and pitch move that camera round the model)."""
        anim = self.clips.get(req["mesh_key"])
        t = req.get("clip_time")
        if anim is None or t is None:
            return self.meshes[req["mesh_key"]]
        self._clip_camera(anim, req, kwargs)
        return anim.mesh_at(float(t), req.get("clip_name"))

    @staticmethod
    def _clip_camera(anim, req: dict, kwargs: dict) -> None:
        """The clip's camera in ``kwargs`` (the view's yaw and pitch moving it round the model)."""
        from ..motion import clip_camera
        from .models import CLIP_FPS
        w, h = kwargs["size"]
        kwargs["camera"] = clip_camera(anim, req.get("clip_name"), CLIP_FPS, w / h, yaw=kwargs.pop("yaw"),
                                       pitch=kwargs.pop("pitch"))

    def _draw(self, req: dict, shaders: tuple[str, str] | None, framing: list[str] | None = None) -> Any:
        """One frame; its FramingWarnings go to ``framing`` (the tab's status), not to stderr per frame."""
        from ..camera import FramingWarning
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", FramingWarning)
            kwargs = self.render_kwargs(req, shaders)
            img = self._renderer().render(self._subject(req, kwargs), **kwargs)
        for w in caught:
            if issubclass(w.category, FramingWarning):
                if framing is not None and str(w.message) not in framing:
                    framing.append(str(w.message))
            else:                              # anything else as it would have been shown
                warnings.showwarning(w.message, w.category, w.filename, w.lineno)
        return img

    def render(self, req: dict) -> dict:
        import toonshade
        if req["mesh_key"] not in self.meshes:
            return {"ok": False, "need_mesh": True, "image": None, "error": None}
        t0 = time.perf_counter()
        error = None
        framing: list[str] = []
        try:
            img = self._draw(req, req.get("shaders"), framing)
            used = "requested"
        except toonshade.ShaderError as exc:
            error = shader_error_info(exc)
            if req.get("fallback") is None:
                return {"ok": False, "image": None, "error": error, "render_ms": 0.0}
            framing.clear()
            img = self._draw(req, req["fallback"], framing)
            used = "fallback"
        t1 = time.perf_counter()
        data = encode(img, req.get("format", "jpeg"), req.get("quality", 85))
        t2 = time.perf_counter()
        return {"ok": error is None, "image": data, "error": error, "used": used, "warnings": framing,
                "width": int(img.shape[1]), "height": int(img.shape[0]),
                "render_ms": (t1 - t0) * 1e3, "encode_ms": (t2 - t1) * 1e3}

    def turntable(self, req: dict, progress=None) -> dict:
        """One full turn from the request's view (``Renderer.frames``, ``turns=1``), written by
        toonshade.export, as bytes."""
        import os
        import tempfile

        import toonshade
        from ..export import write_frames
        if req["mesh_key"] not in self.meshes:
            return {"ok": False, "need_mesh": True, "image": None, "error": None}
        spec = req["export"]
        n, fps = int(spec["frames"]), float(spec["fps"])
        r = self._renderer()
        shaders = req.get("shaders")
        if shaders:
            try:
                r.compile(*shaders)
            except toonshade.ShaderError:
                if req.get("fallback") is None:
                    raise
                shaders = req["fallback"]            # the editors' program does not compile: the last good one
        kwargs = self.render_kwargs(req, shaders)
        anim = self.clips.get(req["mesh_key"]) if spec.get("clip") else None
        if anim is not None:                      # the file's clip, looping, as `toonshade animate --loop`
            self._clip_camera(anim, req, kwargs)                      # the preview's clip camera
            turning = r.frames(anim, clip=req.get("clip_name"), fps=fps, loop=True, **kwargs)
            n = len(anim.times(req.get("clip_name"), fps, loop=True))
        else:
            turning = r.frames(self.meshes[req["mesh_key"]], count=n, turns=1, fps=fps, **kwargs)
        t0 = time.perf_counter()

        def frames():
            for k, img in enumerate(turning):
                if progress is not None:
                    progress(k + 1, n)
                yield img

        fd, tmp = tempfile.mkstemp(suffix=spec["suffix"])
        os.close(fd)
        try:
            write_frames(tmp, frames(), fps=fps)
            with open(tmp, "rb") as fh:
                data = fh.read()
        finally:
            os.unlink(tmp)
        return {"ok": True, "image": data, "error": None,
                "used": "fallback" if shaders is req.get("fallback") and shaders is not None else "requested",
                "width": req["width"], "height": req["height"], "render_ms": (time.perf_counter() - t0) * 1e3}


def main(conn) -> None:
    """Child process entry point: serve requests until told to quit or the pipe closes."""
    painter = Painter()
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        op = msg.get("op")
        if op == "quit":
            return
        try:
            if op == "forget":                # a closed tab's models
                for key in msg.get("keys", ()):
                    painter.meshes.pop(key, None)
                    painter.clips.pop(key, None)
                continue                      # no answer
            if op == "mesh":
                painter.keep_mesh(msg["key"], msg["mesh"], msg.get("clip"))
                reply = {"kept": msg["key"]}
            elif op == "render":
                reply = painter.render(msg)
            elif op == "turntable":
                reply = painter.turntable(msg, lambda k, n: conn.send({"progress": k, "total": n}))
            else:
                reply = {"ok": False, "image": None, "error": {"kind": "internal", "text": f"unknown op {op!r}"}}
        except Exception as exc:           # noqa: BLE001 - the studio shows it; the process keeps serving
            reply = {"ok": False, "image": None,
                     "error": {"kind": "render", "text": f"{type(exc).__name__}: {exc}",
                               "trace": traceback.format_exc(limit=5)}}
        try:
            conn.send(reply)
        except (EOFError, OSError, BrokenPipeError):
            return


if __name__ == "__main__":                 # python -m toonshade.studio.render_child READ_FD WRITE_FD
    import sys
    from multiprocessing.connection import Connection

    class _Pipes:
        def __init__(self, r: int, w: int):
            self.r, self.w = Connection(r, writable=False), Connection(w, readable=False)

        def recv(self):
            return self.r.recv()

        def send(self, obj) -> None:
            self.w.send(obj)

    main(_Pipes(int(sys.argv[1]), int(sys.argv[2])))
