"""Strokes: the chained lines as a drawing has them, with width, taper,
pressure and wobble. The same strokes are drawn as ribbons
(:mod:`~toonshade.lines.ribbons`) and written as vectors.

Coordinates are output pixels: x to the right, y down, (0, 0) the top-left
corner of the image (a pixel's centre is at +0.5), whatever the
supersampling. Widths are full widths in output pixels.

* **Taper**: at a *free* end (one that touches no other visible stroke) the
  width falls to 0 over ``taper`` pixels (at most a third of the stroke),
  as ``u (2 - u)`` of the distance fraction ``u``; ends that meet another
  stroke (a corner, a T-junction) keep their width, so corners stay closed.
* **Pressure** and **wobble** are smooth noise of the *model-space* position
  of each point (a value-noise field about ``wobble_scale`` pixels across at
  the model's distance, seeded by ``seed``): a surface point keeps its width
  and its wobble offset however the model turns, so the character of a line
  moves with the model in a turntable instead of swimming on the screen.
  Wobble moves points along the stroke's screen normal by up to ``wobble``
  pixels; pressure thins the line by up to ``pressure`` of its width.
* ``Stroke.seed`` is a hash of the stroke's kind and its first mesh element
  (the face or edge its first piece came from): stable from frame to frame
  while that end of the line stays in view.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Sequence

import numpy as np

from .chain import Polylines, _arc, _ranges, free_ends
from .topology import KINDS


@dataclass(eq=False)
class Stroke:
    """One stroke (a view into :class:`Strokes`)."""

    points: np.ndarray      # (N, 2) output pixels, y down (wobble applied)
    width: np.ndarray       # (N,) full width, output pixels
    visible: np.ndarray     # (N,) bool (strokes are cut where visibility changes: all equal)
    arc: np.ndarray         # (N,) arc length from the first point, output pixels, before wobble
    model: np.ndarray       # (N, 3) model-space point each point was drawn from
    wobble: np.ndarray      # (N,) the wobble offset applied along the normal, output pixels
    kind: str               # 'contour' | 'crease' | 'boundary' | 'border'
    seed: int
    closed: bool            # the last point repeats the first

    @property
    def length(self) -> float:
        return float(self.arc[-1]) if len(self.arc) else 0.0


class Strokes(Sequence[Stroke]):
    """The strokes of one frame, packed (``offsets``) for drawing and
    writing; indexing or iterating gives :class:`Stroke` views."""

    def __init__(self, points, width, visible, arc, model, wobble, offsets, kind, seed, closed,
                 size: tuple[int, int]):
        self.points = points            # (N, 2)
        self.width = width              # (N,)
        self.visible = visible          # (N,) bool
        self.arc = arc                  # (N,)
        self.model = model              # (N, 3)
        self.wobble = wobble            # (N,)
        self.offsets = offsets          # (M + 1,) int64
        self.kind = kind                # (M,) int8 codes, see KINDS
        self.seed = seed                # (M,) uint32
        self.closed = closed            # (M,) bool
        self.size = tuple(size)         # output image (width, height)
        #: (model, view, projection) of the frame when known (``Renderer.strokes`` sets it)
        self.matrices: tuple | None = None

    def __len__(self) -> int:
        return len(self.kind)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        n = len(self)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError(i)
        a, b = int(self.offsets[i]), int(self.offsets[i + 1])
        return Stroke(self.points[a:b], self.width[a:b], self.visible[a:b], self.arc[a:b], self.model[a:b],
                      self.wobble[a:b], KINDS[int(self.kind[i])], int(self.seed[i]), bool(self.closed[i]))

    def __iter__(self) -> Iterator[Stroke]:
        return (self[i] for i in range(len(self)))

    @property
    def stroke_visible(self) -> np.ndarray:
        """(M,) bool: whether each stroke is a visible one."""
        return self.visible[self.offsets[:-1]] if len(self) else np.zeros(0, bool)

    def lengths(self) -> np.ndarray:
        return self.arc[self.offsets[1:] - 1] if len(self) else np.zeros(0)

    def select(self, mask) -> "Strokes":
        """The strokes where ``mask`` (M,) is true."""
        index = np.flatnonzero(np.asarray(mask, bool))
        count = self.offsets[index + 1] - self.offsets[index]
        rows = _ranges(self.offsets[index], count)
        out = Strokes(self.points[rows], self.width[rows], self.visible[rows], self.arc[rows], self.model[rows],
                      self.wobble[rows], np.concatenate([[0], np.cumsum(count)]).astype(np.int64),
                      self.kind[index], self.seed[index], self.closed[index], self.size)
        out.matrices = self.matrices
        return out

    def __repr__(self) -> str:
        vis = int(self.stroke_visible.sum())
        return f"Strokes({len(self)} strokes, {vis} visible, {len(self.points)} points, size={self.size})"


# -- noise -------------------------------------------------------------------
def _mix(ix, iy, iz) -> np.ndarray:
    """The seed-free part of :func:`_hash`: the coordinates mixed into 32 bits."""
    with np.errstate(over="ignore"):
        return (ix.astype(np.uint32) * np.uint32(0x8DA6B343) ^ iy.astype(np.uint32) * np.uint32(0xD8163841)
                ^ iz.astype(np.uint32) * np.uint32(0xCB1AB31F))


def _finish(mixed: np.ndarray, seed: int) -> np.ndarray:
    """:func:`_mix` and a seed -> uniform 0..1."""
    with np.errstate(over="ignore"):
        h = mixed ^ np.uint32(seed * 0x9E3779B1 & 0xFFFFFFFF)
        h ^= h >> np.uint32(15)
        h *= np.uint32(0x2C1B3C6D)
        h ^= h >> np.uint32(12)
        h *= np.uint32(0x297A2D39)
        h ^= h >> np.uint32(15)
    return h.astype(np.float64) / 4294967295.0


def _hash(ix, iy, iz, seed: int) -> np.ndarray:
    """Integer lattice -> uniform 0..1 (a 32-bit mix of the coordinates)."""
    return _finish(_mix(ix, iy, iz), seed)


#: the 8 corners of a lattice cell, (dx, dy, dz) in the order the noise sums them
_CORNERS = np.array([(dx, dy, dz) for dx in (0, 1) for dy in (0, 1) for dz in (0, 1)], np.int64)


def value_noises(p: np.ndarray, seeds) -> list[np.ndarray]:
    """Smooth 3D value noise in 0..1 at points (n, 3) (lattice spacing 1), one
    array per seed: the cell corners and their weights are worked out once,
    all 8 corners at a time (8 passes over n points cost numpy more)."""
    f = np.floor(p)
    i = f.astype(np.int64)
    t = p - f
    t = t * t * (3.0 - 2.0 * t)
    # weights per corner: along each axis t where the corner is at 1, else 1 - t
    one_minus = 1.0 - t
    c = _CORNERS
    wx = np.where(c[:, 0:1] == 1, t[:, 0], one_minus[:, 0])           # (8, n)
    wy = np.where(c[:, 1:2] == 1, t[:, 1], one_minus[:, 1])
    wz = np.where(c[:, 2:3] == 1, t[:, 2], one_minus[:, 2])
    w = wx * wy * wz
    mixed = _mix(i[:, 0] + c[:, 0:1], i[:, 1] + c[:, 1:2], i[:, 2] + c[:, 2:3])
    out = []
    for seed in seeds:
        h = w * _finish(mixed, seed)
        acc = np.zeros(len(p))
        for k in range(8):                                             # summed corner by corner, in order
            acc += h[k]
        out.append(acc)
    return out


def value_noise(p: np.ndarray, seed: int) -> np.ndarray:
    """Smooth 3D value noise in 0..1 at points (n, 3) (lattice spacing 1)."""
    return value_noises(p, (seed,))[0]


def _stretch(n: np.ndarray) -> np.ndarray:
    """Value noise bunches about 0.5: spread it to fill about 0..1."""
    return np.clip(0.5 + (n - 0.5) * 2.2, 0.0, 1.0)


def stroke_seeds(kind: np.ndarray, element: np.ndarray) -> np.ndarray:
    """(M,) uint32 seed of each stroke from its kind and first mesh element."""
    z = np.zeros(len(kind), np.int64)
    return (_hash(element, kind.astype(np.int64), z, 0x5EED) * 4294967295.0).astype(np.uint32)


# -- building ------------------------------------------------------------------
@dataclass
class StrokeStyle:
    """How strokes are shaped (output pixels). See the module. Made from the
    :class:`~toonshade.lines.LineParams` (``LineParams.stroke_style``): the
    style's parameters, no defaults of its own."""

    width: float
    kind_widths: tuple[float, float, float, float]      # factor per KINDS entry
    taper: float
    pressure: float
    wobble: float
    wobble_scale: float
    seed: int
    spacing: float = 2.0        # resample to at most this many pixels between points (taper, pressure, wobble)


