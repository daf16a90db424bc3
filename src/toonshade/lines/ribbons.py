"""Strokes drawn as anti-aliased ribbons in GL.

Each segment of each stroke is a quad (two triangles) around its capsule
(``glsl/ribbon.vert.glsl``): the segment with the radii of its two ends and
round caps, so consecutive segments join round. The fragment shader
computes coverage from the distance to the centre line (1 in the core, so
the core is exactly the line colour; falling to 0 over one pixel at the
rim: anti-aliasing without MSAA; dashes cut along the arc length).

Two passes, so that the union of the capsules is drawn once per pixel
(overlapping rims at the joins would otherwise darken, and a translucent
line would show its joints): pass 1 writes coverage x alpha into a
one-channel texture with MAX blending; pass 2 draws the same quads again
and blends the stroke colour at that coverage over the image, a depth
buffer of its own letting only the first fragment of each pixel through.
Over an opaque image (``opaque=True``: alpha 1 wherever the strokes go, as
the toon styles' images with an opaque background) both passes draw into
the image itself: pass 1 MIN-blends 1 - coverage into its alpha alone, pass
2 blends the colour at 1 - dst alpha and puts the alpha back to 1, so the
later fragments of a pixel change nothing. The same pixels without the
coverage texture, the depth clear and the framebuffer switches (each of
which makes llvmpipe finish the scene so far): 2.5 ms less on the monkey at
800x700.

Segments are indexed quads (4 vertices, 6 indices each). On llvmpipe their
cost is per block of pixels each quad covers, so a quad reaches beyond its
ends (room for the round cap) only at a stroke's free ends: at a joint it
reaches just past the shared point, into the wedge outside the bend, the
rest of the cap being nearer the next segment (:func:`_cap_room`: the same
pixels from about half the area for a curve's short segments), and its
margin is the anti-aliased rim, half a pixel. A point of a nearly straight
run that the ribbon's edge would move less than :data:`TOLERANCE` pixels
without is left out (every other one at most: :func:`thin`). Frames without
dashes draw pass 1 with a build that has no dash code (``SOLID``: llvmpipe
runs both sides of a branch).
"""
from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np

from ..gl.program import ShaderLibrary, set_uniform
from .strokes import Strokes
from .topology import KINDS

GLSL = Path(__file__).resolve().parent / "glsl"
HIDDEN_MODES = ("off", "dashed", "faint")
#: record per segment: ends (4), radii and arc (4), colour (4), dash (2), cap room (2)
RECORD = 16


#: how far (target pixels) a ribbon's edge may move where a point of a nearly
#: straight run is left out (:func:`thin`)
TOLERANCE = 0.1


def thin(points: np.ndarray, width: np.ndarray, offsets: np.ndarray, tol: float = TOLERANCE) -> np.ndarray:
    """(N,) bool: the points of the polylines (rows ``offsets[i]:offsets[i+1]``)
    drawn as ribbons. Every other interior point (the odd ones of each line)
    is left out where it lies within ``tol`` of the chord between its two
    neighbours, both kept, counting the half-width's departure from the
    chord's too (the ribbon's edge moves by both): at most half the
    segments, each edge within ``tol`` of the polyline's own."""
    n = len(points)
    keep = np.ones(n, bool)
    if n < 3:
        return keep
    first = np.zeros(n, np.int64)
    first[offsets[1:-1]] = np.diff(offsets[:-1])               # a line's start, for the local index
    local = np.arange(n) - np.cumsum(first)
    end = np.zeros(n, bool)
    end[offsets[1:] - 1] = True
    i = np.flatnonzero((local & 1).astype(bool) & ~end)        # odd interior points (their neighbours are even or ends)
    if len(i) == 0:
        return keep
    p, a, b = points.take(i, axis=0), points.take(i - 1, axis=0), points.take(i + 1, axis=0)
    ab, ap = b - a, p - a
    l2 = ab[:, 0] * ab[:, 0] + ab[:, 1] * ab[:, 1]
    t = np.clip((ap[:, 0] * ab[:, 0] + ap[:, 1] * ab[:, 1]) / np.where(l2 > 0, l2, 1.0), 0.0, 1.0)
    ex, ey = ap[:, 0] - t * ab[:, 0], ap[:, 1] - t * ab[:, 1]
    h = 0.5 * width
    hi, ha, hb = h.take(i), h.take(i - 1), h.take(i + 1)
    err = np.sqrt(ex * ex + ey * ey) + np.abs(hi - (ha + t * (hb - ha)))
    keep[i[err <= tol]] = False
    return keep


