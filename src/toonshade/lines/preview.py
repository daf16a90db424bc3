"""Strokes alone on a plain background: what the engine draws, without any
shading (tests, benchmarks, a quick look). The camera and the model's turn
are the Renderer's ``camera="fit"`` framing, so the lines fall where a toon
render of the same call puts the model."""
from __future__ import annotations

import numpy as np

from ..camera import rotation_x, rotation_y, translation
from . import DepthPass, LineParams, Strokes, draw_strokes, prepare


def fit_matrices(mesh, size, yaw: float = 0.0, pitch: float = 0.0, camera: str = "fit"):
    """(model, view, projection) of ``Renderer.render(mesh, camera=camera,
    yaw=, pitch=)`` (degrees) at ``size`` (w, h): ``"fit"`` frames the model as this
    frame turns it, ``"sphere"`` (a turntable's) its bounding sphere."""
    from ..camera import CAMERAS
    aspect = size[0] / size[1]
    centre, _ = mesh.bounding_sphere()
    model = translation(*centre) @ rotation_x(np.radians(pitch)) @ rotation_y(np.radians(yaw)) @ translation(*(-np.asarray(centre)))
    cam = CAMERAS[camera](mesh, aspect, model)
    return model, cam.view, cam.projection(aspect)


class LinePreview:
    """Draws the strokes of a mesh onto a background into an RGBA image."""

    def __init__(self, ctx=None):
        if ctx is None:
            from ..gl.context import create_context
            ctx = create_context()
        self.ctx = ctx
        self.depth = DepthPass(ctx)
        self._target = None

    def strokes(self, mesh, size, yaw: float = 0.0, pitch: float = 0.0, params: LineParams | None = None,
                ssaa: int = 1, **overrides) -> Strokes:
        model, view, proj = fit_matrices(mesh, size, yaw, pitch)
        frame = prepare(mesh, model, view, proj, size, params, **overrides)
        depth = self.depth.render(mesh, frame.projector.mvp, (size[0] * ssaa, size[1] * ssaa))
        return frame.finish(depth, ssaa)

    def render(self, mesh, size=(512, 512), yaw: float = 0.0, pitch: float = 0.0,
               params: LineParams | None = None, color=(0.0, 0.0, 0.0), background=(1.0, 1.0, 1.0),
               ssaa: int = 1, strokes: Strokes | None = None, **overrides) -> np.ndarray:
        """(h, w, 4) uint8 RGBA, row 0 = top."""
        from ..image import downsample
        if strokes is None:
            strokes = self.strokes(mesh, size, yaw, pitch, params, ssaa, **overrides)
        hidden = (params.hidden if params is not None else overrides.get("hidden", "off"))
        tsize = (size[0] * ssaa, size[1] * ssaa)
        if self._target is None or self._target[0] != tsize:
            if self._target is not None:
                self._target[2].release()
                self._target[1].release()
            tex = self.ctx.texture(tsize, 4)
            self._target = (tsize, tex, self.ctx.framebuffer(color_attachments=[tex]))
        fbo = self._target[2]
        fbo.use()
        fbo.viewport = (0, 0, *tsize)
        fbo.clear(*background, 1.0)
        draw_strokes(self.ctx, fbo, strokes, color, scale=ssaa, hidden=hidden)
        img = np.frombuffer(fbo.read(components=4, alignment=1), np.uint8).reshape(tsize[1], tsize[0], 4)[::-1]
        return downsample(img, ssaa) if ssaa > 1 else np.ascontiguousarray(img)

    def release(self) -> None:
        self.depth.release()
        if self._target is not None:
            self._target[2].release()
            self._target[1].release()
            self._target = None
