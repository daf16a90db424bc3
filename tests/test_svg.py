"""SVG line art (issue "Vector line art"): `toonshade.save_svg`, `render -o X.svg`,
`turntable --format svg`, the plotter preset.

Every SVG a test writes is checked by :func:`svg_check.check_svg`: the
structure (groups by kind, one path per stroke with round caps, coordinates
to 0.01 px, no raster unless asked) and ``vpype read X.svg stat`` counting
the same number of paths. Rasterised in headless Chromium (tests/svg_raster.py)
the SVG draws the PNG's lines. Images for people go to tests/_artifacts/svg/.
"""
from __future__ import annotations

import base64
import errno
import io
import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import toonshade
from toonshade.cli import main
from toonshade.export.svg import (Line, centerline_d, merge_lines, page_layout, parse_paper, save_svg,
                                  sort_lines, style_svg_options, svg_text, travel)
from toonshade.export.base import ExportError
from toonshade.image import save_png
from toonshade.lines.strokes import Strokes
from toonshade.styles import apply_overrides, resolve_style

from conftest import ARTIFACTS, chromium_or_skip, shared_path
from svg_check import NS, centerline_points, check_svg, groups, paths
from lines.meshes import cube

MODELS = {"monkey": ("thesis", "monkey.json"), "bunny": ("classic", "bunny.ply"),
          "fandisk": ("classic", "fandisk.obj"), "duck": ("classic", "Duck.glb")}
SIZE = (512, 512)


def cli(*args):
    result = CliRunner().invoke(main, [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


@pytest.fixture(scope="module")
def raster():
    chromium_or_skip()
    from svg_raster import R73Unavailable, SvgRaster
    try:
        page = SvgRaster()
    except R73Unavailable as exc:
        pytest.skip(str(exc))
    yield page
    page.close()


@pytest.fixture(scope="module")
def out_dir():
    d = ARTIFACTS / "svg"
    d.mkdir(parents=True, exist_ok=True)
    return d


def make_strokes(polylines, widths, size=(200, 120), kinds=None, visible=None, closed=None) -> Strokes:
    """A Strokes of given polylines (output pixels) and per-point widths."""
    pts = [np.asarray(p, np.float64) for p in polylines]
    wid = [np.broadcast_to(np.asarray(w, np.float64), (len(p),)).copy() for p, w in zip(pts, widths)]
    m = len(pts)
    kinds = kinds or ["contour"] * m
    visible = visible if visible is not None else [True] * m
    closed = closed if closed is not None else [False] * m
    arc = [np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))]) for p in pts]
    n = sum(len(p) for p in pts)
    from toonshade.lines.topology import KINDS
    return Strokes(np.vstack(pts), np.concatenate(wid), np.repeat(visible, [len(p) for p in pts]),
                   np.concatenate(arc), np.zeros((n, 3)), np.zeros(n),
                   np.concatenate([[0], np.cumsum([len(p) for p in pts])]).astype(np.int64),
                   np.array([KINDS.index(k) for k in kinds], np.int8), np.zeros(m, np.uint32),
                   np.array(closed, bool), size)


# -- the writer ------------------------------------------------------------------------------------

def test_numbers_are_rounded_to_a_hundredth_in_their_shortest_form():
    d = centerline_d(np.array([[1.0, 2.004], [3.456, -0.0], [10.1, 7.0]]))
    assert d == "M1 2L3.46 0 10.1 7"
    assert centerline_d(np.array([[0, 0], [4, 0], [4, 4], [0, 0]]), closed=True) == "M0 0L4 0 4 4Z"


def test_save_svg_layout_groups_and_one_path_per_stroke(tmp_path):
    s = make_strokes([[(10, 10), (50, 10)], [(10, 30), (60, 40), (90, 30)], [(5, 90), (150, 90)],
                      [(20, 100), (30, 110)], [(100, 10), (180, 100)]],
                     [2.0, 3.0, 1.0, 1.5, 2.0], kinds=["contour", "crease", "boundary", "border", "contour"],
                     visible=[True, True, True, True, False])
    out = save_svg(s, tmp_path / "d.svg", colors={"default": (0, 0, 0), "crease": (1, 0, 0)})
    assert out == tmp_path / "d.svg"
    root = check_svg(out)
    assert (root.get("width"), root.get("height"), root.get("viewBox")) == ("200px", "120px", "0 0 200 120")
    g = groups(root)
    assert list(g) == ["contours", "creases", "borders", "boundaries"]        # no hidden group: hidden = off
    assert [len(paths(root, k)) for k in g] == [1, 1, 1, 1]
    crease = paths(root, "creases")[0]
    assert (crease.get("stroke"), crease.get("stroke-width"), crease.get("fill")) == ("#ff0000", "3", "none")
    assert crease.get("d") == "M10 30L60 40 90 30"
    assert list(tmp_path.iterdir()) == [out]                                   # no temporary left