def segment_records(strokes: Strokes, colors, opacity: float, scale: float, target_height: int,
                    hidden: str = "off", dash: tuple[float, float] = (6.0, 4.0),
                    faint: float = 0.3, tol: float = TOLERANCE) -> np.ndarray:
    """(K, 16) float32 records of the segments drawn for ``strokes``
    (visible strokes first), in target pixels (output pixels x ``scale``, y
    up): consecutive points of each stroke, less those within ``tol``
    target pixels of the ribbon without them (:func:`thin`; 0: every
    point). ``colors``: one (r, g, b) for all, or a dict kind name -> (r, g, b)."""
    if len(strokes) == 0 or len(strokes.points) < 2:
        return np.zeros((0, RECORD), np.float32)
    off = strokes.offsets
    vis_stroke = strokes.stroke_visible
    if hidden == "off":
        keep_stroke = vis_stroke
    else:
        keep_stroke = np.ones(len(strokes), bool)
    pts = strokes.points * scale
    width = strokes.width * scale
    line = np.repeat(np.arange(len(strokes)), np.diff(off))
    kept = thin(pts, width, off, tol) if tol > 0 else np.ones(len(pts), bool)
    kept &= keep_stroke.take(line)
    kidx = np.flatnonzero(kept)
    kline = line.take(kidx)
    same = kline[1:] == kline[:-1]                            # no segment between strokes
    a, b = kidx[:-1][same], kidx[1:][same]
    if len(a) == 0:
        return np.zeros((0, RECORD), np.float32)
    seg_line = kline[:-1][same]
    seg_vis = vis_stroke.take(seg_line)
    if not seg_vis.all():
        # visible strokes first: pass 2 gives a pixel the colour of the first stroke drawn there
        order = np.argsort(~seg_vis, kind="stable")
        a, b, seg_line, seg_vis = a.take(order), b.take(order), seg_line.take(order), seg_vis.take(order)
    x = pts[:, 0]
    y = target_height - pts[:, 1]
    rec = np.empty((len(a), RECORD), np.float32)
    rec[:, 0], rec[:, 1] = x.take(a), y.take(a)
    rec[:, 2], rec[:, 3] = x.take(b), y.take(b)
    rec[:, 4] = 0.5 * width.take(a)
    rec[:, 5] = 0.5 * width.take(b)
    rec[:, 6] = strokes.arc.take(a) * scale
    rec[:, 7] = strokes.arc.take(b) * scale
    table = np.empty((len(KINDS), 3), np.float32)
    for k, name in enumerate(KINDS):
        c = colors.get(name, colors.get("default", (0.0, 0.0, 0.0))) if isinstance(colors, dict) else colors
        table[k] = c
    kind = strokes.kind.take(seg_line).astype(np.int64)
    rec[:, 8:11] = table.take(kind, axis=0)
    hid = ~seg_vis
    rec[:, 11] = np.where(hid & (hidden == "faint"), opacity * faint, opacity)
    dashed = hid & (hidden == "dashed")
    rec[:, 12] = np.where(dashed, dash[0] * scale, 0.0)
    rec[:, 13] = np.where(dashed, dash[1] * scale, 0.0)
    rec[:, 14:16] = _cap_room(rec, a, b, dashed)
    return rec


