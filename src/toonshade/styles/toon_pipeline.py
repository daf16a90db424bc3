"""The pipeline of :class:`toonshade.styles.toon.Toon`: one geometry pass, then the lines.

With ``lines.method = "mesh"`` (the default) the geometry pass draws the
colour alone (no G-buffer) and the lines are the line engine's strokes
(:mod:`toonshade.lines`, :meth:`ToonPipeline._draw_strokes`): the geometry
pass flushed (``glFlush``: binding another framebuffer does not start
llvmpipe, Mesa applies a binding at the next draw), the features found and
the visibility samples placed while llvmpipe rasterises it (that pays
where a core is free: 0.3-1.4 ms less a frame on the monkey at 800x700 with
the machine lightly loaded, ~0.6 ms more with both cores busy elsewhere),
the depth read
back in the model's box only (as stored, uint32: no conversion to float on
the way), then visibility (a compare per sample), chaining and shaping, and
ribbons drawn in place over the colour (coverage kept in its alpha when the
background is opaque: no framebuffer switch). The geometry pass costs what
``diffuse``'s does (docs/benchmarks.md); the rest is the engine's CPU, the
part after the depth (visibility, chaining, shaping, ribbons) overlapping
nothing. What follows describes ``lines.method =
"image"``:

0. The background: cleared, or (paper grain) copied from a full-screen fill
   drawn once per size and paper; the G-buffer and depth are cleared in the
   geometry pass's own framebuffer (per-attachment colour masks), so the
   rasteriser starts one scene for all of it.
1. ``toon_gbuffer.frag.glsl`` draws the mesh once into two render targets:
   the shaded colour (tone from the base colour and light, hatching, paper)
   straight into the style's target, and the line G-buffer (``toon_pack.glsl``,
   RGBA8: 16-bit 1/z, 6+6-bit face normal x, y, 4-bit material id), so one
   cheap texel fetch gives all of a neighbour's line data.
2. ``toon_composite.frag.glsl``, the full-screen pass, draws the lines from
   the G-buffer, blended over; pixels without line are discarded. It is
   scissored to the box of the model's projected convex hull plus the line
   width. For the common 3x3 search (lines 0.9 to 2 target pixels wide) each pixel of
   a 2x2 quad fetches 4 texels and takes the rest from its quad partners
   (``QUAD_FETCH``). Meshes with a single material skip the material-id
   edges and keep 8-bit normals in the G-buffer.

Each feature is a ``#define`` so a preset pays only for what it uses; the
line search's size (``LINE_REACH``) follows the line width, so a 2-pixel line
uses a 3x3 neighbourhood. What costs on a software rasteriser (llvmpipe,
measured against ``diffuse``): uniforms and the code they keep alive, more
than arithmetic. Tone, line and base-colour parameters and the view-space
light are therefore compiled in as constants once a parameter set has been
drawn before (the first frame of a new set uses the uniform programs: the
same image, nothing compiled while a studio slider moves). Each parameter is
declared once, in a table (:data:`TONE`, :data:`LINES` here,
:data:`~toonshade.styles.base.MATERIAL`; :mod:`toonshade.gl.params`) that
generates both builds' GLSL declarations and sets the uniforms; specular and
rim cost a fraction as constants of what they cost as uniforms, and a
constant "no texture" folds the base-colour texture path away. The line pass
costs per pixel it covers (most of it before any edge arithmetic), so it is
drawn over the projected convex hull grown by the line reach. (Binding the
line pass's framebuffer does not start llvmpipe on the geometry pass, Mesa
applies a binding at the next draw; a flush there measured no faster, the
Python before the line pass being short.) G-buffer packing
and the quad parity use float arithmetic (int conversions cost more).
"""
from __future__ import annotations

import copy
import math
import weakref
from pathlib import Path

import moderngl
import numpy as np

from ..camera import project, screen_bounds
from ..gl import state as gl_state
from ..gl.params import ParamTable, ShaderParam
from ..gl.program import set_uniform, set_uniform_if_declared
from ..gl.resources import LRU, on_release
from .base import GPU, MATERIAL, Pipeline, Scene, StyleError, Target, bind_base_color, material_values

