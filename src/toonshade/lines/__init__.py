"""The line engine: feature lines found on the mesh, made visible, chained
and drawn as strokes (like fogleman/ln and Blender's Line Art).

::

    mesh ─ topology (once per mesh) ─ features (per frame) ─ visibility (depth)
         ─ chain ─ strokes ─ ribbons (GL) / vectors (SVG)

=================== ==========================================================
module              concern
=================== ==========================================================
``topology``        welded vertices, edges and their faces, dihedral angles,
                    creases, boundaries, material borders, smoothing fans
``features``        contours of the smooth surface (Hertzmann & Zorin 2000),
                    face contours on sharp edges, the static edges: segments
``visibility``      segments sampled and tested against the depth buffer
                    (an edge: its faces' own depth at the pixels they cover;
                    the smooth contour: a nearest-depth neighbourhood and a
                    seen polygonal contour beside it), cut where visibility
                    changes
``chain``           pieces joined on the mesh, then across screen gaps;
                    short ones dropped (all chains ordered at once)
``strokes``         :class:`Stroke` / :class:`Strokes`: points in output
                    pixels, width, taper, pressure and wobble per point
``ribbons``         strokes as anti-aliased round-jointed ribbons in GL
``depth``           a depth pass of its own, reading a depth buffer back
=================== ==========================================================

Two calls do it all::

    strokes = lines.compute_strokes(mesh, model, view, projection, (w, h), depth)
    lines.draw_strokes(ctx, fbo, strokes, color=(0, 0, 0))

``depth`` is the window depth of the frame (see :mod:`.visibility`), at
``scale`` times the output size when supersampling; without one the engine
draws its own (:class:`DepthPass`) when given ``ctx``, else treats every
line as visible. :func:`prepare` + :meth:`LineFrame.finish` split the work
in two so that the features are found and sampled while the GPU still draws
the frame (after :func:`flush`: on llvmpipe nothing is drawn until then).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from . import chain as _chain
from . import features as _features
from . import visibility as _visibility
from .depth import DepthPass, flush, read_depth
from .ribbons import HIDDEN_MODES, RibbonRenderer, ribbon_renderer
from .strokes import Stroke, Strokes, StrokeStyle, build
from .topology import BORDER, BOUNDARY, CONTOUR, CREASE, KINDS, Topology, forget, topology

__all__ = ["LineParams", "LineFrame", "Stroke", "Strokes", "Topology", "DepthPass", "RibbonRenderer",
           "KINDS", "HIDDEN_MODES", "compute_strokes", "draw_strokes", "prepare", "topology", "forget",
           "read_depth", "flush", "ribbon_renderer", "default_params"]


@dataclass
class LineParams:
    """What lines to find and how to shape them, lengths in output pixels.
    The style's parameters (:class:`toonshade.styles.toon.Lines`, declared
    there once with their defaults and docs, under the same names) come
    without defaults here: ``Lines.line_params`` makes these, and
    :func:`default_params` gives a caller without a style the defaults of
    the style's lines. The visibility test's own constants follow."""

    width: float                        # full width of a line (the style's, for this image size)
    silhouettes: bool                   # occluding contours (smooth and face contours)
    creases: bool                       # edges sharper than crease_angle
    boundaries: bool                    # edges with one face
    materials: bool                     # edges between materials (borders)
    contour_width: float                # width factors per kind
    crease_width: float
    boundary_width: float
    border_width: float
    crease_angle: float                 # degrees between face normals; also where the contour's normals split
    hidden: str                         # off | dashed | faint: whether hidden strokes are returned (and drawn so)
    chain_gap: float                    # join line ends closer than this
    min_length: float                   # drop strokes shorter than this
    taper: float                        # width falls to 0 over this length at free ends
    pressure: float                     # 0..1: width varies along the line (model-anchored noise)
    wobble: float                       # displacement of the line, pixels (model-anchored noise)
    wobble_scale: float                 # distance between wobbles, pixels at the model's distance
    seed: int                           # the style's noise seed
    step: float = 1.5                   # visibility samples at least this often
    reach: float = 1.0                  # visibility neighbourhood radius
    jump: float = 3.0                   # a contour shows where what it hides lies this many footprints deeper

    def __post_init__(self) -> None:
        if self.hidden not in HIDDEN_MODES:
            raise ValueError(f"hidden = {self.hidden!r}: must be one of {', '.join(HIDDEN_MODES)}")
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, float) and not math.isfinite(v):
                raise ValueError(f"{f.name} = {v!r}: expected a finite number")

    def kinds(self) -> set[int]:
        on = (self.silhouettes, self.creases, self.boundaries, self.materials)
        return {k for k, flag in zip((CONTOUR, CREASE, BOUNDARY, BORDER), on) if flag}

    def stroke_style(self) -> StrokeStyle:
        return StrokeStyle(self.width, (self.contour_width, self.crease_width, self.boundary_width,
                                        self.border_width), self.taper, self.pressure, self.wobble,
                           self.wobble_scale, int(self.seed))


def default_params(size: tuple[int, int] = (512, 512)) -> LineParams:
    """The parameters of the style's default lines (``toonshade.styles.toon.Lines()``)
    for an image of ``size``: what the engine draws when a caller names none."""
    from ..styles.toon import Lines
    return Lines().line_params(size, 0)


def _params(params: LineParams | None, overrides: dict, size) -> LineParams:
    params = params if params is not None else default_params(size)
    if overrides:
        from dataclasses import replace
        params = replace(params, **overrides)
    return params


class LineFrame:
    """The features of one frame, found before the depth is known."""

    def __init__(self, mesh, model, view, projection, size, params: LineParams):
        self.params = params
        self.size = (int(size[0]), int(size[1]))
        model = np.asarray(model, np.float64)
        view = np.asarray(view, np.float64)
        projection = np.asarray(projection, np.float64)
        self.model_view = view @ model
        self.projector = _visibility.Projector(projection @ self.model_view, projection, self.size)
        self.topology = topology(mesh, params.crease_angle)
        self.eye = _features.camera_in_model(self.model_view)
        self.segments = _features.find_segments(self.topology, self.eye, params.kinds())
        #: the segments' visibility samples and the depth each must see (no depth needed yet)
        self.samples = _visibility.sample(self.segments, self.projector, step=params.step, reach=params.reach,
                                          jump=params.jump, topology=self.topology)
        self.stroke_style = params.stroke_style()
        # model units per pixel: the noise cell of pressure and wobble (else unused)
        shaped = self.stroke_style.pressure > 0 or self.stroke_style.wobble > 0
        self.units = self.units_per_pixel() if shaped else 1.0

    def expect(self, origin: tuple[int, int], shape: tuple[int, int], scale: float = 1.0,
               dtype: str = "f4") -> None:
        """Say which depth window :meth:`finish` will get (first target
        pixel ``origin`` (x, y), ``shape`` (h, w), ``scale`` target pixels per
        output pixel, ``dtype`` as :func:`read_depth`), so that where each
        sample reads it is worked out now, while the depth is being drawn
        (:func:`toonshade.lines.visibility.taps`). Only a saving: a window
        that turns out different is worked out again."""
        if self.samples.sid is not None:
            _visibility.taps(self.samples, self.projector, scale, origin, shape, dtype == "u4")

    def units_per_pixel(self) -> float:
        """Model-space length of one output pixel at the model's centre."""
        if self.topology.vertex_count == 0:
            return 1.0
        centre = self.topology.centre
        d = self.projector.eye_depth_of_clip(self.projector.clip(centre[None]))
        eye_px = float(self.projector.footprint(np.abs(d))[0])
        det = abs(float(np.linalg.det(self.model_view[:3, :3])))
        return eye_px / (det ** (1.0 / 3.0) if det > 0 else 1.0)

    def finish(self, depth: np.ndarray | None, scale: float | None = None,
               origin: tuple[int, int] = (0, 0)) -> Strokes:
        """The strokes, given the frame's depth (or None: all visible)."""
        p = self.params
        if scale is None:
            scale = depth.shape[1] / self.size[0] if depth is not None and origin == (0, 0) else 1.0
        pieces = _visibility.classify(self.segments, self.projector, depth, scale=float(scale), origin=origin,
                                      step=p.step, reach=p.reach, jump=p.jump, samples=self.samples,
                                      visible_only=p.hidden == "off")
        polylines = _chain.chain(pieces, p.chain_gap, p.min_length)
        proj = self.projector
        return build(polylines, self.stroke_style, self.size, lambda pts: proj.pixels(proj.clip(pts))[0],
                     self.units)


