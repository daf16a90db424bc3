"""User shaders as a style: :class:`ProtocolStyle` holds a vertex and a
fragment shader in the thesis's protocol, and its pipeline is the protocol
runner, so ``Renderer.render`` draws user shaders down the same path as every
other style (``render(vertex_shader=, fragment_shader=)`` makes one; ``render(style=ProtocolStyle(vertex=vs, fragment=fs))`` is the same).

Its defaults are the thesis application's scene: its camera, its clear colour
#eeeefa, the model's normals as three.js r73 read them, and an opaque canvas
(the thesis's had no alpha channel) unless the image is asked transparent.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import ClassVar

from ..gl.meshbuffers import MeshCache
from ..styles.base import THESIS_BACKGROUND, THESIS_COLOR, Color, Pipeline, Scene, Style, StyleError, Target
from ..styles.fields import Color as RGB
from ..styles.fields import param
from .passes import ProtocolRunner


class ProtocolPipeline(Pipeline):
    """The three passes of the thesis's protocol, with the style's program."""

    def __init__(self, gpu, style):
        super().__init__(gpu, style)
        self.meshes = MeshCache(gpu.ctx)          # the pass-3 plane's buffers
        self.runner = ProtocolRunner(gpu, self.meshes)

    def program(self, style: "ProtocolStyle"):
        """The compiled user program (raises ShaderError naming stage and line)."""
        return self.runner.program(style.vertex, style.fragment)

    def draw(self, scene: Scene, target: Target, style: "ProtocolStyle") -> None:
        self.runner.draw(scene, target, self.program(style))
        if not scene.transparent:                 # the thesis's canvas: no alpha channel
            fbo = target.fbo
            fbo.color_mask = (False, False, False, True)
            try:
                fbo.clear(0.0, 0.0, 0.0, 1.0, viewport=(0, 0, *target.size))
            finally:
                fbo.color_mask = (True, True, True, True)

    def release(self) -> None:
        self.runner.release()
        self.meshes.release()


@dataclass
class ProtocolStyle(Style):
    """``ProtocolStyle(vertex=..., fragment=...)``: GLSL ES 1.00 as three.js r73's
    ``ShaderMaterial`` saw it, drawn in the thesis's three passes."""

    name: ClassVar[str] = "protocol"
    description: ClassVar[str] = "user shaders in the thesis's three-pass protocol (three.js r73 GLSL)"
    default_camera: ClassVar[str] = "thesis"
    default_normals: ClassVar[str] = "file"
    pipeline: ClassVar[type[Pipeline]] = ProtocolPipeline

    vertex: str = ""
    fragment: str = ""
    color: Color | None = param(THESIS_COLOR, "base colour the shaders may read", RGB(optional=True))
    background: Color = param(THESIS_BACKGROUND, "clear colour of all three passes", RGB())

    @classmethod
    def fitted_camera(cls, cam):
        """Under a fitted camera, near and far of the thesis's camera (1,
        10000) for the scene scaled to the thesis camera's distance, so the
        window depth the passes see is the one the thesis camera gives a
        model of its size (what ``thesis``'s REMAP_DEPTH computes; the fitted
        planes' tight range turned their 8-bit depth edges into black
        bands). Near comes no closer than ``cam``'s own (a zoomed-in camera
        cuts nothing)."""
        import numpy as np
        from ..styles.thesis import THESIS_DISTANCE
        distance = float(np.linalg.norm(np.subtract(cam.position, cam.target)))
        scale = distance / THESIS_DISTANCE
        return replace(cam, near=min(1.0 * scale, cam.near), far=max(10000.0 * scale, cam.far))

    def __post_init__(self) -> None:
        super().__post_init__()
        for stage in ("vertex", "fragment"):
            if not isinstance(getattr(self, stage), str) or not getattr(self, stage).strip():
                raise StyleError(f"protocol: the {stage} shader is missing (GLSL text)")

    def pipeline_key(self):
        return ProtocolStyle                      # one runner serves every program (it caches them)


__all__ = ["ProtocolPipeline", "ProtocolStyle"]