TONE_CODES = {"bands": 0, "ramp": 1, "gooch": 2, "flat": 3, "none": 4}   # tone.mode -> TONE_MODE
#: the most tone bands the programs hold (arrays of MAX_BANDS colours, MAX_BANDS - 1 thresholds)
MAX_BANDS = 8
NOISE_SIZE = 256          # keep in step with toon_noise.glsl
NOISE_FEATURE = 16.0
NOISE_UNIT = 2            # the texture unit of uNoise
#: noise textures (one per seed) and ramp images a pipeline keeps
TEXTURE_CACHE_SIZE = 8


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
    from ..errors import not_a_file
    reason = not_a_file(path)
    if reason:
        raise StyleError(f"tone.ramp = {path}: {reason}")
    try:
        with Image.open(path) as im:
            rgb = np.asarray(im.convert("RGB"), dtype=np.float32) / 255.0
    except FileNotFoundError:
        raise StyleError(f"tone.ramp = {path!r}: no such image") from None
    except (UnidentifiedImageError, OSError) as exc:
        raise StyleError(f"tone.ramp = {path!r}: not an image ({exc})") from None
    return np.ascontiguousarray(rgb[0])


def _set_array(prog, name: str, values: list) -> None:
    """Set a uniform array as far as the compiled program keeps it (unused
    trailing elements are optimised away; a one-element array is a scalar)."""
    member = prog.get(name, None)
    if member is None:
        return
    n = member.array_length
    member.value = values[0] if n == 1 else values[:n]


def _band_thresholds(tone) -> list[float]:
    """7 thresholds (unused ones 2.0: never crossed)."""
    th = list(tone.band_thresholds()) if tone.mode == "bands" else []
    return (th + [2.0] * 7)[:7]


def _band_colors(tone) -> list[tuple]:
    """8 band colours (unused ones white)."""
    cols = [tuple(c) for c in tone.band_colors()] if tone.mode == "bands" else []
    return (cols + [(1.0, 1.0, 1.0)] * 8)[:8]


class ToneFrame:
    """What the tone parameters are computed from: the style, the
    supersampling factor and the view-space light."""

    __slots__ = ("style", "ssaa", "light")

    def __init__(self, style, ssaa: int, light):
        self.style, self.ssaa, self.light = style, ssaa, light


class LineFrame:
    """What the line parameters are computed from."""

    __slots__ = ("style", "half", "ssaa", "ids")

    def __init__(self, style, half: float, ssaa: int, ids: bool):
        self.style, self.half, self.ssaa, self.ids = style, half, ssaa, ids


P = ShaderParam
#: the geometry pass's parameters (toon_tone.glsl, toon_gbuffer.frag.glsl)
TONE = ParamTable("toon_tone.params.glsl", [
    P("uThresholds", "float", lambda f: _band_thresholds(f.style.tone), length=MAX_BANDS - 1, doc="increasing N.L"),
    P("uBandColors", "vec3", lambda f: _band_colors(f.style.tone), length=MAX_BANDS, doc="factor x shade colour"),
    P("uFeather", "float", lambda f: f.style.tone.feather * f.ssaa, doc="target pixels"),
    P("uWarm", "vec3", lambda f: f.style.tone.warm, doc="k_warm = warm + beta * base"),
    P("uCool", "vec3", lambda f: f.style.tone.cool, doc="k_cool = cool + alpha * base"),
    P("uGoochAlpha", "float", lambda f: f.style.tone.cool_mix),
    P("uGoochBeta", "float", lambda f: f.style.tone.warm_mix),
    P("uSpecularColor", "vec3", lambda f: f.style.tone.specular_color),
    P("uSpecular", "float", lambda f: f.style.tone.specular, doc="strength 0..1"),
    P("uSpecularCos", "float", lambda f: f.style.tone.specular_size ** (1.0 / f.style.tone.shininess),
      doc="N.H above which (N.H)^shininess > specular_size"),
    P("uRimColor", "vec3", lambda f: f.style.tone.rim_color),
    P("uRim", "float", lambda f: f.style.tone.rim, doc="strength 0..1"),
    P("uRimWidth", "float", lambda f: f.style.tone.rim_width, doc="band width in 1 - N.V"),
    P("uRimLitOnly", "bool", lambda f: f.style.tone.rim_lit_only),
    P("lightDirection", "vec3", lambda f: tuple(f.light), doc="view space, unit"),
])

