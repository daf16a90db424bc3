"""The pipeline of :class:`toonshade.styles.toon.Toon`: one geometry pass, one full-screen pass.

1. ``toon_gbuffer.frag.glsl`` draws the mesh once into two render targets
   (``toon_pack.glsl``): RGBA8 base colour, and RGBA32F octahedral normal +
   1/depth + material id. One texel fetch gives a neighbour's normal, depth
   and id.
2. ``toon_composite.frag.glsl`` reads them and writes the final colour:
   tone, hatching, paper, then lines. Each feature is a ``#define``, so a
   preset pays only for what it uses, and the line search's size
   (``LINE_REACH``) follows the line width. The pass is scissored to the
   model's projected bounds (plus the line width) unless paper grain covers
   the background too.
"""
from __future__ import annotations

import math
from pathlib import Path

import moderngl
import numpy as np

from ..gl.program import set_uniform
from .base import GPU, Pipeline, Scene, StyleError, Target, bind_base_color

TONE_CODES = {"bands": 0, "ramp": 1, "gooch": 2, "flat": 3, "none": 4}
NOISE_SIZE = 256          # keep in step with toon_noise.glsl
NOISE_FEATURE = 16.0


def _normalised(x: np.ndarray, spread: float) -> np.ndarray:
    x = (x - x.mean()) / (x.std() + 1e-12)
    return np.clip(0.5 + x / spread, 0.0, 1.0)


def _blur_periodic(x: np.ndarray, sigma: float) -> np.ndarray:
    f = np.fft.fftfreq(x.shape[0])
    g = np.exp(-2.0 * (np.pi * sigma) ** 2 * (f[:, None] ** 2 + f[None, :] ** 2))
    return np.real(np.fft.ifft2(np.fft.fft2(x) * g))


def noise_image(seed: int) -> np.ndarray:
    """(256, 256, 4) uint8, tiling: rgb smooth noise (features about 16 texels
    apart), alpha fine grain. The same seed gives the same bytes."""
    rng = np.random.default_rng(int(seed))
    out = np.empty((NOISE_SIZE, NOISE_SIZE, 4))
    for c in range(3):
        out[..., c] = _normalised(_blur_periodic(rng.standard_normal((NOISE_SIZE, NOISE_SIZE)), NOISE_FEATURE / 4), 5.0)
    out[..., 3] = _normalised(_blur_periodic(rng.standard_normal((NOISE_SIZE, NOISE_SIZE)), 0.6), 4.0)
    return np.round(out * 255).astype(np.uint8)


def ramp_row(path: str) -> np.ndarray:
    """The top row of a gradient-map image as (W, 3) float32 0..1."""
    from PIL import Image, UnidentifiedImageError
    try:
        with Image.open(path) as im:
            rgb = np.asarray(im.convert("RGB"), dtype=np.float32) / 255.0
    except FileNotFoundError:
        raise StyleError(f"tone.ramp = {path!r}: no such image") from None
    except (UnidentifiedImageError, OSError) as exc:
        raise StyleError(f"tone.ramp = {path!r}: not an image ({exc})") from None
    return np.ascontiguousarray(rgb[0])