def _cap_room(rec: np.ndarray, a: np.ndarray, b: np.ndarray, dashed: np.ndarray) -> np.ndarray:
    """(K, 2): how far each quad reaches beyond its start and its end, as a
    fraction of its margin (ribbon.vert.glsl). 1 at a stroke's free end (the
    round cap). Where a segment meets the next of its stroke at a point P,
    the pixels past P are nearer the next segment, and no fainter there
    unless its radius shrinks from P; only the wedge outside the bend, where
    P is nearest both, needs either quad to reach past P, by sin(turn / 2)
    of the margin each. Dashed segments keep their caps (a gap may start at P)."""
    k = len(rec)
    room = np.ones((k, 2), np.float32)
    if k < 2:
        return room
    join = (b[:-1] == a[1:]) & ~dashed[:-1] & ~dashed[1:]         # record j ends where j + 1 starts
    j = np.flatnonzero(join)
    if len(j) == 0:
        return room
    r0, r1 = rec.take(j, axis=0), rec.take(j + 1, axis=0)
    d0 = r0[:, 2:4] - r0[:, 0:2]
    d1 = r1[:, 2:4] - r1[:, 0:2]
    l0 = np.sqrt(d0[:, 0] * d0[:, 0] + d0[:, 1] * d0[:, 1])
    l1 = np.sqrt(d1[:, 0] * d1[:, 0] + d1[:, 1] * d1[:, 1])
    cos = (d0[:, 0] * d1[:, 0] + d0[:, 1] * d1[:, 1]) / np.maximum(l0 * l1, 1e-12)
    # sin(turn / 2), and a little more (pixel centres on the quad's edge)
    half_turn = np.minimum(np.sqrt(np.clip(0.5 * (1.0 - cos), 0.0, 1.0)) + 0.05, 1.0)
    ok = (l0 > 1e-6) & (l1 > 1e-6)
    # past the end of j: the next segment's radius must not shrink from P
    end = ok & (r1[:, 5] >= r1[:, 4])
    room[j[end], 1] = half_turn[end]
    # before the start of j + 1: the previous segment's radius must not shrink towards P
    start = ok & (r0[:, 4] >= r0[:, 5])
    room[j[start] + 1, 0] = half_turn[start]
    return room


