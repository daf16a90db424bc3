"""`thesis`: the thesis's toon shader (thesis.md section 2), its three steps:

1. depth of the model into a texture (here: the depth attachment of the
   geometry pass, quantised to ``depth_bits`` when read: 8 is the thesis's
   RGBA8 texture);
2. four tones f(t) of the base colour, t = N . L (N through the normal
   matrix, L a parameter): 0.5 / 0.7 / 1.0 / 3.0 at t <= -0.6 / <= 0.1 /
   <= 0.97 / above, clamped;
3. Sobel on the depth image, t > 0.02 is an edge, black over the tones.

Passes 1 and 2 are fused into one geometry pass (the depth buffer is pass 1's
image), so a frame costs one geometry pass and one full-screen pass. Its scene
is the thesis application's: the thesis camera, background #eeeefa, the model
as stored. User shaders in the original three-pass protocol run through
:mod:`toonshade.protocol` instead.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..gl import state as gl_state
from ..gl.program import set_uniform
from .base import THESIS_BACKGROUND, THESIS_COLOR, Color, Pipeline, Scene, Style, Target, bind_base_color
from .fields import Choice, Flag, Numbers, Range, param
from .fields import Color as RGB

DEPTH_BITS = (8, 16, 24)
#: The thesis's own light direction (towards the light), used untransformed by its shader.
THESIS_LIGHT = (6.0, 4.0, -7.0)
#: distance of the thesis camera from the point it looks at, |(0, 1, 2.5)|
THESIS_DISTANCE = float(np.hypot(1.0, 2.5))


class ThesisPipeline(Pipeline):
    def __init__(self, gpu, style):
        super().__init__(gpu, style)
        for original in (False, True):               # compiled up front (and kept by gpu's cache)
            self.geometry(original)
        for remap in (False, True):
            for strided in (False, True):
                self.merge(remap, strided)

    def geometry(self, original: bool):
        return self.gpu.program("mesh.vert.glsl", "thesis_geometry.frag.glsl", {"ORIGINAL_NORMALS": original})

    def merge(self, remap: bool, strided: bool):
        return self.gpu.program("fullscreen.vert.glsl", "thesis_merge.frag.glsl",
                                {"REMAP_DEPTH": remap, "STRIDED": strided})

    def draw(self, scene: Scene, target: Target, style: "Thesis") -> None:
        ctx = self.ctx
        # passes 1 + 2: tones into the target's colour, depth into its depth texture
        target.use()
        self.clear(scene)
        gl_state.solid(ctx)
        prog = self.geometry(style.original_normals)
        scene.set_matrices(prog)
        if style.original_normals:                   # the original used its light vector untransformed
            set_uniform(prog, "lightDirection", tuple(scene.light))
        bind_base_color(prog, scene, 0, self.gpu)
        set_uniform(prog, "uBands", tuple(style.bands))
        set_uniform(prog, "uFactors", tuple(style.factors))
        scene.mesh.draw(prog)
        # pass 3: Sobel on the depth; edge pixels are drawn over the tones (the
        # others are discarded), only where the model can be
        bounds = scene.pixel_bounds(margin=2 * scene.ssaa)
        if bounds is not None and (bounds[2] == 0 or bounds[3] == 0):
            return
        fbo = target.color_fbo
        fbo.use()
        fbo.viewport = (0, 0, *target.size)
        fbo.scissor = bounds
        gl_state.flat(ctx)
        remap = scene.framing == "fit"
        merge = self.merge(remap, scene.ssaa > 1)
        set_uniform(merge, "uStride", int(scene.ssaa))
        target.depth.compare_func = ""
        target.depth.repeat_x = target.depth.repeat_y = False      # clamp to edge, as the original's textures
        target.depth.use(3)
        set_uniform(merge, "uDepth", 3)
        set_uniform(merge, "uDepthLevels", float(2 ** style.depth_bits - 1) if style.depth_bits < 24 else 0.0)
        set_uniform(merge, "uThreshold", float(style.threshold))
        set_uniform(merge, "uEdgeColor", (*style.edge_color, 1.0))
        cam = scene.camera
        if remap:
            distance = float(np.linalg.norm(np.subtract(cam.position, cam.target)))
            set_uniform(merge, "uNearFar", (float(cam.near), float(cam.far)))
            set_uniform(merge, "uDepthScale", THESIS_DISTANCE / distance)
        try:
            self.gpu.fullscreen(merge)
        finally:
            fbo.scissor = None


@dataclass
class Thesis(Style):
    name: ClassVar[str] = "thesis"
    description: ClassVar[str] = "the thesis's toon shader: depth Sobel edges over four tones, its camera and colours"
    default_camera: ClassVar[str] = "thesis"
    default_normals: ClassVar[str] = "file"            # three.js r73: flat normals where the file has none
    pipeline: ClassVar[type[Pipeline]] = ThesisPipeline

    color: Color | None = param(THESIS_COLOR, "", RGB(optional=True))
    background: Color = param(THESIS_BACKGROUND, "", RGB())
    bands: tuple[float, float, float] = param((-0.6, 0.1, 0.97), "upper bounds of t = N.L of the first three tones",
                                              Numbers(3, increasing=True, slider=(-1.0, 1.0)))
    factors: tuple[float, float, float, float] = param((0.5, 0.7, 1.0, 3.0),
                                                       "factor of the base colour in each tone (clamped to 1)",
                                                       Numbers(4, lo=0.0, slider=(0.0, 4.0)))
    threshold: float = param(0.02, "Sobel magnitude of the depth image above which a pixel is an edge",
                             Range(slider=(0.0, 1.0)))
    depth_bits: int = param(8, "precision of the depth image the edges are found in: 8 (the thesis), 16 or 24",
                            Choice(*DEPTH_BITS))
    edge_color: Color = param((0.0, 0.0, 0.0), "colour of the edges", RGB())
    original_normals: bool = param(False, "shade as the thesis's shipped shader did: normals through the "
                                          "whole MVP matrix as points (w = 1), the light vector untransformed "
                                          "(with light=(6, 4, -7) this reproduces the thesis's figures)", Flag())