class ToonPipeline(Pipeline):
    def __init__(self, gpu: GPU, style):
        super().__init__(gpu, style)
        self.geometry = gpu.program("mesh.vert.glsl", "toon_gbuffer.frag.glsl")
        self._gbuffer: tuple | None = None
        self._noise: dict[int, moderngl.Texture] = {}
        self._ramps: dict[tuple, moderngl.Texture] = {}

    # -- resources ----------------------------------------------------------
    def gbuffer(self, size: tuple[int, int]):
        """(colour RGBA8, geometry RGBA32F, depth, framebuffer) of ``size``, reused."""
        if self._gbuffer is not None and self._gbuffer[0] == size:
            return self._gbuffer[1:]
        self._release_gbuffer()
        ctx = self.ctx
        color = ctx.texture(size, 4)
        geom = ctx.texture(size, 4, dtype="f4")
        for tex in (color, geom):
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            tex.repeat_x = tex.repeat_y = False
        depth = ctx.depth_renderbuffer(size)
        fbo = ctx.framebuffer(color_attachments=[color, geom], depth_attachment=depth)
        self._gbuffer = (size, color, geom, depth, fbo)
        return self._gbuffer[1:]

    def noise(self, seed: int) -> moderngl.Texture:
        tex = self._noise.get(seed)
        if tex is None:
            tex = self.ctx.texture((NOISE_SIZE, NOISE_SIZE), 4, noise_image(seed).tobytes())
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = True
            self._noise[seed] = tex
        return tex

    def ramp(self, path: str) -> moderngl.Texture:
        p = Path(path)
        try:
            key = (str(p.resolve()), p.stat().st_mtime_ns)
        except OSError:
            raise StyleError(f"tone.ramp = {path!r}: no such image") from None
        tex = self._ramps.get(key)
        if tex is None:
            row = ramp_row(path)
            tex = self.ctx.texture((len(row), 1), 3, row.tobytes(), dtype="f4")
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._ramps[key] = tex
        return tex

    # -- drawing ------------------------------------------------------------
    @staticmethod
    def defines(style, ssaa: int, output_size: tuple[int, int]) -> tuple[dict, float]:
        """The composite's #defines for a style, and the line half width (target pixels)."""
        d: dict = {"TONE_MODE": TONE_CODES[style.tone.mode]}
        lines, tone = style.lines, style.tone
        half = 0.5 * lines.width_px(output_size) * ssaa if lines.enabled else 0.0
        if half > 0:
            d["LINES"] = True
            d["LINE_REACH"] = max(1, math.ceil(half + 1.0) - 1)
            d["DEPTH_EDGES"] = lines.silhouettes
            d["CREASES"] = lines.creases
            d["ID_EDGES"] = lines.materials
            d["WOBBLE"] = lines.wobble > 0
            d["PRESSURE"] = lines.pressure > 0
            d["PENCIL"] = lines.pencil > 0
        d["SPECULAR"] = tone.specular > 0 and tone.mode != "none"
        d["RIM"] = tone.rim > 0 and tone.mode != "none"
        if style.hatching.layers > 0 and style.hatching.opacity > 0:
            d["HATCH_LAYERS"] = style.hatching.layers
            d["HATCH_OBJECT"] = style.hatching.space == "object"
        d["PAPER"] = style.paper.grain > 0
        return {k: v for k, v in d.items() if v is not False}, half

    def draw(self, scene: Scene, target: Target, style) -> None:
        ctx = self.ctx
        ssaa = scene.ssaa
        output_size = (scene.size[0] // ssaa, scene.size[1] // ssaa)
        defines, half = self.defines(style, ssaa, output_size)

        # 1. the G-buffer
        color, geom, _, fbo = self.gbuffer(tuple(scene.size))
        fbo.use()
        fbo.viewport = (0, 0, *scene.size)
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        ctx.enable(ctx.DEPTH_TEST | ctx.CULL_FACE)
        ctx.depth_func = "<"
        ctx.front_face = "ccw"
        ctx.cull_face = "back"
        prog = self.geometry
        scene.set_matrices(prog)
        bind_base_color(prog, scene, 0, self.gpu)
        scene.mesh.draw(prog)

        # 2. the composite, into the target
        target.use()
        ctx.disable(ctx.DEPTH_TEST | ctx.CULL_FACE)
        reach = defines.get("LINE_REACH", 0) + style.lines.wobble * ssaa * ("WOBBLE" in defines)
        bounds = None if "PAPER" in defines else scene.pixel_bounds(margin=int(math.ceil(reach)) + 2)
        if bounds is not None:
            self.clear(scene)
            if bounds[2] == 0 or bounds[3] == 0:
                return
        comp = self.gpu.program("fullscreen.vert.glsl", "toon_composite.frag.glsl", defines)
        self._set_uniforms(comp, scene, style, half, color, geom)
        target.fbo.scissor = bounds
        try:
            self.gpu.fullscreen(comp)
        finally:
            target.fbo.scissor = None

    def _set_uniforms(self, comp, scene: Scene, style, half: float, color, geom) -> None:
        ssaa = float(scene.ssaa)
        lines, tone, hatch, paper = style.lines, style.tone, style.hatching, style.paper
        scene.set_matrices(comp)
        color.use(0)
        geom.use(1)
        self.noise(style.seed).use(2)
        set_uniform(comp, "uColor", 0)
        set_uniform(comp, "uGeom", 1)
        set_uniform(comp, "uNoise", 2)
        set_uniform(comp, "uPixelScale", ssaa)
        set_uniform(comp, "uBackground", tuple(scene.background))
        # lines
        set_uniform(comp, "uLineHalf", half)
        set_uniform(comp, "uDepthThreshold", lines.depth_threshold)
        set_uniform(comp, "uCreaseCos", math.cos(math.radians(lines.crease_angle)))
        set_uniform(comp, "uLineColor", (*lines.color, lines.opacity))
        set_uniform(comp, "uWobble", lines.wobble * ssaa)
        set_uniform(comp, "uWobbleScale", lines.wobble_scale)
        set_uniform(comp, "uPressure", lines.pressure)
        set_uniform(comp, "uPencil", lines.pencil)
        # tone
        if tone.mode == "bands":
            th = list(tone.band_thresholds()) + [2.0] * (7 - (tone.bands - 1))
            cols = tone.band_colors() + [(1.0, 1.0, 1.0)] * (8 - tone.bands)
            set_uniform(comp, "uBands", tone.bands)
            set_uniform(comp, "uThresholds", th)
            set_uniform(comp, "uBandColors", [tuple(c) for c in cols])
        if tone.mode == "ramp":
            self.ramp(tone.ramp).use(3)
            set_uniform(comp, "uRamp", 3)
        set_uniform(comp, "uFeather", tone.feather * ssaa)
        set_uniform(comp, "uWarm", tone.warm)
        set_uniform(comp, "uCool", tone.cool)
        set_uniform(comp, "uGoochAlpha", tone.cool_mix)
        set_uniform(comp, "uGoochBeta", tone.warm_mix)
        set_uniform(comp, "uSpecular", tone.specular)
        set_uniform(comp, "uSpecularSize", tone.specular_size)
        set_uniform(comp, "uShininess", tone.shininess)
        set_uniform(comp, "uSpecularColor", tone.specular_color)
        set_uniform(comp, "uRim", tone.rim)
        set_uniform(comp, "uRimWidth", tone.rim_width)
        set_uniform(comp, "uRimColor", tone.rim_color)
        set_uniform(comp, "uRimLitOnly", tone.rim_lit_only)
        # hatching and paper
        if hatch.layers:
            set_uniform(comp, "uHatchSpacing", hatch.spacing * ssaa)
            set_uniform(comp, "uHatchWidth", hatch.width * ssaa)
            set_uniform(comp, "uHatchAngle", math.radians(hatch.angle))
            set_uniform(comp, "uHatchTurn", math.radians(hatch.turn))
            set_uniform(comp, "uHatchLevels", list(hatch.levels))
            set_uniform(comp, "uHatchJitter", hatch.jitter)
            set_uniform(comp, "uHatchColor", (*hatch.color, hatch.opacity))
            origin, zoom = self._projected_centre(scene)
            set_uniform(comp, "uHatchOrigin", origin)
            set_uniform(comp, "uHatchZoom", zoom)
        set_uniform(comp, "uPaperGrain", paper.grain)
        set_uniform(comp, "uPaperScale", paper.scale)

    @staticmethod
    def _projected_centre(scene: Scene) -> tuple[tuple[float, float], float]:
        """The model centre in target pixels and its projected radius / 200 pixels."""
        mvp = scene.projection @ scene.view @ scene.model
        clip = mvp @ np.append(scene.mesh.centre, 1.0)
        w = max(float(clip[3]), 1e-6)
        x = (clip[0] / w * 0.5 + 0.5) * scene.size[0]
        y = (clip[1] / w * 0.5 + 0.5) * scene.size[1]
        radius_px = scene.mesh.radius * abs(scene.projection[1, 1]) / w * 0.5 * scene.size[1]
        return (float(x), float(y)), max(radius_px / 200.0, 1e-3)

    # -- lifetime -----------------------------------------------------------
    def _release_gbuffer(self) -> None:
        if self._gbuffer is not None:
            for obj in reversed(self._gbuffer[1:]):
                obj.release()
            self._gbuffer = None

    def release(self) -> None:
        self._release_gbuffer()
        for tex in [*self._noise.values(), *self._ramps.values()]:
            tex.release()
        self._noise.clear()
        self._ramps.clear()