class RibbonRenderer:
    """Draws strokes into framebuffers of one context (resources kept between frames)."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.library = ShaderLibrary([GLSL])
        self.cover_prog = self.library.program(ctx, "ribbon.vert.glsl", "ribbon_coverage.frag.glsl")
        self.resolve_prog = self.library.program(ctx, "ribbon.vert.glsl", "ribbon_resolve.frag.glsl")
        self.cover_alpha_prog = self.library.program(ctx, "ribbon.vert.glsl", "ribbon_coverage_alpha.frag.glsl")
        self.resolve_alpha_prog = self.library.program(ctx, "ribbon.vert.glsl", "ribbon_resolve_alpha.frag.glsl")
        # pass 1 without the dash code, for frames without dashes
        solid = {"SOLID": 1}
        self.cover_solid_prog = self.library.program(ctx, "ribbon.vert.glsl", "ribbon_coverage.frag.glsl", solid)
        self.cover_alpha_solid_prog = self.library.program(ctx, "ribbon.vert.glsl", "ribbon_coverage_alpha.frag.glsl",
                                                           solid)
        self._vbo: moderngl.Buffer | None = None
        self._ibo: moderngl.Buffer | None = None
        self._segments = 0                                   # segments the buffers hold
        self._vaos: dict[int, moderngl.VertexArray] = {}
        self._cov: tuple | None = None                       # (size, texture, fbo)
        self._out: dict[int, tuple] = {}                     # colour attachment glo -> (depth rb, fbo)

    def _buffers(self, data: np.ndarray, segments: int):
        """Write the vertex records (``data``, contiguous) and keep an index
        buffer for as many segments."""
        nbytes = data.nbytes
        if self._vbo is None or self._vbo.size < nbytes or self._segments < segments:
            self._release_vbo()
            self._vbo = self.ctx.buffer(reserve=max(nbytes, 1 << 16), dynamic=True)
            # room for as many segments as the vertex buffer holds: corners 0 1 2, 2 1 3 of each
            self._segments = self._vbo.size // (4 * 4 * RECORD)
            quad = np.array([0, 1, 2, 2, 1, 3], np.uint32)
            idx = (np.arange(self._segments, dtype=np.uint32)[:, None] * 4 + quad).reshape(-1)
            self._ibo = self.ctx.buffer(idx.tobytes())
        self._vbo.write(data)
        return self._vbo

    def _vao(self, prog):
        vao = self._vaos.get(prog.glo)
        if vao is None:
            # attributes a program does not use (optimised away) become padding
            parts, names = [], []
            for name, fmt, size in (("aEnds", "4f", 16), ("aShape", "4f", 16), ("aColor", "4f", 16),
                                    ("aDash", "2f", 8), ("aExt", "2f", 8)):
                if isinstance(prog.get(name, None), moderngl.Attribute):
                    parts.append(fmt)
                    names.append(name)
                else:
                    parts.append(f"{size}x")
            vao = self._vaos[prog.glo] = self.ctx.vertex_array(
                prog, [(self._vbo, " ".join(parts) + "/v", *names)], self._ibo, index_element_size=4)
        return vao

    def _coverage(self, size):
        if self._cov is None or self._cov[0] != size:
            if self._cov is not None:
                self._cov[2].release()
                self._cov[1].release()
            tex = self.ctx.texture(size, 1)
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._cov = (size, tex, self.ctx.framebuffer(color_attachments=[tex]))
        return self._cov[1], self._cov[2]

    def _output(self, fbo: moderngl.Framebuffer):
        color = fbo.color_attachments[0]
        entry = self._out.get(color.glo)
        if entry is None or entry[2] != tuple(fbo.size):
            if entry is not None:
                entry[1].release()
                entry[0].release()
            if len(self._out) > 4:
                self._release_outputs()
            depth = self.ctx.depth_renderbuffer(fbo.size)
            out = self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
            entry = self._out[color.glo] = (depth, out, tuple(fbo.size))
        return entry[1]

    def draw(self, fbo: moderngl.Framebuffer, strokes: Strokes, colors=(0.0, 0.0, 0.0), opacity: float = 1.0,
             scale: float = 1.0, hidden: str = "off", dash: tuple[float, float] = (6.0, 4.0),
             faint: float = 0.3, opaque: bool = False) -> int:
        """Blend ``strokes`` over ``fbo``'s first colour attachment. ``scale``:
        target pixels per output pixel (the supersampling factor). ``opaque``:
        the caller promises that the attachment is RGBA with alpha 1 wherever
        the strokes go (an opaque background): both passes then draw into
        ``fbo`` itself, pass 1 keeping the coverage in its alpha (no coverage
        texture, no depth buffer to clear, no framebuffer switch, which on
        llvmpipe each flush the scene). Returns the number of segments drawn."""
        if hidden not in HIDDEN_MODES:
            raise ValueError(f"hidden = {hidden!r}: must be one of {', '.join(HIDDEN_MODES)}")
        size = tuple(fbo.size)
        rec = segment_records(strokes, colors, opacity, scale, size[1], hidden, dash, faint)
        if len(rec) == 0:
            return 0
        ctx = self.ctx
        # four vertices and six indices (two triangles) per segment, not
        # instances: llvmpipe sets up each instance of an instanced draw on its
        # own; indexed, each corner is shaded once, not once per triangle
        self._buffers(np.repeat(rec, 4, axis=0), len(rec))
        # the box the ribbons cover (target pixels), for clearing and scissoring
        r = np.maximum(rec[:, 4], rec[:, 5]) + 2.0
        x0 = int(max(0, np.floor(min((rec[:, 0] - r).min(), (rec[:, 2] - r).min()))))
        y0 = int(max(0, np.floor(min((rec[:, 1] - r).min(), (rec[:, 3] - r).min()))))
        x1 = int(min(size[0], np.ceil(max((rec[:, 0] + r).max(), (rec[:, 2] + r).max()))))
        y1 = int(min(size[1], np.ceil(max((rec[:, 1] + r).max(), (rec[:, 3] + r).max()))))
        if x1 <= x0 or y1 <= y0:
            return 0
        box = (x0, y0, x1 - x0, y1 - y0)
        solid = not (rec[:, 12] > 0).any()
        if opaque:
            cover, resolve = (self.cover_alpha_solid_prog if solid else self.cover_alpha_prog), self.resolve_alpha_prog
        else:
            cover, resolve = (self.cover_solid_prog if solid else self.cover_prog), self.resolve_prog
        for prog in (cover, resolve):                      # the two programs drawn
            set_uniform(prog, "uTargetSize", (float(size[0]), float(size[1])))
        if opaque:
            self._draw_in_place(fbo, len(rec), box, cover)
            return len(rec)
        tex, cov_fbo = self._coverage(size)
        out = self._output(fbo)
        try:
            ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
            cov_fbo.use()
            cov_fbo.viewport = (0, 0, *size)
            cov_fbo.clear(0.0, 0.0, 0.0, 0.0, viewport=box)
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.ONE, moderngl.ONE
            ctx.blend_equation = moderngl.MAX
            self._vao(cover).render(moderngl.TRIANGLES, vertices=6 * len(rec))
            ctx.blend_equation = moderngl.FUNC_ADD
            ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE,
                              moderngl.ONE_MINUS_SRC_ALPHA)
            out.use()
            out.viewport = (0, 0, *size)
            _clear_depth(out, box)
            out.use()                                    # (re-applies its colour mask)
            ctx.enable(moderngl.DEPTH_TEST)
            ctx.depth_func = "<"
            tex.use(0)
            set_uniform(self.resolve_prog, "uCoverage", 0)
            self._vao(self.resolve_prog).render(moderngl.TRIANGLES, vertices=6 * len(rec))
        finally:
            ctx.disable(moderngl.BLEND | moderngl.DEPTH_TEST)
            ctx.blend_equation = moderngl.FUNC_ADD
            ctx.blend_func = moderngl.DEFAULT_BLENDING
            fbo.use()
        return len(rec)

    def _draw_in_place(self, fbo: moderngl.Framebuffer, count: int, box, cover) -> None:
        """Both passes into ``fbo`` (alpha 1 under the strokes): pass 1 MIN-blends
        1 - coverage into the alpha alone; pass 2 blends the colour at 1 - dst
        alpha and sets the alpha back to 1, so later fragments of a pixel leave
        it as it is (the first stroke drawn there gives its colour)."""
        ctx = self.ctx
        mask = fbo.color_mask
        try:
            ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
            fbo.color_mask = (False, False, False, True)
            fbo.use()                                    # (applies its colour mask)
            fbo.viewport = (0, 0, *fbo.size)
            fbo.scissor = box
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.ONE, moderngl.ONE
            ctx.blend_equation = moderngl.MIN
            self._vao(cover).render(moderngl.TRIANGLES, vertices=6 * count)
            ctx.blend_equation = moderngl.FUNC_ADD
            ctx.blend_func = (moderngl.ONE_MINUS_DST_ALPHA, moderngl.DST_ALPHA, moderngl.ONE, moderngl.ZERO)
            fbo.color_mask = mask
            fbo.use()
            self._vao(self.resolve_alpha_prog).render(moderngl.TRIANGLES, vertices=6 * count)
        finally:
            fbo.color_mask = mask
            fbo.scissor = None
            ctx.disable(moderngl.BLEND)
            ctx.blend_equation = moderngl.FUNC_ADD
            ctx.blend_func = moderngl.DEFAULT_BLENDING
            fbo.use()

    def _programs(self) -> tuple:
        return (self.cover_prog, self.resolve_prog, self.cover_alpha_prog, self.resolve_alpha_prog,
                self.cover_solid_prog, self.cover_alpha_solid_prog)

    def _release_vbo(self):
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        if self._vbo is not None:
            self._vbo.release()
            self._ibo.release()
            self._vbo = self._ibo = None
            self._segments = 0

    def _release_outputs(self):
        for depth, out, _ in self._out.values():
            out.release()
            depth.release()
        self._out.clear()

    def release(self) -> None:
        self._release_vbo()
        self._release_outputs()
        if self._cov is not None:
            self._cov[2].release()
            self._cov[1].release()
            self._cov = None
        for prog in self._programs():
            prog.release()


def _clear_depth(fbo: moderngl.Framebuffer, box) -> None:
    """Clear only the depth of ``fbo`` within ``box`` (colour kept)."""
    mask = fbo.color_mask
    fbo.color_mask = (False, False, False, False)
    try:
        fbo.clear(depth=1.0, viewport=box)
    finally:
        fbo.color_mask = mask


def ribbon_renderer(ctx: moderngl.Context) -> RibbonRenderer:
    """The :class:`RibbonRenderer` of ``ctx`` (made on first use, gone with the context)."""
    from ..gl.resources import per_context
    return per_context(ctx, RibbonRenderer, RibbonRenderer)
