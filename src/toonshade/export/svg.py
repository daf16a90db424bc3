"""Strokes as SVG: line art for print, vector editors and pen plotters.

:func:`save_svg` writes the :class:`toonshade.lines.Strokes` of a frame
(``Renderer.strokes``) as one SVG file; :func:`svg_text` gives the text.

* **Coordinates** are the strokes' own, output pixels (y down), rounded to
  0.01 px. The ``viewBox`` is the image (``0 0 W H``) and ``width``/``height``
  are ``Wpx``/``Hpx``; with ``paper`` (``"A4"``, ``"A3"``, ``"letter"`` or
  ``"210x297mm"``) ``width``/``height`` are the page in millimetres and the
  ``viewBox`` grows around the image by the ``margin`` (mm) and whatever the
  page's other side leaves, so the drawing is centred on the page at the
  largest scale the margins allow (a named paper turns to landscape for a
  landscape image; ``WxHmm`` is taken as given).
* **Groups by kind**, drawn in this order: ``<g id="underlay">`` (only with
  ``underlay``: the tone image as a PNG data URL), ``<g id="hidden">``
  (hidden strokes, dashed or faint as ``hidden`` says; none when ``"off"``),
  then ``contours``, ``creases``, ``borders``, ``boundaries``. A vpype
  ``read`` makes each group a layer. Each group carries the lines' opacity,
  so that strokes that overlap are blended once, as the ribbons blend them.
* **One** ``<path>`` **per stroke.** A stroke of constant width is its centre
  line, ``stroke-width`` its width, round caps and joins: exactly the shape
  the ribbons draw (the union of round-capped segments). A stroke whose width
  varies (taper, pressure) is written as that shape's **filled outline**: the
  two offset polylines (tangent to the circles of each point's radius) with
  round joins on the outside of each turn and round caps at both ends (a
  ``fill`` of ``nonzero`` winding, so it looks the same in any viewer), unless
  ``centerlines`` asks for plain centre lines at each stroke's mean width
  (what a plotter needs). Hidden strokes are centre lines when dashed (the
  ribbons' dashes: ``dash`` on/off pixels with the round caps inside a dash).
* **Plotting** (``optimize``, what the ``plotter`` preset implies): strokes of
  one group that meet end to end (within ``merge_tolerance`` px) are merged
  into one, then each group is ordered to shorten the pen's travel: greedy
  nearest neighbour over both ends of every remaining stroke, reversing a
  stroke when its far end is the nearer (vpype's ``linesort``). The
  :class:`SvgReport` says the travel before and after.

The file is written to a temporary name beside the target and renamed when
complete (like the animation writers); a disk error is an :class:`ExportError`
naming the target.
"""
from __future__ import annotations

import base64
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from ..errors import write_atomic
from .base import ExportError, check_parent, part_prefix, sweep_stale_parts
from .pngdir import PngDirWriter

#: stroke kind -> group id, in drawing order after ``underlay`` and ``hidden``
GROUPS = (("contour", "contours"), ("crease", "creases"), ("border", "borders"), ("boundary", "boundaries"))
from ..lines.ribbons import HIDDEN_MODES  # noqa: E402  (the ribbons' modes, the SVG draws them alike)
#: named papers (portrait, millimetres)
PAPERS = {"a4": (210.0, 297.0), "a3": (297.0, 420.0), "letter": (215.9, 279.4)}
#: widths that differ by less than this (px) along a stroke count as constant
CONSTANT_WIDTH = 0.01
#: turns (radians) below which an outline's round join is a straight line (error < 1e-3 of the radius)
_MIN_JOIN = 0.09


