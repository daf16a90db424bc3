"""toonshade's own styles (`cel`, `ink`, `sketch`, `gooch`, and style files):
one parameter set, :class:`Toon`, drawn by one pipeline
(:mod:`toonshade.styles.toon_pipeline`): a single geometry pass that shades
(tone, hatching, paper) and writes a line G-buffer beside it, then a single
full-screen pass for the lines.

The parameters are grouped in four tables, each a dataclass with typed,
documented fields: ``lines`` (:class:`Lines`), ``tone`` (:class:`Tone`),
``hatching`` (:class:`Hatching`) and ``paper`` (:class:`Paper`), e.g.
``--set lines.width=3 --set tone.bands=3``. The presets are TOML files in
``styles/presets`` (see :mod:`toonshade.styles.toml`). Values are checked when
a style is made; a bad one is a :class:`StyleError` naming its key.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, Hashable

from .base import Color, Pipeline, Style, StyleError, parse_color
from .toon_pipeline import ToonPipeline

TONE_MODES = ("bands", "ramp", "gooch", "flat", "none")
HATCH_SPACES = ("screen", "object")
MAX_BANDS = 8
#: image size (short side, output pixels) at which ``lines.scale_with_image`` widths are as given
REFERENCE_SIZE = 512


def _f(default: Any, doc: str, **meta: Any):
    """A documented field; ``meta`` (min, max, step, choices) steers the studio's controls."""
    return field(default=default, metadata={"doc": doc, "help": doc, **meta})


def _num(value: Any, key: str, lo: float | None = None, hi: float | None = None, integer: bool = False):
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise StyleError(f"{key} = {value!r}: expected a {'whole ' if integer else ''}number")
    try:
        v = float(value)
    except ValueError:
        raise StyleError(f"{key} = {value!r}: expected a {'whole ' if integer else ''}number") from None
    if not math.isfinite(v):
        raise StyleError(f"{key} = {value!r}: expected a finite number")
    if integer:
        if v != int(v):
            raise StyleError(f"{key} = {value!r}: expected a whole number")
        v = int(v)
    if lo is not None and v < lo or hi is not None and v > hi:
        rng = f"{lo}..{hi}" if hi is not None else f">= {lo}"
        raise StyleError(f"{key} = {value!r}: must be in {rng}")
    return v


def _bool(value: Any, key: str) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.lower() in ("true", "false"):
        return value.lower() == "true"
    raise StyleError(f"{key} = {value!r}: expected true or false")