def test_hidden_strokes_dashed_or_faint(tmp_path):
    s = make_strokes([[(10, 10), (150, 10)], [(10, 50), (150, 50)]], [2.0, 2.0], visible=[True, False])
    text, _ = svg_text(s, hidden="dashed")
    root = check_structure_text(tmp_path, text, "dashed.svg")
    hid = paths(root, "hidden")
    assert len(hid) == 1 and len(paths(root, "contours")) == 1
    # the ribbons' dashes (6 on, 4 off) with the round caps inside a dash: 4 + 2 x 1 px caps
    assert (hid[0].get("stroke-dasharray"), hid[0].get("stroke-dashoffset")) == ("4 6", "-1")
    text, _ = svg_text(s, hidden="faint", faint=0.25)
    root = check_structure_text(tmp_path, text, "faint.svg")
    assert groups(root)["hidden"].get("opacity") == "0.25" and paths(root, "hidden")[0].get("stroke-dasharray") is None
    text, _ = svg_text(s)
    assert "hidden" not in groups(check_structure_text(tmp_path, text, "off.svg"))


def check_structure_text(tmp_path, text, name):
    path = tmp_path / name
    path.write_text(text)
    return check_svg(path)


def test_paper_sizes_and_margins():
    # portrait image on A4: 210 x 297 mm, the image centred within 10 mm margins at the largest scale
    w, h, box, s = page_layout((400, 600), "A4", 10)
    assert (w, h) == ("210mm", "297mm")
    assert s == pytest.approx(min(190 / 400, 277 / 600))
    assert box[2] * s == pytest.approx(210) and box[3] * s == pytest.approx(297)
    assert -box[0] * s == pytest.approx((210 - 400 * s) / 2) and -box[1] * s == pytest.approx((297 - 600 * s) / 2)
    assert min(-box[0], -box[1]) * s == pytest.approx(10)                     # the limiting side touches the margin
    assert page_layout((600, 400), "a3", 0)[:2] == ("420mm", "297mm")          # landscape image: the page turns
    assert page_layout((600, 400), "300x200mm", 5)[:2] == ("300mm", "200mm")
    assert page_layout((600, 400), "100x200mm", 5)[:2] == ("100mm", "200mm")   # WxHmm is taken as given
    assert parse_paper("letter")[:2] == (215.9, 279.4)
    for bad in ("B5", "10x", "0x10mm", "A4x"):
        with pytest.raises(ExportError, match="paper"):
            parse_paper(bad)
    with pytest.raises(ExportError, match="margin"):
        page_layout((10, 10), "20x20mm", 10)


def test_constant_width_strokes_are_centre_lines_varying_ones_filled_outlines(tmp_path):
    s = make_strokes([[(10, 10), (100, 10)], [(10, 40), (60, 50), (110, 40)]],
                     [2.0, np.array([0.0, 4.0, 0.0])])
    text, rep = svg_text(s)
    root = check_structure_text(tmp_path, text, "mixed.svg")
    a, b = paths(root, "contours")
    assert a.get("fill") == "none" and a.get("stroke-width") == "2"
    assert b.get("stroke") == "none" and b.get("fill") == "#000000" and b.get("d").endswith("Z") and "A" in b.get("d")
    assert rep.outlines == 1
    text, rep = svg_text(s, centerlines=True)
    root = check_structure_text(tmp_path, text, "centre.svg")
    assert rep.outlines == 0 and paths(root)[1].get("stroke-width") == "1.33"   # the mean width