def resample(lines: Polylines, spacing: float, project) -> Polylines:
    """Insert points so that none are more than ``spacing`` pixels apart,
    interpolated in model space and projected by ``project(p) -> q``."""
    n = len(lines.q)
    if n < 2 or spacing <= 0:
        return lines
    d = lines.q[1:] - lines.q[:-1]
    seg = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])
    inside = np.ones(n - 1, bool)
    inside[lines.offsets[1:-1] - 1] = False                         # no segment between lines
    sub = np.where(inside, np.ceil(seg / spacing).clip(1, 4096), 1).astype(np.int64)
    if (sub == 1).all():
        return lines
    # each point i < last of its line expands to sub[i] points; a line's last point to one
    last = np.zeros(n, bool)
    last[lines.offsets[1:] - 1] = True
    reps = np.ones(n, np.int64)
    reps[:-1] = np.where(last[:-1], 1, sub)
    src = np.repeat(np.arange(n), reps)
    first = np.cumsum(reps) - reps
    j = np.arange(len(src)) - first.take(src)
    t = j / reps.take(src)
    nxt = np.minimum(src + 1, n - 1)
    ps = lines.p.take(src, axis=0)
    p = ps + t[:, None] * (lines.p.take(nxt, axis=0) - ps)
    q = project(p)
    exact = j == 0
    q[exact] = lines.q.take(src[exact], axis=0)
    line = np.repeat(np.arange(len(lines)), np.diff(lines.offsets))
    counts = np.bincount(line[src], minlength=len(lines))
    return Polylines(q, p, np.concatenate([[0], np.cumsum(counts)]).astype(np.int64), lines.kind, lines.visible,
                     lines.element, lines.closed)


