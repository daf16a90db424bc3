"""`diffuse`: plain one-pass Lambert shading C = (N . L) B, the thesis's
"simpler shader" and the cost baseline of every other style."""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..gl import state as gl_state
from ..gl.program import set_uniform
from .base import Pipeline, Scene, Style, Target, bind_base_color
from .fields import Range, param


class DiffusePipeline(Pipeline):
    def __init__(self, gpu, style):
        super().__init__(gpu, style)
        self.program()                               # compiled up front (and kept by gpu's cache)

    def program(self):
        return self.gpu.program("mesh.vert.glsl", "diffuse.frag.glsl")

    def draw(self, scene: Scene, target: Target, style: "Diffuse") -> None:
        self.clear(scene)
        gl_state.solid(self.ctx)
        prog = self.program()
        scene.set_matrices(prog)
        bind_base_color(prog, scene, 0, self.gpu)
        set_uniform(prog, "uAmbient", float(style.ambient))
        scene.mesh.draw(prog)


@dataclass
class Diffuse(Style):
    name: ClassVar[str] = "diffuse"
    description: ClassVar[str] = "plain one-pass Lambert shading C = (N.L)B (the thesis's simpler shader)"
    pipeline: ClassVar[type[Pipeline]] = DiffusePipeline

    ambient: float = param(0.0, "added to N.L before it multiplies the base colour (0 = the thesis's formula)",
                           Range(slider=(0.0, 1.0)))