#: the line pass's parameters (toon_lines.glsl, toon_composite.frag.glsl)
LINES = ParamTable("toon_lines.params.glsl", [
    P("uLineHalf", "float", lambda f: f.half, doc="half width, target pixels"),
    P("uDepthThreshold", "float", lambda f: f.style.lines.depth_threshold,
      doc="relative second difference of 1/depth"),
    P("uInvCreaseCodes", "float", lambda f: crease_codes(f.style.lines.crease_angle, f.ids),
      doc="1 / crease threshold on the squared second difference of normal codes"),
    P("uLineColor", "vec4", lambda f: (*f.style.lines.color, f.style.lines.opacity), doc="rgb, opacity"),
    P("uWobble", "float", lambda f: f.style.lines.wobble * f.ssaa, doc="target pixels of displacement"),
    P("uWobbleScale", "float", lambda f: f.style.lines.wobble_scale, doc="output pixels between wobbles"),
    P("uPressure", "float", lambda f: f.style.lines.pressure, doc="0..1: how much the width varies along a line"),
    P("uPencil", "float", lambda f: f.style.lines.pencil, doc="0..1: grain in the lines"),
])
del P


def _frozen(value):
    """A parameter value as a hashable key (lists and arrays as tuples)."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(_frozen(v) for v in value)
    return value


def crease_codes(crease_angle: float, ids: bool) -> float:
    """1 / the squared chord between unit normals crease_angle apart, in
    G-buffer code units: 6-bit (2 / 63 each) with material ids, else 8-bit unorm."""
    chord = 2.0 * math.sin(math.radians(crease_angle) / 2.0) * (31.5 if ids else 0.5)
    return 1.0 / (chord * chord)


def depth_range(projection: np.ndarray) -> tuple[float, float]:
    """(near, far) of a perspective projection matrix."""
    a, b = float(projection[2, 2]), float(projection[2, 3])
    near, far = b / (a - 1.0), b / (a + 1.0)
    if not (0 < near < far) or not math.isfinite(far):
        raise StyleError("toonshade's styles need a perspective camera with 0 < near < far")
    return near, far


class ToonPipeline(Pipeline):
    #: which build draws: "auto" (the uniform build for a parameter set's
    #: first frame, the constants build once it repeats), "uniforms" or
    #: "constants" (every frame; for tests comparing the two)
    constants = "auto"

    def __init__(self, gpu: GPU, style):
        super().__init__(gpu, style)
        self._gbuffer: tuple | None = None
        self._noise: LRU[int, moderngl.Texture] = LRU(TEXTURE_CACHE_SIZE, lambda t: t.release())
        self._ramps: LRU[tuple, moderngl.Texture] = LRU(TEXTURE_CACHE_SIZE, lambda t: t.release())
        self._boxes: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()   # MeshBuffers -> hull points, (n, 4)
        self._materials: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()   # MeshBuffers -> id count
        self._paper_key: tuple | None = None
        self._constants_seen: set = set()                  # parameter sets drawn before
        self._ndc: tuple | None = None                     # (scene, projected hull corners) of the frame
        self._cover: tuple | None = None                   # (vbo, {program glo: vao}) of the line pass's polygon
        #: the strokes the last frame drew (``lines.method = "mesh"``), or None
        self.last_strokes = None
        self._params_kept: tuple | None = None             # (lines copy, (size, seed), LineParams)
        self._sources_kept: dict = {}                      # parameter values -> generated GLSL declarations

    # -- resources ----------------------------------------------------------
    def gbuffer(self, target: Target):
        """(line G-buffer RGBA8, its own framebuffer with the depth, the two-target
        framebuffer [target colour, geometry] + depth), reused while the target is."""
        if self._gbuffer is not None and self._gbuffer[0] is target:
            return self._gbuffer[1:4]
        self._release_gbuffer()
        ctx = self.ctx
        geom = ctx.texture(target.size, 4)
        geom.filter = (moderngl.NEAREST, moderngl.NEAREST)
        geom.repeat_x = geom.repeat_y = False
        depth = ctx.depth_renderbuffer(target.size)
        geom_fbo = ctx.framebuffer(color_attachments=[geom], depth_attachment=depth)
        mrt = ctx.framebuffer(color_attachments=[target.color, geom], depth_attachment=depth)
        self._gbuffer = (target, geom, geom_fbo, mrt, depth,
                         ctx.framebuffer(color_attachments=[target.color], depth_attachment=depth))
        return self._gbuffer[1:4]

    @property
    def _plain(self) -> moderngl.Framebuffer:
        """The target's colour and the G-buffer's depth (after :meth:`gbuffer`)."""
        return self._gbuffer[5]

    def paper(self, scene: Scene, style) -> moderngl.Framebuffer:
        """A framebuffer holding the background with paper grain at the
        target's size, drawn when the paper's parameters change."""
        key = (tuple(scene.size), scene.ssaa, tuple(scene.background), style.seed, style.paper.grain,
               style.paper.scale)
        tex, _, fbo = self.gpu.scratch("toon:paper", scene.size)
        if self._paper_key != (key, tex.glo):
            fbo.use()
            fbo.viewport = (0, 0, *scene.size)
            fill = self.gpu.program("fullscreen.vert.glsl", "toon_paper_fill.frag.glsl")
            self._set_common(fill, scene, style)
            self.gpu.fullscreen(fill)
            self._paper_key = (key, tex.glo)
        return fbo

    def noise(self, seed: int) -> moderngl.Texture:
        tex = self._noise.get(seed)
        if tex is None:
            tex = self.ctx.texture((NOISE_SIZE, NOISE_SIZE), 4, noise_image(seed).tobytes())
            tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = True
            self._noise.put(seed, tex)
        return tex

    def ramp(self, path: str) -> moderngl.Texture:
        if not path:
            raise StyleError("tone.mode = 'ramp' needs tone.ramp, the path of a gradient image")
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
            self._ramps.put(key, tex)
        return tex

    # -- drawing ------------------------------------------------------------
    @staticmethod
    def defines(style, ssaa: int, output_size: tuple[int, int], materials: int = 2) -> tuple[dict, dict, float]:
        """#defines of the geometry pass and of the line pass (None: no lines),
        and the line half width in target pixels. ``materials``: how many
        material ids the mesh uses (one: no material lines to look for, and
        the G-buffer holds 8-bit normals instead of 6-bit normals and ids)."""
        lines, tone = style.lines, style.tone
        g: dict = {"TONE_MODE": TONE_CODES[tone.mode]}
        if tone.mode == "bands":
            g["TONE_BANDS"] = tone.bands
        g["SPECULAR"] = tone.specular > 0 and tone.mode != "none"
        g["RIM"] = tone.rim > 0 and tone.mode != "none"
        if style.hatching.layers > 0 and style.hatching.opacity > 0:
            g["HATCH_LAYERS"] = style.hatching.layers
            g["HATCH_OBJECT"] = style.hatching.space == "object"
        g["PAPER"] = style.paper.grain > 0
        half = 0.5 * lines.width_px(output_size) * ssaa if lines.enabled else 0.0
        c: dict | None = None
        if half > 0 and lines.method == "image":
            reach = max(1, math.ceil(half + 1.0) - 1)
            limit = math.ceil((half + 1.0) ** 2)             # integer |o|^2 < (half + 1)^2
            pairs = sum(1 for y in range(reach + 1) for x in range(-reach, reach + 1)
                        if not (y == 0 and x <= 0) and x * x + y * y < limit)
            c = {"LINE_REACH": reach, "LINE_LIMIT": limit, "LINE_PAIRS": pairs, "DEPTH_EDGES": lines.silhouettes,
                 "CREASES": lines.creases, "ID_EDGES": lines.materials and materials > 1,
                 "WOBBLE": lines.wobble > 0,
                 "PRESSURE": lines.pressure > 0, "PENCIL": lines.pencil > 0}
            c = {k: v for k, v in c.items() if v is not False}
            if reach == 1 and pairs == 4:
                c["QUAD_FETCH"] = True                     # the 3x3 search shares fetches across 2x2 quads
            if "ID_EDGES" in c:
                c["LINE_IDS"] = g["LINE_IDS"] = True       # the G-buffer's layout, both passes
        return {k: v for k, v in g.items() if v is not False}, c, half

    def draw(self, scene: Scene, target: Target, style) -> None:
        ctx = self.ctx
        ssaa = scene.ssaa
        output_size = (scene.size[0] // ssaa, scene.size[1] // ssaa)
        gdefs, cdefs, half = self.defines(style, ssaa, output_size, self.material_count(scene.mesh))
        # the parameters: set as uniforms, or compiled in as constants (the
        # view-space light too: it changes with the light or the camera, not
        # as the model turns)
        material = material_values(scene)
        tone = TONE.values(ToneFrame(style, ssaa, np.asarray(scene.light_view, np.float32)))
        lines = LINES.values(LineFrame(style, half, ssaa, "LINE_IDS" in cdefs)) if cdefs is not None else None
        gsources = self._sources((MATERIAL, material), (TONE, tone))
        csources = self._sources((LINES, lines)) if lines is not None else None
        # constants pay off once a parameter set repeats (a turntable, a
        # benchmark): a new set first draws with the uniform programs (the same
        # image), so a slider dragged in the studio compiles nothing new per step
        key = (tuple(sorted(gdefs.items())), tuple(sorted(cdefs.items())) if cdefs else None,
               tuple(gsources.values()), tuple(csources.values()) if csources else None)
        if self.constants == "uniforms" or self.constants == "auto" and key not in self._constants_seen:
            if len(self._constants_seen) > 256:              # (one pipeline draws every toon style)
                self._constants_seen.clear()
            self._constants_seen.add(key)
            gsources = csources = None                       # the uniform build
        strokes_on = style.lines.method == "mesh" and half > 0 and scene.source is not None
        self.last_strokes = None
        geom, geom_fbo, mrt = self.gbuffer(target)
        gl_state.flat(ctx)

        # the background: paper (copied), or cleared; the G-buffer and depth
        # cleared in the same framebuffer as the geometry pass draws into
        # (per-attachment colour masks), so the rasteriser starts one scene
        if "PAPER" in gdefs:
            # the same every frame: drawn once, then copied (a copy is a memcpy,
            # a full-screen pass costs a software rasteriser a shader per pixel)
            ctx.copy_framebuffer(target.color_fbo, self.paper(scene, style))
        on, off = (True,) * 4, (False,) * 4
        if cdefs is None:
            # no G-buffer line pass (mesh strokes, or no lines): the geometry
            # pass draws the colour alone (its G-buffer output goes nowhere)
            mrt = self._plain
            mrt.use()
            mrt.viewport = (0, 0, *scene.size)
            try:
                if "PAPER" in gdefs:
                    mrt.color_mask = off
                mrt.clear(*scene.background, depth=1.0)
            finally:
                mrt.color_mask = on
                mrt.use()                                # (re-applies its colour mask)
        else:
            mrt.use()
            mrt.viewport = (0, 0, *scene.size)
            try:
                mrt.color_mask = (off, on)
                mrt.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
                if "PAPER" not in gdefs:
                    mrt.color_mask = (on, off)
                    mrt.clear(*scene.background, depth=1.0)
            finally:
                mrt.color_mask = (on, on)

        # the one geometry pass: shaded colour into the target, lines' G-buffer beside it
        gl_state.solid(ctx, "<")
        prog = self.gpu.program("mesh.vert.glsl", "toon_gbuffer.frag.glsl", gdefs, gsources)
        scene.set_matrices(prog)
        bind_base_color(prog, scene, 0, self.gpu, material)
        self._set_common(prog, scene, style)
        TONE.set(prog, tone)
        self._set_tone(prog, scene, style)
        scene.mesh.draw(prog)
        gl_state.flat(ctx)
        if strokes_on:
            self._draw_strokes(scene, target, style, geom_fbo, output_size)
        if cdefs is None:
            return
        # the line pass's framebuffer (binding it does not start llvmpipe on
        # the geometry pass: Mesa applies a binding at the next draw; a flush
        # here measured no faster, the Python before the line pass is short)
        fbo = target.color_fbo
        fbo.use()

        # the one full-screen pass: lines over it, where the model can be
        reach = cdefs["LINE_REACH"] + style.lines.wobble * ssaa * ("WOBBLE" in cdefs)
        bounds = self.pixel_bounds(scene, margin=int(math.ceil(reach)) + 2)
        if bounds is not None and (bounds[2] == 0 or bounds[3] == 0):
            return
        w, h = scene.size
        r = int(math.ceil(reach)) + 1
        if bounds is None or bounds[0] < r or bounds[1] < r or bounds[0] + bounds[2] > w - r \
                or bounds[1] + bounds[3] > h - r:
            cdefs = {**cdefs, "CLAMP_FETCH": True}            # fetches may leave the image
        # the pass covers the model's projected hull grown by the reach (a
        # polygon: the box's corners hold no line), or else the scissored screen
        polygon = self.cover_polygon(scene, margin=int(math.ceil(reach)) + 2) if bounds is not None else None
        self._ndc = None
        vert = "fullscreen.vert.glsl" if polygon is None else "toon_polygon.vert.glsl"
        comp = self.gpu.program(vert, "toon_composite.frag.glsl", cdefs, csources)
        self._set_common(comp, scene, style)
        geom.use(1)
        set_uniform(comp, "uGeom", 1)
        LINES.set(comp, lines)
        gl_state.over(ctx)
        fbo.scissor = bounds
        try:
            if polygon is None:
                self.gpu.fullscreen(comp)
            else:
                self._draw_polygon(comp, polygon, scene.size)
        finally:
            fbo.scissor = None
            gl_state.reset(ctx)

    def _draw_strokes(self, scene: Scene, target: Target, style, geom_fbo, output_size) -> None:
        """``lines.method = "mesh"``: the line engine's strokes over the shaded
        image. The geometry pass is flushed, so that llvmpipe rasterises it
        while the features are found and sampled; then its depth is read in
        the model's box only, the strokes are made visible, chained and
        shaped, and drawn as ribbons."""
        from .. import lines as engine
        ssaa = scene.ssaa
        lp = style.lines
        engine.flush(self.ctx)                              # llvmpipe rasterises the geometry pass meanwhile
        frame = engine.prepare(scene.source, scene.model, scene.view, scene.projection, output_size,
                               self._line_params(lp, output_size, style.seed))
        box = self.pixel_bounds(scene, margin=4)
        if box is not None and (box[2] == 0 or box[3] == 0):
            self.last_strokes = frame.finish(None)          # nothing on screen: no depth to read
            return
        if box is None:
            box = (0, 0, *geom_fbo.size)
        frame.expect(box[:2], (box[3], box[2]), ssaa, "u4")     # where the test reads it, before it is there
        depth, origin = engine.read_depth(geom_fbo, viewport=box, dtype="u4")   # as stored: no conversion
        strokes = self.last_strokes = frame.finish(depth, scale=ssaa, origin=origin)
        if len(strokes):
            engine.draw_strokes(self.ctx, target.color_fbo, strokes, lp.kind_colors(), opacity=lp.opacity,
                                scale=ssaa, hidden=lp.hidden, opaque=scene.background[3] >= 1.0)

    def _sources(self, *tables) -> dict[str, str]:
        """The constants builds' generated declarations (``ParamTable.sources``)
        of ``(table, values)`` pairs, kept per value set: the same strings as
        last frame (and no GLSL text written) while the parameters stay."""
        key = tuple((id(t), tuple((k, _frozen(v)) for k, v in values.items())) for t, values in tables)
        out = self._sources_kept.get(key)
        if out is None:
            out = {}
            for t, values in tables:
                out.update(t.sources(values))
            if len(self._sources_kept) >= 64:
                self._sources_kept.clear()
            self._sources_kept[key] = out
        return dict(out)

    def _line_params(self, lines, output_size, seed) -> "object":
        """``lines.line_params(output_size, seed)``, kept while the style's
        lines and the size stay the same (compared with a copy, so a style
        changed in place is seen)."""
        key = (tuple(output_size), int(seed))
        kept = self._params_kept
        if kept is None or kept[1] != key or kept[0] != lines:
            kept = self._params_kept = (copy.copy(lines), key, lines.line_params(output_size, seed))
        return kept[2]

    def _draw_polygon(self, prog, polygon: np.ndarray, size) -> None:
        """The line pass over a convex polygon (target pixels), as a fan."""
        set_uniform(prog, "uTargetSize", (float(size[0]), float(size[1])))
        data = np.ascontiguousarray(polygon, dtype=np.float32).tobytes()
        if self._cover is None or self._cover[0].size < len(data):
            if self._cover is not None:
                self._release_cover()
            self._cover = (self.ctx.buffer(reserve=max(len(data), 4096), dynamic=True), {})
        vbo, vaos = self._cover
        vbo.write(data)
        vao = vaos.get(prog.glo)
        if vao is None:
            vao = vaos[prog.glo] = self.ctx.vertex_array(prog, [(vbo, "2f", "aPixel")])
            on_release(prog, self._forget_cover_vao)
        vao.render(moderngl.TRIANGLE_FAN, vertices=len(polygon))

    def _set_common(self, prog, scene: Scene, style) -> None:
        """What the toon programs share (each declares its own subset). The
        noise texture is made and bound for a program that samples it only
        (hatching, paper, wobble, pencil: making it costs ~50 ms, a cel
        still's or a batch worker's first frame pays nothing for it)."""
        depth_range(scene.projection)                        # a perspective camera, or a StyleError
        if prog.get("uNoise", None) is not None:
            self.noise(style.seed).use(NOISE_UNIT)
            set_uniform(prog, "uNoise", NOISE_UNIT)
        for name, value in (("uPixelScale", float(scene.ssaa)),
                            ("uBackground", tuple(scene.background)), ("uPaperColor", tuple(scene.background[:3])),
                            ("uPaperGrain", style.paper.grain), ("uPaperScale", style.paper.scale)):
            set_uniform_if_declared(prog, name, value)

    def _set_tone(self, prog, scene: Scene, style) -> None:
        """The geometry pass's uniforms beside the TONE table: the ramp image, hatching."""
        ssaa = float(scene.ssaa)
        tone, hatch = style.tone, style.hatching
        if tone.mode == "ramp":
            self.ramp(tone.ramp).use(3)
            set_uniform(prog, "uRamp", 3)
        if hatch.layers:
            set_uniform(prog, "uHatchSpacing", hatch.spacing * ssaa)
            set_uniform(prog, "uHatchWidth", hatch.width * ssaa)
            angles = [math.radians(hatch.angle + i * hatch.turn) for i in range(3)]
            _set_array(prog, "uHatchDirs", [(math.cos(a), math.sin(a)) for a in angles])
            _set_array(prog, "uHatchLevels", list(hatch.levels))
            set_uniform(prog, "uHatchJitter", hatch.jitter)
            set_uniform(prog, "uHatchColor", (*hatch.color, hatch.opacity))
            if hatch.space == "object":
                from ..gl.program import write_matrix
                write_matrix(prog, "uObjectFromView", np.linalg.inv(scene.model_view))
                set_uniform(prog, "uHatchUnits", self._units_per_pixel(scene))

    def material_count(self, mesh) -> int:
        """How many distinct material ids a mesh's triangles use (read once)."""
        n = self._materials.get(mesh)
        if n is None:
            buf = mesh.buffers.get("material_id")
            ids = np.frombuffer(buf.read(), np.int32) if buf is not None else np.zeros(0, np.int32)
            n = len(np.unique(ids)) if len(ids) else 1
            self._materials[mesh] = n
        return n

    def pixel_bounds(self, scene: Scene, margin: int) -> tuple[int, int, int, int] | None:
        """``scene.pixel_bounds`` (x, y, w, h; None = everywhere): the model's
        convex hull, turned with the model, projected (a turned bounding box's
        can be several times its area, and the line pass costs per pixel of
        it); its points kept per mesh, its projection kept for
        :meth:`cover_polygon` (:func:`toonshade.camera.screen_bounds`)."""
        corners = self._boxes.get(scene.mesh)
        if corners is None:
            if scene.source is not None:
                pts = scene.source.hull_points()
            else:
                pts = np.frombuffer(scene.mesh.buffers["position"].read(), np.float32).reshape(-1, 3)
            corners = np.asarray(pts, np.float64) if len(pts) else np.zeros((1, 3))
            self._boxes[scene.mesh] = corners
        ndc = project(corners, scene.projection @ scene.view @ scene.model)
        if ndc is None:
            return None
        ndc = ndc[:, :2]
        self._ndc = (scene, ndc)                           # for cover_polygon, the same frame
        return screen_bounds(ndc, scene.size, margin)

    def cover_polygon(self, scene: Scene, margin: int) -> np.ndarray | None:
        """The convex polygon, (n, 2) target pixels counter-clockwise, that holds
        every pixel within ``margin`` (Chebyshev) of the model's projection:
        the 2D hull of the projected convex hull's corners, each moved by
        (+-margin, +-margin). None where it cannot be had (a point behind the
        camera, no scipy): the caller draws the scissored full-screen pass."""
        ndc = self._ndc[1] if self._ndc is not None and self._ndc[0] is scene else None
        if ndc is None:
            corners = self._boxes.get(scene.mesh)
            if corners is None:
                return None
            ndc = project(corners, scene.projection @ scene.view @ scene.model)
            if ndc is None:
                return None
            ndc = ndc[:, :2]
        w, h = scene.size
        px = (ndc + 1.0) * (0.5 * np.array([w, h], np.float64))
        m = float(margin)
        square = np.array([[-m, -m], [m, -m], [m, m], [-m, m]])
        try:
            from scipy.spatial import ConvexHull
            outline = px[ConvexHull(px).vertices]          # then the few corners, grown
            pts = (outline[None, :, :] + square[:, None, :]).reshape(-1, 2)
            hull = ConvexHull(pts)
        except Exception:                                  # degenerate: qhull refuses it
            return None
        return pts[hull.vertices]                          # counter-clockwise in 2D

    @staticmethod
    def _units_per_pixel(scene: Scene) -> float:
        """Model-space units per target pixel at the model's centre."""
        centre_view = scene.model_view @ np.append(scene.mesh.centre, 1.0)
        z = max(-float(centre_view[2]), 1e-6)
        return 2.0 * z / (abs(float(scene.projection[1, 1])) * scene.size[1])

    # -- lifetime -----------------------------------------------------------
    def _forget_cover_vao(self, prog) -> None:
        if self._cover is not None:
            vao = self._cover[1].pop(prog.glo, None)
            if vao is not None:
                vao.release()

    def _release_cover(self) -> None:
        if self._cover is not None:
            vbo, vaos = self._cover
            for vao in vaos.values():
                vao.release()
            vbo.release()
            self._cover = None

    def _release_gbuffer(self) -> None:
        if self._gbuffer is not None:
            _, geom, geom_fbo, mrt, depth, plain = self._gbuffer
            for obj in (plain, mrt, geom_fbo, depth, geom):
                obj.release()
            self._gbuffer = None

    def release(self) -> None:
        self._release_gbuffer()
        self._release_cover()
        self._noise.clear()
        self._ramps.clear()