def build(lines: Polylines, style: StrokeStyle, size, project, units_per_px: float) -> Strokes:
    """Strokes from polylines: widths, taper at free ends, pressure, wobble."""
    shaped = style.taper > 0 or style.pressure > 0 or style.wobble > 0
    if shaped:
        lines = resample(lines, style.spacing, project)
    q, p, off = lines.q, lines.p, lines.offsets
    n, m = len(q), len(lines)
    line = np.repeat(np.arange(m), np.diff(off))
    cum = _arc(q)
    arc = cum - cum.take(off[:-1]).take(line) if n else np.zeros(0)
    total = arc.take(off[1:] - 1) if m else np.zeros(0)
    factors = np.asarray(style.kind_widths, np.float64)
    width = style.width * factors.take(lines.kind.astype(np.int64)).take(line) if n else np.zeros(0)
    if style.taper > 0 and m:
        free = free_ends(lines, max(style.width, 2.0))
        lt = np.minimum(style.taper, total / 3.0)
        lt_p = np.maximum(lt[line], 1e-9)
        u0 = np.where(free[line, 0], np.clip(arc / lt_p, 0, 1), 1.0)
        u1 = np.where(free[line, 1], np.clip((total[line] - arc) / lt_p, 0, 1), 1.0)
        u = np.minimum(u0, u1)
        width = width * (u * (2.0 - u))
    cell = max(style.wobble_scale * units_per_px, 1e-12)
    seeds = ([style.seed * 2 + 1] if style.pressure > 0 and n else []) + \
            ([style.seed * 2] if style.wobble > 0 and n > 1 else [])
    noise = dict(zip(seeds, value_noises(p / cell, seeds))) if seeds else {}
    if style.pressure > 0 and n:
        width = width * (1.0 - style.pressure * _stretch(noise[style.seed * 2 + 1]))
    wob = np.zeros(n)
    if style.wobble > 0 and n > 1:
        wob = style.wobble * (2.0 * _stretch(noise[style.seed * 2]) - 1.0)
        q = q + _normals(q, off, lines.closed) * wob[:, None]
    visible = np.repeat(lines.visible, np.diff(off))
    return Strokes(q, width, visible, arc, p, wob, off, lines.kind, stroke_seeds(lines.kind, lines.element),
                   lines.closed, size)


def _normals(q: np.ndarray, off: np.ndarray, closed: np.ndarray) -> np.ndarray:
    """Unit screen normals (n, 2) of each point from central differences within its line."""
    n = len(q)
    prev = np.arange(n) - 1
    nxt = np.arange(n) + 1
    first, last = off[:-1], off[1:] - 1
    prev[first] = first
    nxt[last] = last
    cl = np.flatnonzero(closed & (last - first >= 2))
    prev[first[cl]] = last[cl] - 1                                   # last repeats first
    nxt[last[cl]] = first[cl] + 1
    t = q.take(nxt, axis=0) - q.take(prev, axis=0)
    t /= np.maximum(np.sqrt(t[:, 0] * t[:, 0] + t[:, 1] * t[:, 1]), 1e-12)[:, None]
    out = np.empty_like(t)
    np.negative(t[:, 1], out=out[:, 0])
    out[:, 1] = t[:, 0]
    return out