def _choice(value: Any, key: str, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise StyleError(f"{key} = {value!r}: must be one of {', '.join(choices)}")
    return value


def _numbers(value: Any, key: str) -> tuple[float, ...]:
    if isinstance(value, str):
        value = [v for v in value.strip("()[] ").split(",") if v.strip()]
    if not isinstance(value, (list, tuple)):
        raise StyleError(f"{key} = {value!r}: expected a list of numbers")
    return tuple(float(_num(v, f"{key}[{i}]")) for i, v in enumerate(value))


def _colors(value: Any, key: str) -> tuple[Color, ...]:
    if isinstance(value, str):            # '#223344;#556677', '#223344,#556677' or one colour
        value = [v for v in re.split(r"[;\s]+|,(?=\s*#)", value.strip()) if v]
    if not isinstance(value, (list, tuple)):
        raise StyleError(f"{key} = {value!r}: expected a list of colours")
    if len(value) == 3 and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        value = [value]                       # one colour given as r, g, b
    return tuple(parse_color(v, f"{key}[{i}]") for i, v in enumerate(value))


class _ListSettings:
    """``--set`` for list parameters of any length: the text goes to the
    field's own validation (``tone.thresholds=-0.2,0.4``, ``tone.colors=#334;#fff``)."""

    _lists: ClassVar[tuple[str, ...]] = ()

    def parse_setting(self, name: str, text: str):
        return text.strip() if name in self._lists else NotImplemented


@dataclass
class Lines:
    """Ink lines: where they come from, how wide, how drawn."""

    width: float = _f(2.0, "line width in output pixels, the same at every image size (0: no lines)",
                             min=0.0, max=12.0, step=0.25)
    scale_with_image: bool = _f(False, "width is in pixels of a 512-pixel image (short side) and "
                                              "scales with the image")
    color: Color = _f((0.06, 0.05, 0.08), "line colour")
    opacity: float = _f(1.0, "line opacity 0..1", min=0.0, max=1.0)
    silhouettes: bool = _f(True, "lines at depth discontinuities (outlines, silhouettes)")
    depth_threshold: float = _f(0.05, "depth edge when 1/depth departs from a straight line by this "
                                             "fraction (planes at any angle give none)", min=0.001, max=1.0)
    creases: bool = _f(True, "lines where the surface normal turns by more than crease_angle")
    crease_angle: float = _f(50.0, "crease threshold in degrees", min=1.0, max=179.0, step=1.0)
    materials: bool = _f(True, "lines where one material meets another")
    wobble: float = _f(0.0, "hand-drawn wobble: displacement of the lines in output pixels",
                              min=0.0, max=8.0, step=0.1)
    wobble_scale: float = _f(40.0, "distance between wobbles along a line, output pixels",
                                    min=4.0, max=400.0, step=1.0)
    pressure: float = _f(0.0, "how much the width varies along a line, 0..1", min=0.0, max=1.0)
    pencil: float = _f(0.0, "pencil texture: grain in the lines, 0..1", min=0.0, max=1.0)

    def __post_init__(self) -> None:
        self.width = float(_num(self.width, "lines.width", 0.0, 64.0))
        self.scale_with_image = _bool(self.scale_with_image, "lines.scale_with_image")
        self.color = parse_color(self.color, "lines.color")
        self.opacity = float(_num(self.opacity, "lines.opacity", 0.0, 1.0))
        self.silhouettes = _bool(self.silhouettes, "lines.silhouettes")
        self.depth_threshold = float(_num(self.depth_threshold, "lines.depth_threshold", 1e-4, 2.0))
        self.creases = _bool(self.creases, "lines.creases")
        self.crease_angle = float(_num(self.crease_angle, "lines.crease_angle", 0.1, 179.9))
        self.materials = _bool(self.materials, "lines.materials")
        self.wobble = float(_num(self.wobble, "lines.wobble", 0.0, 32.0))
        self.wobble_scale = float(_num(self.wobble_scale, "lines.wobble_scale", 1.0, 4096.0))
        self.pressure = float(_num(self.pressure, "lines.pressure", 0.0, 1.0))
        self.pencil = float(_num(self.pencil, "lines.pencil", 0.0, 1.0))

    @property
    def enabled(self) -> bool:
        return self.width > 0 and self.opacity > 0 and (self.silhouettes or self.creases or self.materials)

    def width_px(self, output_size: tuple[int, int]) -> float:
        """The width in output pixels for an image of ``output_size``."""
        if self.scale_with_image:
            return self.width * min(output_size) / REFERENCE_SIZE
        return self.width


@dataclass
class Tone(_ListSettings):
    """How light and shade are drawn: bands, a ramp image, Gooch, or none."""

    _lists: ClassVar[tuple[str, ...]] = ("thresholds", "factors", "colors")

    mode: str = _f("bands", "bands | ramp (gradient map image) | gooch (cool to warm) | flat "
                                   "(base colour) | none (paper colour: line drawings)",
                          choices=TONE_MODES)
    bands: int = _f(3, "number of bands, 2-8", min=2, max=MAX_BANDS, step=1)
    thresholds: tuple[float, ...] = _f((), "bands - 1 increasing values of N.L (-1..1) where a band "
                                           "ends; empty: evenly from shadow_edge to light_edge")
    shadow_edge: float = _f(0.0, "N.L where the darkest band ends (when thresholds is empty)",
                            min=-1.0, max=1.0)
    light_edge: float = _f(0.6, "N.L where the brightest band begins (when thresholds is empty, bands > 2)",
                           min=-1.0, max=1.0)
    factors: tuple[float, ...] = _f((), "bands brightness factors of the base colour, darkest first; "
                                               "empty: evenly from `shadow` to 1")
    shadow: float = _f(0.55, "brightness of the darkest band when `factors` is empty", min=0.0, max=1.0)
    colors: tuple[Color, ...] = _f((), "shade colour per band, darkest first, multiplied in; "
                                       "empty: from shadow_color to white")
    shadow_color: Color = _f((1.0, 1.0, 1.0), "shade colour of the darkest band (e.g. a cool purple), "
                                              "fading to white in the brightest (when colors is empty)")
    ramp: str = _f("", "gradient map image for mode = ramp: its top row, left = N.L -1, right = +1, "
                              "nearest-sampled, multiplies the base colour")
    feather: float = _f(0.0, "soft band edges, output pixels (0: hard)", min=0.0, max=8.0, step=0.25)
    specular: float = _f(0.0, "strength of a hard specular band, 0..1 (0: none)", min=0.0, max=1.0)
    specular_size: float = _f(0.85, "specular band where (N.H)^shininess exceeds this", min=0.01,
                                     max=0.999)
    shininess: float = _f(40.0, "specular exponent", min=1.0, max=500.0, step=1.0)
    specular_color: Color = _f((1.0, 1.0, 1.0), "specular colour")
    rim: float = _f(0.0, "strength of the rim light, 0..1 (0: none)", min=0.0, max=1.0)
    rim_width: float = _f(0.3, "rim band where 1 - N.V exceeds 1 - rim_width", min=0.01, max=1.0)
    rim_color: Color = _f((1.0, 1.0, 1.0), "rim light colour")
    rim_lit_only: bool = _f(True, "rim light only on the lit side")
    warm: Color = _f((0.6, 0.5, 0.1), "Gooch warm colour (lit side), plus warm_mix x base")
    cool: Color = _f((0.0, 0.1, 0.45), "Gooch cool colour (unlit side), plus cool_mix x base")
    warm_mix: float = _f(0.5, "Gooch beta: share of the base colour in the warm tone", min=0.0, max=1.0)
    cool_mix: float = _f(0.25, "Gooch alpha: share of the base colour in the cool tone", min=0.0, max=1.0)

    def __post_init__(self) -> None:
        self.mode = _choice(self.mode, "tone.mode", TONE_MODES)
        self.bands = int(_num(self.bands, "tone.bands", 2, MAX_BANDS, integer=True))
        self.thresholds = _numbers(self.thresholds, "tone.thresholds")
        self.factors = _numbers(self.factors, "tone.factors")
        self.shadow = float(_num(self.shadow, "tone.shadow", 0.0, 4.0))
        self.colors = _colors(self.colors, "tone.colors")
        self.shadow_color = parse_color(self.shadow_color, "tone.shadow_color")
        self.shadow_edge = float(_num(self.shadow_edge, "tone.shadow_edge", -1.0, 1.0))
        self.light_edge = float(_num(self.light_edge, "tone.light_edge", -1.0, 1.0))
        if self.light_edge < self.shadow_edge:
            raise StyleError(f"tone.light_edge = {self.light_edge} is below tone.shadow_edge = {self.shadow_edge}")
        n = self.bands
        if self.thresholds:
            if len(self.thresholds) != n - 1:
                raise StyleError(f"tone.thresholds has {len(self.thresholds)} values; tone.bands = {n} needs "
                                 f"{n - 1} (or none, for evenly spaced)")
            if list(self.thresholds) != sorted(self.thresholds) or not all(-1 <= t <= 1 for t in self.thresholds):
                raise StyleError(f"tone.thresholds = {list(self.thresholds)}: must increase, within -1..1")
        if self.factors:
            if len(self.factors) != n:
                raise StyleError(f"tone.factors has {len(self.factors)} values; tone.bands = {n} needs {n}")
            if min(self.factors) < 0:
                raise StyleError(f"tone.factors = {list(self.factors)}: must be >= 0")
        if self.colors and len(self.colors) != n:
            raise StyleError(f"tone.colors has {len(self.colors)} colours; tone.bands = {n} needs {n}")
        if not isinstance(self.ramp, str):
            raise StyleError(f"tone.ramp = {self.ramp!r}: expected an image path")
        self.feather = float(_num(self.feather, "tone.feather", 0.0, 64.0))
        self.specular = float(_num(self.specular, "tone.specular", 0.0, 1.0))
        self.specular_size = float(_num(self.specular_size, "tone.specular_size", 1e-3, 0.9999))
        self.shininess = float(_num(self.shininess, "tone.shininess", 1.0, 2000.0))
        self.specular_color = parse_color(self.specular_color, "tone.specular_color")
        self.rim = float(_num(self.rim, "tone.rim", 0.0, 1.0))
        self.rim_width = float(_num(self.rim_width, "tone.rim_width", 1e-3, 1.0))
        self.rim_color = parse_color(self.rim_color, "tone.rim_color")
        self.rim_lit_only = _bool(self.rim_lit_only, "tone.rim_lit_only")
        self.warm = parse_color(self.warm, "tone.warm")
        self.cool = parse_color(self.cool, "tone.cool")
        self.warm_mix = float(_num(self.warm_mix, "tone.warm_mix", 0.0, 1.0))
        self.cool_mix = float(_num(self.cool_mix, "tone.cool_mix", 0.0, 1.0))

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
class Hatching(_ListSettings):
    """Pen or pencil hatching in the darker tones (tonal-art-map style, procedural)."""

    _lists: ClassVar[tuple[str, ...]] = ("levels",)

    layers: int = _f(0, "stroke layers, 0-3 (0: no hatching); each darker level adds a crossing layer",
                            min=0, max=3, step=1)
    spacing: float = _f(6.0, "density: output pixels between strokes", min=2.0, max=40.0, step=0.5)
    width: float = _f(1.6, "width of the darkest strokes, output pixels", min=0.25, max=10.0, step=0.05)
    angle: float = _f(55.0, "direction of the first layer, degrees", min=-180.0, max=180.0, step=1.0)
    turn: float = _f(70.0, "degrees between one layer and the next", min=-180.0, max=180.0, step=1.0)
    levels: tuple[float, ...] = _f((0.55, 0.38, 0.2), "light level (0 dark .. 1 lit, (N.L + 1) / 2) "
                                                             "below which each layer appears")
    color: Color = _f((0.12, 0.12, 0.16), "stroke colour")
    opacity: float = _f(0.85, "stroke opacity 0..1", min=0.0, max=1.0)
    jitter: float = _f(0.5, "hand-drawn irregularity of the strokes, 0..1", min=0.0, max=1.0)
    space: str = _f("screen", "screen: fixed to the image; object: anchored to the model's projected centre "
                              "and scaled with its size on screen (it does not turn with the model)",
                           choices=HATCH_SPACES)

    def __post_init__(self) -> None:
        self.layers = int(_num(self.layers, "hatching.layers", 0, 3, integer=True))
        self.spacing = float(_num(self.spacing, "hatching.spacing", 1.0, 512.0))
        self.width = float(_num(self.width, "hatching.width", 0.05, 64.0))
        self.angle = float(_num(self.angle, "hatching.angle", -360.0, 360.0))
        self.turn = float(_num(self.turn, "hatching.turn", -360.0, 360.0))
        self.levels = _numbers(self.levels, "hatching.levels")
        if len(self.levels) != 3 or not all(0 <= v <= 1 for v in self.levels):
            raise StyleError(f"hatching.levels = {list(self.levels)}: expected three light levels in 0..1")
        self.color = parse_color(self.color, "hatching.color")
        self.opacity = float(_num(self.opacity, "hatching.opacity", 0.0, 1.0))
        self.jitter = float(_num(self.jitter, "hatching.jitter", 0.0, 1.0))
        self.space = _choice(self.space, "hatching.space", HATCH_SPACES)


@dataclass
class Paper:
    """The paper under everything: its grain (its colour is the style's background)."""

    grain: float = _f(0.0, "strength of the paper grain, 0..1 (0: smooth)", min=0.0, max=1.0)
    scale: float = _f(1.5, "output pixels per grain", min=0.5, max=8.0, step=0.1)

    def __post_init__(self) -> None:
        self.grain = float(_num(self.grain, "paper.grain", 0.0, 1.0))
        self.scale = float(_num(self.scale, "paper.scale", 0.1, 64.0))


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
    background: Color = (1.0, 1.0, 1.0)
    seed: int = _f(0, "seed of the noise behind wobble, hatching and paper (same seed, same picture)",
                          min=0, max=10000, step=1)
    lines: Lines = field(default_factory=Lines, metadata={"doc": "ink lines"})
    tone: Tone = field(default_factory=Tone, metadata={"doc": "light and shade"})
    hatching: Hatching = field(default_factory=Hatching, metadata={"doc": "hatching in the darker tones"})
    paper: Paper = field(default_factory=Paper, metadata={"doc": "paper grain"})

    def __post_init__(self) -> None:
        super().__post_init__()
        self.seed = int(_num(self.seed, "seed", 0, 2 ** 31 - 1, integer=True))
        self.lines = _table(self.lines, Lines, "lines")
        self.tone = _table(self.tone, Tone, "tone")
        self.hatching = _table(self.hatching, Hatching, "hatching")
        self.paper = _table(self.paper, Paper, "paper")

    def pipeline_key(self) -> Hashable:
        return Toon            # one pipeline; it picks its compiled variants per frame


__all__ = ["HATCH_SPACES", "Hatching", "Lines", "MAX_BANDS", "Paper", "REFERENCE_SIZE", "TONE_MODES", "Tone", "Toon"]