@dataclass
class SvgReport:
    """What :func:`svg_text` wrote."""

    paths: int = 0                      # <path> elements
    strokes_in: int = 0                 # strokes given (those written: visible, and hidden unless "off")
    outlines: int = 0                   # paths that are filled outlines
    travel_before: float = 0.0          # pen travel of the strokes in their given order (grouped), px
    travel_after: float = 0.0           # ... as written (after merging and ordering, when optimised)
    merged: int = 0                     # strokes joined into others by merging
    groups: dict = field(default_factory=dict)   # group id -> paths

    def travel_line(self) -> str:
        ratio = self.travel_after / self.travel_before if self.travel_before > 0 else 1.0
        return (f"{self.strokes_in} strokes -> {self.paths} paths ({self.merged} merged), pen travel "
                f"{self.travel_before:.0f} px -> {self.travel_after:.0f} px ({ratio:.2f}x)")


# -- paper --------------------------------------------------------------------
def parse_paper(text: str) -> tuple[float, float, bool]:
    """``"A4"``, ``"A3"``, ``"letter"`` or ``"WxHmm"`` -> (width mm, height mm,
    whether it may turn to suit the image)."""
    key = str(text).strip().lower()
    if key in PAPERS:
        return (*PAPERS[key], True)
    m = re.fullmatch(r"(\d+(?:\.\d+)?)\s*x\s*(\d+(?:\.\d+)?)\s*mm", key)
    if m is None:
        raise ExportError(f"paper {text!r}: expected A4, A3, letter or WIDTHxHEIGHTmm (e.g. 300x200mm)")
    w, h = float(m.group(1)), float(m.group(2))
    if w <= 0 or h <= 0:
        raise ExportError(f"paper {text!r}: width and height must be above 0 mm")
    return w, h, False


def page_layout(size: tuple[int, int], paper: str | None, margin: float = 10.0):
    """(width attribute, height attribute, viewBox (x, y, w, h), mm per px or None)."""
    w, h = size
    if paper is None:
        return f"{w}px", f"{h}px", (0.0, 0.0, float(w), float(h)), None
    pw, ph, turns = parse_paper(paper)
    if turns and (w > h) != (pw > ph):
        pw, ph = ph, pw
    margin = float(margin)
    if not math.isfinite(margin) or margin < 0:
        raise ExportError(f"margin {margin:g} mm: must be 0 or more")
    if 2 * margin >= min(pw, ph):
        raise ExportError(f"margin {margin:g} mm leaves nothing of a {pw:g}x{ph:g} mm page")
    s = min((pw - 2 * margin) / w, (ph - 2 * margin) / h)          # mm per px
    vw, vh = pw / s, ph / s
    return f"{_num(pw)}mm", f"{_num(ph)}mm", (-(vw - w) / 2, -(vh - h) / 2, vw, vh), s


# -- numbers ------------------------------------------------------------------
_TRAIL = re.compile(r"\.0(?=[,\]])")


def _num(v: float) -> str:
    s = repr(round(float(v), 2) + 0.0)
    return s[:-2] if s.endswith(".0") else s


def _nums(a: np.ndarray) -> str:
    """Numbers rounded to 0.01, space separated, shortest form ("12", "3.5", "0.25")."""
    flat = (np.round(np.asarray(a, np.float64).ravel(), 2) + 0.0).tolist()
    return _TRAIL.sub("", json.dumps(flat))[1:-1].replace(", ", " ")


def _color(rgb) -> str:
    r, g, b = (int(round(min(max(float(c), 0.0), 1.0) * 255)) for c in rgb[:3])
    return f"#{r:02x}{g:02x}{b:02x}"


# -- geometry -----------------------------------------------------------------
def _dedupe(pts: np.ndarray, r: np.ndarray | None = None):
    """Drop points that repeat the previous one (zero-length segments)."""
    if len(pts) < 2:
        return pts, r
    keep = np.ones(len(pts), bool)
    keep[1:] = np.any(np.abs(np.diff(pts, axis=0)) > 1e-9, axis=1)
    return pts[keep], (r[keep] if r is not None else None)


