"""toonshade's own styles (`cel`, `ink`, `sketch`, `gooch`, and style files):
one parameter set, :class:`Toon`, drawn by one pipeline
(:mod:`toonshade.styles.toon_pipeline`): a single geometry pass that shades
(tone, hatching, paper), then the lines: mesh strokes drawn as ribbons
(``lines.method = "mesh"``, the default; :mod:`toonshade.lines`), or a line
G-buffer written beside the colour and a single full-screen pass
(``"image"``).

The parameters are grouped in four tables, each a dataclass whose fields are
declared with their type descriptor (:mod:`toonshade.styles.fields`): ``lines`` (:class:`Lines`), ``tone`` (:class:`Tone`),
``hatching`` (:class:`Hatching`) and ``paper`` (:class:`Paper`), e.g.
``--set lines.width=3 --set tone.bands=3``. The presets are TOML files in
``styles/presets`` (see :mod:`toonshade.styles.toml`). Values are checked when
a style is made; a bad one is a :class:`StyleError` naming its key.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, Hashable

from ..lines.ribbons import HIDDEN_MODES as HIDDEN_LINES  # what the ribbons can draw
from .base import Color, Pipeline, Style, StyleError
from .fields import Choice, Colors, Flag, Int, Numbers, Range, ServerPath, check_fields, param
from .fields import Color as RGB
from .toon_pipeline import MAX_BANDS, TONE_CODES, ToonPipeline

TONE_MODES = tuple(TONE_CODES)
HATCH_SPACES = ("screen", "object")
#: image size (short side, output pixels) at which ``lines.scale_with_image`` widths are as given
REFERENCE_SIZE = 512
UNIT = Range(0.0, 1.0)                     # strengths, opacities, mixes: 0..1
WIDTH_FACTOR = Range(0.0, 16.0, slider=(0.0, 4.0), step=0.05)
LINE_METHODS = ("mesh", "image")


@dataclass
class Lines:
    """Ink lines: where they come from, how wide, how drawn.

    ``method = "mesh"`` (the default) finds the lines on the mesh
    (:mod:`toonshade.lines`: smooth occluding contours, creases, boundaries,
    material borders), tests them against the geometry pass's depth, chains
    them into strokes and draws those as anti-aliased ribbons; the same
    strokes are ``Renderer.strokes``' data. ``method = "image"`` finds them
    in the G-buffer (second differences of depth and normals, material ids)
    in a full-screen pass. Fields marked *(mesh)* or *(image)* apply to that
    method only."""


    method: str = param("mesh", "mesh: strokes found on the mesh (contours, creases, boundaries, material "
                                "borders), drawn as ribbons | image: edges found in the G-buffer",
                        Choice(*LINE_METHODS))
    width: float = param(2.0, "line width in output pixels, the same at every image size (0: no lines)",
                         Range(0.0, 64.0, slider=(0.0, 12.0), step=0.25))
    scale_with_image: bool = param(False, "width is in pixels of a 512-pixel image (short side) and "
                                          "scales with the image", Flag())
    color: Color = param((0.06, 0.05, 0.08), "line colour", RGB())
    opacity: float = param(1.0, "line opacity 0..1", UNIT)
    silhouettes: bool = param(True, "outlines: occluding contours (mesh), depth discontinuities (image)", Flag())
    depth_threshold: float = param(0.05, "(image) depth edge when 1/depth departs from a straight line by this "
                                         "fraction (planes at any angle give none)",
                                   Range(1e-4, 2.0, slider=(0.001, 1.0)))
    creases: bool = param(True, "lines where the surface normal turns by more than crease_angle", Flag())
    crease_angle: float = param(50.0, "crease threshold in degrees", Range(0.1, 179.9, slider=(1.0, 179.0), step=1.0))
    materials: bool = param(True, "lines where one material meets another (material borders)", Flag())
    boundaries: bool = param(True, "(mesh) lines along the open edges of a surface (holes, sheets)", Flag())
    contour_width: float = param(1.0, "(mesh) width factor of the contours (outlines)", WIDTH_FACTOR)
    crease_width: float = param(1.0, "(mesh) width factor of the creases", WIDTH_FACTOR)
    boundary_width: float = param(1.0, "(mesh) width factor of the boundaries", WIDTH_FACTOR)
    border_width: float = param(1.0, "(mesh) width factor of the material borders", WIDTH_FACTOR)
    contour_color: Color | None = param(None, "(mesh) colour of the contours (none: `color`)", RGB(optional=True))
    crease_color: Color | None = param(None, "(mesh) colour of the creases (none: `color`)", RGB(optional=True))
    boundary_color: Color | None = param(None, "(mesh) colour of the boundaries (none: `color`)", RGB(optional=True))
    border_color: Color | None = param(None, "(mesh) colour of the material borders (none: `color`)",
                                       RGB(optional=True))
    taper: float = param(0.0, "(mesh) the width falls to 0 over this many output pixels at a stroke's free ends",
                         Range(0.0, 512.0, slider=(0.0, 40.0), step=0.5))
    chain_gap: float = param(3.0, "(mesh) join stroke ends closer than this, output pixels",
                             Range(0.0, 64.0, slider=(0.0, 12.0), step=0.25))
    min_length: float = param(8.0, "(mesh) drop strokes shorter than this, output pixels",
                              Range(0.0, 1024.0, slider=(0.0, 60.0), step=0.5))
    hidden: str = param("off", "(mesh) lines behind the surface: off | dashed | faint (technical drawings)",
                        Choice(*HIDDEN_LINES))
    wobble: float = param(0.0, "hand-drawn wobble: displacement of the lines in output pixels",
                          Range(0.0, 32.0, slider=(0.0, 8.0), step=0.1))
    wobble_scale: float = param(40.0, "distance between wobbles along a line, output pixels",
                                Range(1.0, 4096.0, slider=(4.0, 400.0), step=1.0))
    pressure: float = param(0.0, "how much the width varies along a line, 0..1", UNIT)
    pencil: float = param(0.0, "pencil texture: grain in the lines, 0..1", UNIT)

    def __post_init__(self) -> None:
        check_fields(self, "lines.")

    @property
    def enabled(self) -> bool:
        kinds = (self.silhouettes or self.creases or self.materials
                 or (self.method == "mesh" and self.boundaries))
        return self.width > 0 and self.opacity > 0 and kinds

    def width_px(self, output_size: tuple[int, int]) -> float:
        """The width in output pixels for an image of ``output_size``."""
        if self.scale_with_image:
            return self.width * min(output_size) / REFERENCE_SIZE
        return self.width

    def line_params(self, output_size: tuple[int, int], seed: int = 0):
        """The line engine's parameters (:class:`toonshade.lines.LineParams`)
        for an image of ``output_size`` (output pixels)."""
        from dataclasses import MISSING
        from ..lines import LineParams
        # every parameter the engine takes from the style, by its name here
        # (the engine's own constants, with defaults, stay as they are)
        taken = {f.name: getattr(self, f.name) for f in fields(LineParams)
                 if f.default is MISSING and f.name not in ("width", "seed")}
        return LineParams(width=self.width_px(output_size), seed=int(seed), **taken)

    def kind_colors(self) -> dict:
        """Stroke kind -> (r, g, b), for :func:`toonshade.lines.draw_strokes`."""
        own = {"contour": self.contour_color, "crease": self.crease_color, "boundary": self.boundary_color,
               "border": self.border_color}
        return {"default": tuple(self.color), **{k: tuple(v if v is not None else self.color)
                                                 for k, v in own.items()}}


@dataclass
class Tone:
    """How light and shade are drawn: bands, a ramp image, Gooch, or none."""


    mode: str = param("bands", "bands | ramp (gradient map image) | gooch (cool to warm) | flat "
                               "(base colour) | none (paper colour: line drawings)", Choice(*TONE_MODES))
    bands: int = param(3, f"number of bands, 2-{MAX_BANDS}", Int(2, MAX_BANDS))
    thresholds: tuple[float, ...] = param((), "bands - 1 increasing values of N.L (-1..1) where a band "
                                              "ends; empty: evenly from shadow_edge to light_edge",
                                          Numbers(lo=-1.0, hi=1.0, increasing=True))
    shadow_edge: float = param(0.0, "N.L where the darkest band ends (when thresholds is empty)", Range(-1.0, 1.0))
    light_edge: float = param(0.6, "N.L where the brightest band begins (when thresholds is empty, bands > 2)",
                              Range(-1.0, 1.0))
    factors: tuple[float, ...] = param((), "bands brightness factors of the base colour, darkest first; "
                                           "empty: evenly from `shadow` to 1", Numbers(lo=0.0))
    shadow: float = param(0.55, "brightness of the darkest band when `factors` is empty",
                          Range(0.0, 4.0, slider=(0.0, 1.0)))
    colors: tuple[Color, ...] = param((), "shade colour per band, darkest first, multiplied in; "
                                          "empty: from shadow_color to white", Colors())
    shadow_color: Color = param((1.0, 1.0, 1.0), "shade colour of the darkest band (e.g. a cool purple), "
                                                 "fading to white in the brightest (when colors is empty)", RGB())
    ramp: str = param("", "gradient map image for mode = ramp: its top row, left = N.L -1, right = +1, "
                          "nearest-sampled, multiplies the base colour", ServerPath("image"))
    feather: float = param(0.0, "soft band edges, output pixels (0: crisp, anti-aliased over about one pixel)", Range(0.0, 64.0, slider=(0.0, 8.0), step=0.25))
    specular: float = param(0.0, "strength of a hard specular band, 0..1 (0: none)", UNIT)
    specular_size: float = param(0.85, "specular band where (N.H)^shininess exceeds this",
                                 Range(1e-3, 0.9999, slider=(0.01, 0.999)))
    shininess: float = param(40.0, "specular exponent", Range(1.0, 2000.0, slider=(1.0, 500.0), step=1.0))
    specular_color: Color = param((1.0, 1.0, 1.0), "specular colour", RGB())
    rim: float = param(0.0, "strength of the rim light, 0..1 (0: none)", UNIT)
    rim_width: float = param(0.3, "rim band where 1 - N.V exceeds 1 - rim_width", Range(1e-3, 1.0, slider=(0.01, 1.0)))
    rim_color: Color = param((1.0, 1.0, 1.0), "rim light colour", RGB())
    rim_lit_only: bool = param(True, "rim light only on the lit side", Flag())
    warm: Color = param((0.6, 0.5, 0.1), "Gooch warm colour (lit side), plus warm_mix x base", RGB())
    cool: Color = param((0.0, 0.1, 0.45), "Gooch cool colour (unlit side), plus cool_mix x base", RGB())
    warm_mix: float = param(0.5, "Gooch beta: share of the base colour in the warm tone", UNIT)
    cool_mix: float = param(0.25, "Gooch alpha: share of the base colour in the cool tone", UNIT)

    def __post_init__(self) -> None:
        check_fields(self, "tone.")
        if self.light_edge < self.shadow_edge:
            raise StyleError(f"tone.light_edge = {self.light_edge} is below tone.shadow_edge = {self.shadow_edge}")
        n = self.bands
        if self.thresholds and len(self.thresholds) != n - 1:
            raise StyleError(f"tone.thresholds has {len(self.thresholds)} values; tone.bands = {n} needs "
                             f"{n - 1} (or none, for evenly spaced)")
        if self.factors and len(self.factors) != n:
            raise StyleError(f"tone.factors has {len(self.factors)} values; tone.bands = {n} needs {n}")
        if self.colors and len(self.colors) != n:
            raise StyleError(f"tone.colors has {len(self.colors)} colours; tone.bands = {n} needs {n}")

    def band_thresholds(self) -> tuple[float, ...]:
        """The N - 1 thresholds in N.L (given, or evenly from shadow_edge to light_edge)."""
        if self.thresholds:
            return self.thresholds
        n, a, b = self.bands, self.shadow_edge, self.light_edge
        return (a,) if n == 2 else tuple(a + (b - a) * i / (n - 2) for i in range(n - 1))

    def band_colors(self) -> list[Color]:
        """Per band (darkest first) the colour that multiplies the base: factor x shade colour."""
        n = self.bands
        factors = self.factors or tuple(self.shadow + (1.0 - self.shadow) * i / (n - 1) for i in range(n))
        sc = self.shadow_color
        tints = self.colors or tuple(tuple(c + (1.0 - c) * i / (n - 1) for c in sc) for i in range(n))
        return [tuple(f * c for c in tint) for f, tint in zip(factors, tints)]


@dataclass
class Hatching:
    """Pen or pencil hatching in the darker tones (tonal-art-map style, procedural)."""


    layers: int = param(0, "stroke layers, 0-3 (0: no hatching); each darker level adds a crossing layer", Int(0, 3))
    spacing: float = param(6.0, "density: output pixels between strokes", Range(1.0, 512.0, slider=(2.0, 40.0), step=0.5))
    width: float = param(1.6, "width of the darkest strokes, output pixels",
                         Range(0.05, 64.0, slider=(0.25, 10.0), step=0.05))
    angle: float = param(55.0, "direction of the first layer, degrees",
                         Range(-360.0, 360.0, slider=(-180.0, 180.0), step=1.0))
    turn: float = param(70.0, "degrees between one layer and the next", Range(-360.0, 360.0, slider=(-180.0, 180.0), step=1.0))
    levels: tuple[float, ...] = param((0.55, 0.38, 0.2), "light level (0 dark .. 1 lit, (N.L + 1) / 2) "
                                                         "below which each layer appears", Numbers(3, 0.0, 1.0))
    color: Color = param((0.12, 0.12, 0.16), "stroke colour", RGB())
    opacity: float = param(0.85, "stroke opacity 0..1", UNIT)
    jitter: float = param(0.5, "hand-drawn irregularity of the strokes, 0..1", UNIT)
    space: str = param("screen", "screen: fixed to the image; object: anchored to the model's projected centre "
                                 "and scaled with its size on screen (it does not turn with the model)",
                       Choice(*HATCH_SPACES))

    def __post_init__(self) -> None:
        check_fields(self, "hatching.")


@dataclass
class Paper:
    """The paper under everything: its grain (its colour is the style's background)."""


    grain: float = param(0.0, "strength of the paper grain, 0..1 (0: smooth)", UNIT)
    scale: float = param(1.5, "output pixels per grain", Range(0.1, 64.0, slider=(0.5, 8.0), step=0.1))

    def __post_init__(self) -> None:
        check_fields(self, "paper.")


@dataclass
class Svg:
    """How this style's lines are written as SVG (``render -o X.svg``,
    ``batch --formats svg``, SVG turntables; the command's ``--svg-*``
    options override it)."""

    centerlines: bool = param(False, "each stroke as one path along its centre at one pen width (pen plotters), "
                                     "not as its filled outline", Flag())
    optimize: bool = param(False, "merge strokes that meet end to end and order each group to shorten pen "
                                  "travel (the travel is printed)", Flag())

    def __post_init__(self) -> None:
        check_fields(self, "svg.")


def _table(value: Any, cls: type, key: str):
    if isinstance(value, cls):
        return value
    if isinstance(value, dict):
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(value) - names)
        if unknown:
            raise StyleError(f"{key}.{unknown[0]}: unknown key ({key} has: {', '.join(sorted(names))})")
        return cls(**value)
    raise StyleError(f"{key} = {value!r}: expected a table of {cls.__name__} parameters")