def test_outline_is_the_ribbon_shape(tmp_path, raster, out_dir):
    """Filled outlines of strokes whose width varies (sharp turns both ways,
    taper to 0, a closed loop, a wide stroke with short segments) rasterised
    by Chromium cover what the GL ribbons cover: no holes where the ribbon's
    core is solid, and the same lines within a pixel."""
    from svg_raster import line_mask, tolerant_iou
    from toonshade.lines.preview import LinePreview
    zig = np.array([(20, 40), (60, 20), (70, 60), (90, 22), (95, 64), (140, 30), (130, 34), (185, 60)], float)
    t = np.linspace(0, 2 * np.pi, 60)
    loop = np.stack([150 + 30 * np.cos(t), 85 + 20 * np.sin(t)], axis=1)
    spiral_t = np.linspace(0, 5 * np.pi, 300)
    spiral = np.stack([55 + spiral_t * 2.2 * np.cos(spiral_t), 90 + spiral_t * 1.6 * np.sin(spiral_t)], axis=1)
    widths = [np.array([1, 8, 2, 6, 3, 7, 5, 1.0]), 3 + 2 * np.sin(3 * t), 0.5 + 2.5 * np.sin(spiral_t / 5) ** 2]
    widths[2][[0, -1]] = 0.0
    s = make_strokes([zig, loop, spiral], widths, size=(200, 120), closed=[False, True, False])
    text, rep = svg_text(s)
    assert rep.outlines == 3
    (tmp_path / "outline.svg").write_text(text)
    check_svg(tmp_path / "outline.svg")
    svg = raster.render(text, 200, 120)
    pv = LinePreview()
    try:
        ribbon = pv.render(None, (200, 120), strokes=s)
    finally:
        pv.release()
    save_png(np.concatenate([ribbon, svg], axis=1), out_dir / "outline_vs_ribbon.png")
    lum_svg = svg[..., :3].mean(axis=2)
    core = ribbon[..., :3].max(axis=2) < 8                # where the ribbon is solid ink
    assert core.sum() > 1000
    assert (lum_svg[core] > 128).sum() == 0, "a hole in the filled outline"
    iou = tolerant_iou(line_mask(svg), line_mask(ribbon))
    assert iou >= 0.97, iou


# -- merging and ordering ----------------------------------------------------------------------

def _line(*pts, kind="contour", visible=True):
    p = np.array(pts, float)
    return Line(p, np.ones(len(p)), kind, visible)


def test_merge_joins_ends_that_meet_within_one_kind():
    a = _line((0, 0), (10, 0))
    b = _line((20, 5), (10.2, 0))                 # its last point meets a's last: b is reversed onto a
    c = _line((20, 5), (30, 5))                   # meets b's first point
    d = _line((30, 5), (40, 5), kind="crease")    # another kind: stays apart
    out = merge_lines([a, b, c, d], tolerance=0.5)
    assert len(out) == 2
    merged = next(ln for ln in out if ln.kind == "contour")
    assert merged.points[[0, -1]].tolist() in ([[0, 0], [30, 5]], [[30, 5], [0, 0]])
    assert len(merged.points) == 6 - 1            # the shared point (20, 5) once; 10 and 10.2 both kept
    square = [_line((0, 0), (5, 0)), _line((5, 0), (5, 5)), _line((5, 5), (0, 5)), _line((0, 5), (0, 0))]
    ring = merge_lines(square)
    assert len(ring) == 1 and ring[0].closed and np.allclose(ring[0].points[0], ring[0].points[-1])


def test_sort_is_greedy_nearest_neighbour_with_reversal():
    lines = [_line((100, 0), (110, 0)), _line((12, 0), (2, 0)), _line((50, 0), (30, 0))]
    out = sort_lines(lines, start=(0, 0))
    assert [ln.points[0].tolist() for ln in out] == [[2, 0], [30, 0], [100, 0]]
    assert travel(out) == pytest.approx(18 + 50)
    assert travel(lines) == pytest.approx(98 + 48)


# -- from the renderer -------------------------------------------------------------------------------

def _mesh(name):
    folder, file = MODELS[name]
    return toonshade.load(shared_path("models", folder, file))


@pytest.mark.browser
@pytest.mark.parametrize("name", list(MODELS))
def test_svg_draws_the_png_lines(renderer, raster, out_dir, tmp_path, name):
    """The SVG rasterised at the PNG's size has the PNG's lines: IoU >= 0.9
    of the two line masks with a 1-pixel tolerance, ink and plotter."""
    from svg_raster import line_mask, tolerant_iou
    mesh = _mesh(name)
    for style_name in ("ink", "plotter"):
        style = resolve_style(style_name)
        png = renderer.render(mesh, style=style, size=SIZE)
        strokes = renderer.strokes(mesh, style=style, size=SIZE)
        path, rep = save_svg(strokes, tmp_path / f"{name}_{style_name}.svg", report=True, **style_svg_options(style))
        root = check_svg(path)
        assert len(paths(root)) == rep.paths > 5
        svg = raster.render(path.read_text(), *SIZE)
        save_png(np.concatenate([png, svg], axis=1), out_dir / f"{name}_{style_name}_png_svg.png")
        a, b = line_mask(svg), line_mask(png)
        iou = tolerant_iou(a, b)
        print(f"{name} {style_name}: IoU {iou:.3f} (exact {float((a & b).sum() / (a | b).sum()):.3f}), "
              f"{rep.paths} paths, travel {rep.travel_before:.0f} -> {rep.travel_after:.0f} px")
        assert iou >= 0.9, (name, style_name, iou)
        if name == "monkey" and style_name == "ink":       # the measure sees a missing group of lines
            less = strokes.select(np.array([k != 0 for k in strokes.kind]))
            svg_less = raster.render(svg_text(less, **style_svg_options(style))[0], *SIZE)
            assert tolerant_iou(line_mask(svg_less), b) < 0.9