def centerline_d(pts: np.ndarray, closed: bool = False) -> str:
    """Path data of a polyline: ``M x y L x y x y ...`` (``Z`` when closed)."""
    pts, _ = _dedupe(np.asarray(pts, np.float64))
    if closed and len(pts) > 2 and np.allclose(pts[0], pts[-1]):
        pts = pts[:-1]
    else:
        closed = False
    if len(pts) == 1:                                   # a dot: a zero-length line keeps its round caps
        pts = np.vstack([pts, pts])
    head = _nums(pts[0])
    return f"M{head}L{_nums(pts[1:])}" + ("Z" if closed else "")


def _strings(a: np.ndarray) -> list[str]:
    """Each number of ``a`` rounded to 0.01 in its shortest form."""
    flat = (np.round(np.asarray(a, np.float64).ravel(), 2) + 0.0).tolist()
    return _TRAIL.sub("", json.dumps(flat))[1:-1].split(", ")


def _joint(code: int, r: str, p: str, first: str, second: str) -> str:
    """One side of the outline at a joint, from the side's offset point
    ending one segment (``first``) to the one starting the next
    (``second``): 0 a straight join, 1 an arc of radius ``r`` round the
    outside, 2 through the stroke's own point ``p`` (the inside), 3 the
    two points coincide."""
    if code == 3:
        return f" {second}"
    if code == 0:
        return f" {first} {second}"
    if code == 1:
        return f"A{r} {r} 0 0 0 {first}L{second}"
    return f" {p} {first} {second}"


def _pairs(a: np.ndarray) -> list[str]:
    s = _strings(a)
    return [f"{x} {y}" for x, y in zip(s[::2], s[1::2])]


def outline_d(pts: np.ndarray, width: np.ndarray) -> str:
    """Path data of the filled outline of a polyline whose full width varies
    per point: the union of its round-capped segments, as the ribbons draw it
    (see the module's docstring). Fill it with the nonzero rule."""
    p, r = _dedupe(np.asarray(pts, np.float64), 0.5 * np.maximum(np.asarray(width, np.float64), 0.0))
    if len(p) == 1 or r.max() <= 0:
        rr = max(float(r.max()), 0.0)
        if rr <= 0:
            return ""
        x, y = p[0]
        a, b, q = _nums([x - rr, y]), _nums([x + rr, y]), _num(rr)
        return f"M{a}A{q} {q} 0 1 0 {b}A{q} {q} 0 1 0 {a}Z"
    d = p[1:] - p[:-1]
    length = np.sqrt((d ** 2).sum(axis=1))
    t = d / length[:, None]
    n = np.stack([-t[:, 1], t[:, 0]], axis=1)
    s = np.clip((r[1:] - r[:-1]) / length, -1.0, 1.0)      # the tangent lines' tilt (circles of two radii)
    c = np.sqrt(1.0 - s * s)
    ul = n * c[:, None] - t * s[:, None]                 # left: tangent points p + r * ul
    ur = -n * c[:, None] - t * s[:, None]
    la, lb = p[:-1] + r[:-1, None] * ul, p[1:] + r[1:, None] * ul     # segment k's left side, a -> b
    ra, rb = p[:-1] + r[:-1, None] * ur, p[1:] + r[1:, None] * ur
    m = len(d)
    # the turn at each inner vertex k (between segments k-1 and k): > 0 left, < 0 right
    cross = t[:-1, 0] * t[1:, 1] - t[:-1, 1] * t[1:, 0]
    turn = np.arctan2(cross, (t[:-1] * t[1:]).sum(axis=1))
    big = np.abs(turn) >= _MIN_JOIN
    rin = r[1:-1] > 0
    # per inner vertex: 0 a straight join, 1 a round join (the outside of the turn), 2 through the vertex
    # (the inside: the nonzero fill covers the fold), 3 nothing (the two tangent points coincide)
    left = np.where(big & (turn < 0) & rin, 1, np.where(big & (turn > 0), 2, 0))
    left[(left == 0) & (np.abs(la[1:] - lb[:-1]).max(axis=1) < 0.005)] = 3
    right = np.where(big & (turn > 0) & rin, 1, np.where(big & (turn < 0), 2, 0))
    right[(right == 0) & (np.abs(ra[1:] - rb[:-1]).max(axis=1) < 0.005)] = 3
    LA, LB, RA, RB, P, R = _pairs(la), _pairs(lb), _pairs(ra), _pairs(rb), _pairs(p), _strings(r)
    # every arc turns in the negative angle direction: the outline runs with the body on its right;
    # each part ends in a lineto, so the next one's bare pairs continue it
    out = [f"M{LA[0]}L{LB[0]}"]
    for k, code in enumerate(left.tolist(), 1):
        out.append(_joint(code, R[k], P[k], LA[k], LB[k]))
    if r[-1] > 0:                                        # the end cap, round the far side
        out.append(f"A{R[m]} {R[m]} 0 {1 if s[-1] > 0 else 0} 0 {RB[m - 1]}L{RA[m - 1]}")
    else:
        out.append(f" {RB[m - 1]} {RA[m - 1]}")
    for k in range(m - 1, 0, -1):                        # the right side, backwards
        out.append(_joint(right[k - 1], R[k], P[k], RB[k - 1], RA[k - 1]))
    if r[0] > 0:                                         # the start cap
        out.append(f"A{R[0]} {R[0]} 0 {1 if s[0] < 0 else 0} 0 {LA[0]}")
    out.append("Z")
    return "".join(out)