@dataclass
class Toon(Style):
    """toonshade's own style: G-buffer lines and tones. Presets are subclasses
    made from TOML files (they differ in name, description and defaults)."""

    name: ClassVar[str] = "toon"
    description: ClassVar[str] = "toonshade's own style: ink lines, tone bands, hatching, paper"
    pipeline: ClassVar[type[Pipeline]] = ToonPipeline
    background: Color = param((1.0, 1.0, 1.0), "", RGB())
    seed: int = param(0, "seed of the noise behind wobble, hatching and paper (same seed, same picture)",
                      Int(0, 2 ** 31 - 1, slider=(0, 10000)))
    lines: Lines = field(default_factory=Lines, metadata={"doc": "ink lines"})
    tone: Tone = field(default_factory=Tone, metadata={"doc": "light and shade"})
    hatching: Hatching = field(default_factory=Hatching, metadata={"doc": "hatching in the darker tones"})
    paper: Paper = field(default_factory=Paper, metadata={"doc": "paper grain"})
    svg: Svg = field(default_factory=Svg, metadata={"doc": "the lines as SVG"})

    def __post_init__(self) -> None:
        super().__post_init__()
        self.lines = _table(self.lines, Lines, "lines")
        self.tone = _table(self.tone, Tone, "tone")
        self.hatching = _table(self.hatching, Hatching, "hatching")
        self.paper = _table(self.paper, Paper, "paper")
        self.svg = _table(self.svg, Svg, "svg")

    def pipeline_key(self) -> Hashable:
        return Toon            # one pipeline; it picks its compiled variants per frame

    def line_params(self, output_size: tuple[int, int]):
        return self.lines.line_params(output_size, self.seed)

    def svg_options(self) -> dict[str, Any]:
        lines = self.lines
        return {"colors": lines.kind_colors(), "opacity": float(lines.opacity), "hidden": lines.hidden,
                "centerlines": self.svg.centerlines, "optimize": self.svg.optimize}

    def without_lines(self) -> "Toon":
        from dataclasses import replace
        return replace(self, lines=replace(self.lines, width=0.0))


__all__ = ["HATCH_SPACES", "HIDDEN_LINES", "LINE_METHODS", "Hatching", "Lines", "MAX_BANDS", "Paper", "REFERENCE_SIZE",
           "Svg", "TONE_MODES", "Tone", "Toon"]