def test_plotter_pen_travel_at_most_0_6_of_the_unordered(renderer, tmp_path):
    mesh = _mesh("monkey")
    style = resolve_style("plotter")
    strokes = renderer.strokes(mesh, style=style, size=(800, 700))
    opts = style_svg_options(style)
    assert opts["centerlines"] and opts["optimize"] and opts["hidden"] == "off"
    path, rep = save_svg(strokes, tmp_path / "plot.svg", report=True, **opts)
    root = check_svg(path)
    print(rep.travel_line())
    assert rep.travel_after <= 0.6 * rep.travel_before, rep.travel_line()
    assert all(p.get("fill") == "none" and p.get("stroke-width") == "1.5" for p in paths(root))
    # the written order is what the report says: sum the jumps between the paths as drawn
    pts = [centerline_points(p.get("d")) for p in paths(root)]
    jumps = sum(float(np.hypot(*(b[0] - a[-1]))) for a, b in zip(pts, pts[1:]))
    assert jumps == pytest.approx(rep.travel_after, abs=0.02 * len(pts))
    plain, rep0 = svg_text(strokes, **{**opts, "optimize": False})
    assert rep0.travel_after == pytest.approx(rep.travel_before)


def _cube_view(renderer, hidden):
    """Plotter strokes of a flat-shaded cube seen corner-on, and its 12 edges in output pixels
    with whether each is seen (one of its faces turned to the camera)."""
    mesh = cube(1.0)
    style = apply_overrides(resolve_style("plotter"), [f"lines.hidden={hidden}"])
    yaw, pitch = 45.0, math.degrees(math.atan(1 / math.sqrt(2)))
    strokes = renderer.strokes(mesh, style=style, size=SIZE, yaw=yaw, pitch=pitch, hidden=hidden != "off")
    model, view, proj = strokes.matrices
    corners = np.array([(x, y, z) for x in (-.5, .5) for y in (-.5, .5) for z in (-.5, .5)])
    edges = [(i, j) for i in range(8) for j in range(i + 1, 8) if np.abs(corners[i] - corners[j]).sum() == 1]
    eye = np.linalg.inv(view @ model) @ np.array([0, 0, 0, 1.0])
    clip = (proj @ view @ model @ np.c_[corners, np.ones(8)].T).T
    px = np.stack([(clip[:, 0] / clip[:, 3] + 1) / 2 * SIZE[0], (1 - clip[:, 1] / clip[:, 3]) / 2 * SIZE[1]], 1)
    seen = []
    for i, j in edges:
        axis_fixed = [k for k in range(3) if corners[i][k] == corners[j][k]]
        front = False
        for k in axis_fixed:                       # the two faces of the edge: normals along the fixed axes
            n = np.zeros(3)
            n[k] = np.sign(corners[i][k])
            centre = n * 0.5
            front |= float(n @ (eye[:3] - centre)) > 0
        seen.append(front)
    return style, strokes, [(px[i], px[j]) for i, j in edges], np.array(seen)


def _coverage(edge, polylines, tol=1.5, trim=4.0):
    """Share of the edge (its ends trimmed by ``trim`` px) within ``tol`` px of the polylines."""
    a, b = (np.asarray(v, float) for v in edge)
    length = float(np.hypot(*(b - a)))
    t = np.linspace(trim / length, 1 - trim / length, 80)
    samples = a + t[:, None] * (b - a)
    return float(np.mean(_near(samples, polylines, tol)))


def _near(samples, polylines, tol):
    near = np.zeros(len(samples), bool)
    for pl in polylines:
        for p, q in zip(pl[:-1], pl[1:]):
            d = q - p
            u = np.clip(((samples - p) @ d) / max(float(d @ d), 1e-12), 0, 1)
            near |= np.hypot(*(samples - (p + u[:, None] * d)).T) <= tol
    return near