# -- plotting: merging and ordering -------------------------------------------
@dataclass
class Line:
    """One stroke as the writer handles it."""

    points: np.ndarray          # (N, 2) output pixels
    width: np.ndarray           # (N,) full width
    kind: str
    visible: bool
    closed: bool = False


def travel(lines: Sequence[Line]) -> float:
    """Pen travel: the sum of the jumps from each line's end to the next line's start, px."""
    total = 0.0
    for a, b in zip(lines, lines[1:]):
        total += float(np.hypot(*(b.points[0] - a.points[-1])))
    return total


def merge_lines(lines: list[Line], tolerance: float = 0.5) -> list[Line]:
    """Lines whose ends meet (within ``tolerance`` px) joined end to end into
    one, closest ends first (each end joins once; a line whose two ends meet
    is closed). Lines are merged only within one kind and visibility."""
    if len(lines) < 2:
        return list(lines)
    from scipy.spatial import cKDTree
    n = len(lines)
    ends = np.empty((2 * n, 2))
    for i, ln in enumerate(lines):
        ends[2 * i], ends[2 * i + 1] = ln.points[0], ln.points[-1]
    group = [(ln.kind, ln.visible) for ln in lines]
    pairs = cKDTree(ends).query_pairs(tolerance, output_type="ndarray")
    if len(pairs) == 0:
        return list(lines)
    dist = np.hypot(*(ends[pairs[:, 0]] - ends[pairs[:, 1]]).T)
    partner = np.full(2 * n, -1)
    for k in np.argsort(dist, kind="stable"):
        a, b = int(pairs[k, 0]), int(pairs[k, 1])
        la, lb = a // 2, b // 2
        if partner[a] >= 0 or partner[b] >= 0 or lines[la].closed or lines[lb].closed:
            continue
        if group[la] != group[lb]:
            continue
        if la == lb:                                    # the two ends of one line: close it
            if len(lines[la].points) > 2:
                partner[a], partner[b] = b, a
            continue
        # joining must not close a chain through other lines (that would be a loop: close it instead)
        partner[a], partner[b] = b, a
    out, seen = [], np.zeros(n, bool)

    def walk(start_line: int, start_end: int):
        """Follow a chain from the free end ``start_end`` of ``start_line``."""
        pts, wid = [], []
        line, end = start_line, start_end
        while True:
            seen[line] = True
            ln = lines[line]
            p, w = (ln.points, ln.width) if end == 0 else (ln.points[::-1], ln.width[::-1])
            if pts and np.allclose(pts[-1][-1], p[0], atol=1e-9):
                p, w = p[1:], w[1:]
            pts.append(p)
            wid.append(w)
            other = 2 * line + (1 - end)                 # the far end of this line
            nxt = partner[other]
            if nxt < 0 or seen[nxt // 2]:
                closed = nxt >= 0 and nxt // 2 == start_line and (nxt % 2) == start_end
                return np.concatenate(pts), np.concatenate(wid), closed
            line, end = nxt // 2, nxt % 2

    def emit(i: int, end: int):
        pts, wid, closed = walk(i, end)
        if closed and not np.allclose(pts[0], pts[-1]):
            pts, wid = np.vstack([pts, pts[:1]]), np.concatenate([wid, wid[:1]])
        out.append(Line(pts, wid, lines[i].kind, lines[i].visible, closed or lines[i].closed))

    for i in range(n):                                   # chains with a free end start there
        if seen[i]:
            continue
        if partner[2 * i] < 0:
            emit(i, 0)
        elif partner[2 * i + 1] < 0:
            emit(i, 1)
    for i in range(n):                                   # what is left are loops
        if not seen[i]:
            emit(i, 0)
    return out


def sort_lines(lines: list[Line], start=(0.0, 0.0)) -> list[Line]:
    """Greedy nearest neighbour from ``start``: the next line is the one with
    an end nearest the pen, reversed when that is its last point (a closed
    line may start at either end). vpype's ``linesort``."""
    n = len(lines)
    if n < 2:
        return list(lines)
    from scipy.spatial import cKDTree
    ends = np.empty((2 * n, 2))
    for i, ln in enumerate(lines):
        ends[2 * i], ends[2 * i + 1] = ln.points[0], ln.points[-1]
    tree = cKDTree(ends)
    used = np.zeros(n, bool)
    pen = np.asarray(start, np.float64)
    out: list[Line] = []
    k = 8
    while len(out) < n:
        kk = min(k, 2 * n)
        _, idx = tree.query(pen, k=kk)
        idx = np.atleast_1d(idx)
        free = idx[~used[idx // 2]]
        if len(free) == 0:
            k = min(2 * k, 2 * n)
            if kk == 2 * n:
                break
            continue
        e = int(free[0])
        i = e // 2
        used[i] = True
        ln = lines[i]
        if e % 2 == 1:
            ln = Line(ln.points[::-1], ln.width[::-1], ln.kind, ln.visible, ln.closed)
        out.append(ln)
        pen = ln.points[-1]
        k = 8 if used.sum() < n - 8 else 2 * n
    return out


# -- the document ---------------------------------------------------------------
def _lines_of(strokes) -> list[Line]:
    out = []
    for st in strokes:
        vis = bool(st.visible[0]) if len(st.visible) else True
        out.append(Line(np.asarray(st.points, np.float64), np.asarray(st.width, np.float64), st.kind, vis,
                        bool(st.closed)))
    return [ln for ln in out if len(ln.points) > 0]


def _png_data_url(image) -> str:
    if isinstance(image, (bytes, bytearray)):
        data = bytes(image)
    else:
        arr = np.ascontiguousarray(np.asarray(image, np.uint8))
        if arr.ndim != 3 or arr.shape[2] not in (3, 4):
            raise ExportError(f"underlay: expected an (H, W, 3|4) uint8 image, got shape {arr.shape}")
        from ..image import png_bytes
        data = png_bytes(arr)
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def svg_text(strokes, size: tuple[int, int] | None = None, *, colors=(0.0, 0.0, 0.0), opacity: float = 1.0,
             hidden: str = "off", dash: tuple[float, float] = (6.0, 4.0), faint: float = 0.3,
             centerlines: bool = False, optimize: bool = False, merge_tolerance: float = 0.5,
             paper: str | None = None, margin: float = 10.0, underlay=None, background=None,
             title: str | None = None) -> tuple[str, SvgReport]:
    """The SVG text of ``strokes`` (a :class:`toonshade.lines.Strokes`, or any
    sequence of strokes with ``points``, ``width``, ``visible``, ``kind`` and
    ``closed``) and a :class:`SvgReport`. See the module's docstring.

    ``size``: the image (w, h) in output pixels (default ``strokes.size``).
    ``colors``: (r, g, b) 0..1 for every kind, or a dict kind -> (r, g, b)
    (``"default"`` for the rest), as ``lines.draw_strokes`` takes them.
    ``hidden``: ``"off"`` writes visible strokes only; ``"dashed"`` /
    ``"faint"`` also the hidden ones, in ``<g id="hidden">``. ``underlay``: an
    (H, W, 3|4) uint8 image (or PNG bytes) placed beneath the lines.
    ``background``: (r, g, b) of a rectangle behind everything (None: none)."""
    if size is None:
        size = getattr(strokes, "size", None)
        if size is None:
            raise ExportError("svg: the image size is needed (size=(w, h))")
    w, h = (int(v) for v in size)
    if w < 1 or h < 1:
        raise ExportError(f"svg: size {w}x{h}: width and height must be at least 1 pixel")
    if hidden not in HIDDEN_MODES:
        raise ExportError(f"svg: hidden = {hidden!r}: must be one of {', '.join(HIDDEN_MODES)}")
    width_attr, height_attr, box, _ = page_layout((w, h), paper, margin)

    def color_of(kind: str) -> str:
        if isinstance(colors, dict):
            return _color(colors.get(kind, colors.get("default", (0.0, 0.0, 0.0))))
        return _color(colors)

    lines = _lines_of(strokes)
    if hidden == "off":
        lines = [ln for ln in lines if ln.visible]
    groups: list[tuple[str, list[Line]]] = [("hidden", [ln for ln in lines if not ln.visible])]
    groups += [(gid, [ln for ln in lines if ln.visible and ln.kind == kind]) for kind, gid in GROUPS]
    # the travel of the strokes as the engine gives them, grouped (what is written without optimize)
    report = SvgReport(strokes_in=len(lines), travel_before=travel([ln for _, g in groups for ln in g]))
    if optimize:
        merged = []
        for gid, members in groups:
            # hidden lines of different kinds stay apart (they keep their colours)
            parts = [merge_lines([m for m in members if m.kind == kind], merge_tolerance) for kind, _ in GROUPS]
            merged.append((gid, [ln for part in parts for ln in part]))
        report.merged = len(lines) - sum(len(m) for _, m in merged)
        pen = (0.0, 0.0)
        groups = []
        for gid, members in merged:
            ordered = sort_lines(members, pen)
            if ordered:
                pen = tuple(ordered[-1].points[-1])
            groups.append((gid, ordered))
    report.travel_after = travel([ln for _, members in groups for ln in members])

    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" version="1.1" '
           f'width="{width_attr}" height="{height_attr}" viewBox="{_nums(box)}">']
    if title:
        out.append(f"<title>{_escape(title)}</title>")
    if background is not None:
        out.append(f'<rect id="background" x="0" y="0" width="{w}" height="{h}" fill="{_color(background)}"/>')
    if underlay is not None:
        out.append(f'<g id="underlay"><image x="0" y="0" width="{w}" height="{h}" '
                   f'preserveAspectRatio="none" href="{_png_data_url(underlay)}"/></g>')
    alpha = min(max(float(opacity), 0.0), 1.0)
    for gid, members in groups:
        if not members:
            continue
        g_alpha = alpha * (faint if gid == "hidden" and hidden == "faint" else 1.0)
        attrs = f' opacity="{_num(g_alpha)}"' if g_alpha < 1.0 else ""
        body = []
        for ln in members:
            col = color_of(ln.kind)
            dashed = gid == "hidden" and hidden == "dashed"
            wmin, wmax = float(ln.width.min()), float(ln.width.max())
            if dashed or centerlines or wmax - wmin < CONSTANT_WIDTH:
                wid = float(ln.width.mean()) if centerlines or dashed else wmax
                extra = ""
                if dashed:
                    cap = min(0.5 * wid, 0.5 * dash[0])
                    on = max(dash[0] - 2 * cap, 0.01)
                    extra = (f' stroke-dasharray="{_num(on)} {_num(dash[1] + 2 * cap)}"'
                             f' stroke-dashoffset="{_num(-cap)}"')
                body.append(f'<path d="{centerline_d(ln.points, ln.closed)}" fill="none" stroke="{col}" '
                            f'stroke-width="{_num(wid)}" stroke-linecap="round" stroke-linejoin="round"{extra}/>')
            else:
                d = outline_d(ln.points, ln.width)
                if not d:
                    continue
                report.outlines += 1
                body.append(f'<path d="{d}" fill="{col}" fill-rule="nonzero" stroke="none" '
                            f'stroke-linecap="round" stroke-linejoin="round"/>')
        if body:
            out.append(f'<g id="{gid}"{attrs}>')
            out.extend(body)
            out.append("</g>")
            report.groups[gid] = len(body)
            report.paths += len(body)
    out.append("</svg>\n")
    return "\n".join(out), report


def _escape(text: str) -> str:
    return str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def write_text_atomic(text: str, path) -> Path:
    """Write ``text`` (UTF-8) to a temporary file beside ``path`` and rename it
    into place; an OSError (full disk, no permission) is an ExportError naming ``path``."""
    path = Path(path)
    sweep_stale_parts(check_parent(path))
    data = text.encode("utf-8")
    return write_atomic(path, lambda f: f.write(data), ExportError, prefix=part_prefix(path), suffix=".part.svg")


def save_svg(strokes, path, size: tuple[int, int] | None = None, **options) -> Path:
    """Write ``strokes`` as an SVG file (atomically); returns the path. The
    options are :func:`svg_text`'s. ``save_svg(..., report=True)`` returns
    (path, :class:`SvgReport`)."""
    want_report = bool(options.pop("report", False))
    text, report = svg_text(strokes, size, **options)
    out = write_text_atomic(text, path)
    return (out, report) if want_report else out


def style_svg_options(style) -> dict:
    """:func:`svg_text` options that a style implies (``Style.svg_options``:
    its line colours, opacity and hidden mode, centre lines and ordering)."""
    return dict(style.svg_options())


# -- a folder of SVG frames (turntables) ----------------------------------------
def svg_frame_name(index: int) -> str:
    return f"frame_{index:05d}.svg"


class SvgDirWriter(PngDirWriter):
    """A turntable as a folder of numbered SVG files (``frame_00000.svg``, ...):
    the PNG-frame writer's hidden temporary folder, renamed when complete (a
    failure leaves nothing behind), with SVG text for frames."""

    writes_png = False

    def __init__(self, target):
        target = Path(target)
        if target.suffix and not target.is_dir():
            raise ExportError(f"{target}: SVG frames go into a folder (a name without a suffix)")
        super().__init__(target, fps=1)

    def _check_frame(self, frame) -> str:
        if not isinstance(frame, str):
            raise ExportError(f"frame {self.count}: expected SVG text, got {type(frame).__name__}")
        return frame

    def _encode(self, text: str) -> None:
        (self._temp / svg_frame_name(self.count)).write_text(text, encoding="utf-8")


__all__ = ["GROUPS", "HIDDEN_MODES", "PAPERS", "Line", "SvgReport", "centerline_d", "merge_lines",
           "outline_d", "page_layout", "parse_paper", "save_svg", "sort_lines", "style_svg_options", "svg_text",
           "travel", "write_text_atomic", "SvgDirWriter", "svg_frame_name"]