def prepare(mesh, model, view, projection, size, params: LineParams | None = None, **overrides) -> LineFrame:
    """Find the frame's feature segments (no depth needed yet); then call
    :meth:`LineFrame.finish` with the depth."""
    return LineFrame(mesh, model, view, projection, size, _params(params, overrides, size))


def compute_strokes(mesh, model, view, projection, size, depth: np.ndarray | None = None, *,
                    params: LineParams | None = None, scale: float | None = None,
                    origin: tuple[int, int] = (0, 0), ctx=None, **overrides) -> Strokes:
    """The strokes of ``mesh`` seen through ``view``/``projection`` with the
    ``model`` matrix at ``size`` (output pixels, (w, h)).

    ``depth``: the frame's window depth, rows bottom first (GL's order), at
    ``scale`` target pixels per output pixel (inferred from its shape when
    it is the whole target), ``origin`` its first pixel when it is a window
    of the target. None: drawn here with :class:`DepthPass` when ``ctx`` is
    given (at ``scale``, default 1), else every line counts as visible.
    ``params`` (:class:`LineParams`) and keyword overrides of its fields say
    what to find and how to shape it. Returns :class:`Strokes`, a sequence
    of :class:`Stroke` (visible ones, and hidden ones when ``hidden`` is not
    ``"off"``)."""
    frame = prepare(mesh, model, view, projection, size, params, **overrides)
    if depth is None and ctx is not None:
        s = 1.0 if scale is None else float(scale)
        target = (int(round(frame.size[0] * s)), int(round(frame.size[1] * s)))
        from ..gl.resources import per_context
        depth = per_context(ctx, DepthPass, DepthPass).render(mesh, frame.projector.mvp, target)
        scale = s
    return frame.finish(depth, scale, origin)


def draw_strokes(ctx, fbo, strokes: Strokes, color=(0.0, 0.0, 0.0), *, opacity: float = 1.0,
                 scale: float = 1.0, hidden: str = "off", dash: tuple[float, float] = (6.0, 4.0),
                 faint: float = 0.3, opaque: bool = False) -> int:
    """Blend ``strokes`` over ``fbo`` (its first colour attachment) as
    anti-aliased ribbons. ``color``: (r, g, b) 0..1 for every kind, or a dict
    kind name -> (r, g, b) (``"default"`` for the rest); ``scale``: target
    pixels per output pixel (ssaa). Hidden strokes are drawn dashed (``dash``
    = on, off output pixels) or faint (``faint`` x opacity) as ``hidden``
    says. Leaves blending and depth testing off and ``fbo`` bound. Returns
    the number of segments drawn. ``opaque``: the attachment is RGBA with
    alpha 1 wherever the strokes go (both passes then draw in place, faster
    on llvmpipe; see :meth:`RibbonRenderer.draw`)."""
    if not isinstance(color, dict):
        color = tuple(float(c) for c in color)
    return ribbon_renderer(ctx).draw(fbo, strokes, color, opacity, scale, hidden,
                                     (dash[0], dash[1]), faint, opaque)