def _samples(polylines, step=1.0):
    out = []
    for pl in polylines:
        for p, q in zip(pl[:-1], pl[1:]):
            n = max(int(np.hypot(*(q - p)) / step), 1)
            out.append(p + np.linspace(0, 1, n + 1)[:, None] * (q - p))
    return np.vstack(out) if out else np.zeros((0, 2))


@pytest.mark.parametrize("hidden", ["off", "dashed"])
def test_cube_corner_on_holds_exactly_the_nine_visible_edges(renderer, tmp_path, hidden):
    style, strokes, edges, seen = _cube_view(renderer, hidden)
    assert seen.sum() == 9                        # corner-on: three faces, nine edges seen, three hidden
    path = save_svg(strokes, tmp_path / f"cube_{hidden}.svg", **style_svg_options(style))
    root = check_svg(path)
    g = groups(root)
    visible = [centerline_points(p.get("d")) for k in ("contours", "creases", "borders", "boundaries")
               for p in paths(root, k)]
    cov = np.array([_coverage(e, visible) for e in edges])
    assert (cov[seen] >= 0.95).all(), cov
    assert (cov[~seen] <= 0.05).all(), cov
    far = [e for e, s in zip(edges, seen) if s]
    pts = _samples(visible)
    assert _near(pts, [np.array(e) for e in far], 1.5).all(), "a visible path away from the visible edges"
    if hidden == "off":
        assert "hidden" not in g
        return
    hid = paths(root, "hidden")
    assert hid and all(p.get("stroke-dasharray") for p in hid)
    hid_pts = [centerline_points(p.get("d")) for p in hid]
    hcov = np.array([_coverage(e, hid_pts) for e in edges])
    assert (hcov[~seen] >= 0.95).all() and (hcov[seen] <= 0.05).all(), hcov
    assert _near(_samples(hid_pts), [np.array(e) for e, s in zip(edges, seen) if not s], 1.5).all()


# -- the command line -----------------------------------------------------------------------------

def test_render_writes_svg_from_the_suffix_or_format(tmp_path):
    model = shared_path("models", "thesis", "monkey.json")
    out = tmp_path / "drawing.svg"
    code, stdout, err = cli("render", model, "-o", out, "--style", "ink", "--size", "320x280")
    assert (code, stdout.strip(), err) == (0, str(out), "")
    root = check_svg(out)
    assert (root.get("width"), root.get("height"), root.get("viewBox")) == ("320px", "280px", "0 0 320 280")
    # --format svg with a name of any suffix, and the default name
    code, stdout, _ = cli("render", model, "-o", tmp_path / "drawing.txt", "--format", "svg", "--size", "64x64")
    assert code == 0 and (tmp_path / "drawing.txt").read_text().startswith("<?xml")
    code, stdout, _ = CliRunner().invoke(main, ["render", str(model), "--format", "svg", "--size", "64x64"]), None, None
    assert code.exit_code == 0 and Path("monkey.svg").exists()
    Path("monkey.svg").unlink()


def test_render_plotter_reports_travel_and_paper(tmp_path):
    model = shared_path("models", "thesis", "monkey.json")
    out = tmp_path / "plot.svg"
    code, stdout, err = cli("render", model, "-o", out, "--style", "plotter", "--paper", "A4", "--margin", "15")
    assert code == 0, err
    m = re.fullmatch(rf"{re.escape(str(out))}: (\d+) strokes -> (\d+) paths \((\d+) merged\), pen travel "
                     rf"(\d+) px -> (\d+) px \((\d\.\d\d)x\)\n", err)
    assert m, err
    assert int(m.group(5)) <= 0.6 * int(m.group(4))
    root = check_svg(out)
    assert (root.get("width"), root.get("height")) == ("297mm", "210mm")     # the 800x700 image: landscape
    assert len(paths(root)) == int(m.group(2))
    assert all(p.get("fill") == "none" for p in paths(root))


def test_render_svg_underlay_embeds_the_tone_image(tmp_path, renderer):
    from PIL import Image
    out = tmp_path / "u.svg"
    code, _, err = cli("render", "--example", "spot", "-o", out, "--style", "cel", "--size", "96x80",
                       "--svg-underlay")
    assert code == 0, err
    root = check_svg(out)
    image = groups(root)["underlay"].find(f"{NS}image")
    href = image.get("href")
    assert href.startswith("data:image/png;base64,")
    tone = np.asarray(Image.open(io.BytesIO(base64.b64decode(href.split(",", 1)[1]))).convert("RGBA"))
    style = resolve_style("cel")
    expect = renderer.render(toonshade.examples.load("spot"), style=replace(style, lines=replace(style.lines, width=0.0)),
                             size=(96, 80))
    assert tone.shape == (80, 96, 4) and np.array_equal(tone, expect)
    assert paths(root)                              # and the lines above it


def test_render_svg_errors_are_one_line_exit_2(tmp_path, monkeypatch):
    code, _, err = cli("render", "--example", "spot", "-o", tmp_path / "x.png", "--paper", "A4")
    assert code == 2 and "--paper applies to SVG output" in err and err.count("\n") == 1
    code, _, err = cli("render", "--example", "spot", "-o", tmp_path / "x.svg", "--paper", "B5")
    assert code == 2 and "paper 'B5'" in err and err.count("\n") == 1
    code, _, err = cli("render", "--example", "spot", "-o", tmp_path / "x.jpg")
    assert code == 2 and "unknown image format '.jpg'" in err
    code, _, err = cli("render", "--example", "spot", "-o", tmp_path / "nowhere" / "x.svg", "--size", "32x32")
    assert (code, err) == (2, f"toonshade: cannot write {tmp_path / 'nowhere' / 'x.svg'}: directory "
                              f"{tmp_path / 'nowhere'} does not exist\n")
    import os
    real_fdopen = os.fdopen

    def full(fd, *a, **k):                          # every write: ENOSPC, like a full disk
        f = real_fdopen(fd, *a, **k)
        def write(_text):
            raise OSError(errno.ENOSPC, "No space left on device")
        f.write = write
        return f
    monkeypatch.setattr(os, "fdopen", full)          # (errors.write_atomic's file)
    out = tmp_path / "full.svg"
    code, _, err = cli("render", "--example", "spot", "-o", out, "--size", "32x32")
    assert (code, err) == (2, f"toonshade: cannot write {out}: No space left on device\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == []     # nothing half-written, no temporary left


def test_turntable_writes_one_svg_per_frame(tmp_path, renderer):
    out = tmp_path / "frames"
    code, stdout, err = cli("turntable", "--example", "spot", "--style", "ink", "--size", "160x120", "--frames", "3",
                            "-o", out, "--format", "svg")
    assert code == 0, err
    assert stdout.strip() == f"{out}: 3 SVG frames, 160x120"
    names = sorted(p.name for p in out.iterdir())
    assert names == ["frame_00000.svg", "frame_00001.svg", "frame_00002.svg"]
    mesh = toonshade.examples.load("spot")
    style = resolve_style("ink")
    for k, name in enumerate(names):
        check_svg(out / name)
        # frame k is the drawing of the strokes at the turntable's angle (one turn over 3 frames, sphere camera)
        strokes = renderer.strokes(mesh, style=style, size=(160, 120), yaw=120 * k, camera="sphere")
        text, rep = svg_text(strokes, **style_svg_options(style))
        assert (out / name).read_text() == text
    assert len({(out / n).read_text() for n in names}) == 3
    code, _, err = cli("turntable", "--example", "spot", "--frames", "2", "-o", out, "--format", "svg")
    assert code == 2 and "directory is not empty" in err
    code, _, err = cli("turntable", "--example", "spot", "--frames", "2", "-o", tmp_path / "spin.gif", "--format", "svg")
    assert code == 2 and "a folder" in err and not (tmp_path / "spin.gif").exists()


def test_styles_show_plotter_documents_it():
    code, stdout, _ = cli("styles")
    assert code == 0 and re.search(r"^plotter\s+pen plotter", stdout, re.M)
    code, stdout, _ = cli("styles", "--show", "plotter")
    assert code == 0
    assert "centre lines" in stdout and "pen travel" in stdout
    style = resolve_style("plotter")
    lines = style.lines
    assert (lines.method, lines.pressure, lines.wobble, lines.taper, lines.hidden) == ("mesh", 0.0, 0.0, 0.0, "off")
    assert style.tone.mode == "none" and style.hatching.layers == 0 and style.paper.grain == 0.0
    from toonshade.styles.toml import loads
    assert loads(stdout) == style                 # --show output loads back as the same style


def test_save_svg_is_exported():
    assert toonshade.save_svg is save_svg and "save_svg" in toonshade.__all__
