"""Ribbons: exact core colour, width, joins counted once, dashes, round caps."""
from __future__ import annotations

import numpy as np
import pytest

from toonshade import lines
from toonshade.lines.strokes import Strokes


def _strokes(polys, widths, size=(200, 100), visible=True):
    pts = np.concatenate(polys).astype(float)
    off = np.concatenate([[0], np.cumsum([len(p) for p in polys])]).astype(np.int64)
    n, m = len(pts), len(polys)
    w = np.concatenate([np.full(len(p), wd, float) for p, wd in zip(polys, widths)])
    seg = np.sqrt(((pts[1:] - pts[:-1]) ** 2).sum(axis=1))
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    arc = cum - np.repeat(cum[off[:-1]], np.diff(off))
    return Strokes(pts, w, np.full(n, visible), arc, np.zeros((n, 3)), np.zeros(n), off, np.zeros(m, np.int8),
                   np.zeros(m, np.uint32), np.zeros(m, bool), size)


def _draw(pv, strokes, size=(200, 100), color=(0.0, 0.0, 0.0), **kw):
    tex = pv.ctx.texture(size, 4)
    fbo = pv.ctx.framebuffer(color_attachments=[tex])
    fbo.use()
    fbo.viewport = (0, 0, *size)
    fbo.clear(1.0, 1.0, 1.0, 1.0)
    lines.draw_strokes(pv.ctx, fbo, strokes, color, **kw)
    img = np.frombuffer(fbo.read(components=4), np.uint8).reshape(size[1], size[0], 4)[::-1]
    fbo.release()
    tex.release()
    return img[..., :3].astype(float) / 255.0


@pytest.mark.parametrize("width", [1.0, 2.0, 3.5])
def test_width_and_black_core(preview, width):
    img = _draw(preview, _strokes([np.array([[20.0, 50.3], [180.0, 50.3]])], [width]))
    ink = 1.0 - img[..., 0]
    column = ink[:, 60:140].sum(axis=0)             # coverage across the line
    assert np.allclose(column, width, atol=0.12)
    if width >= 2:
        assert img[50, 100].max() == 0.0            # the core is exactly the line colour


def test_joins_count_once(preview):
    # the same straight line as 160 one-pixel segments: no darker than as one segment
    xs = np.linspace(20, 180, 161)
    many = _strokes([np.c_[xs, np.full(161, 50.3)]], [2.0])
    one = _strokes([np.array([[20.0, 50.3], [180.0, 50.3]])], [2.0])
    a, b = _draw(preview, many), _draw(preview, one)
    assert np.abs(a - b).max() <= 2 / 255
    # translucent: a bent polyline shows no darker joints
    zig = _strokes([np.array([[20.0, 20.0], [60.0, 60.0], [100.0, 20.0], [140.0, 60.0]])], [6.0])
    c = _draw(preview, zig, opacity=0.5)
    core = c[np.abs(c[..., 0] - 0.5) < 0.25]
    assert core.min() >= 0.5 - 2 / 255              # nowhere covered twice


def test_round_caps_and_colour(preview):
    img = _draw(preview, _strokes([np.array([[50.0, 50.0], [150.0, 50.0]])], [10.0]), color=(1.0, 0.0, 0.0))
    assert np.allclose(img[50, 100], (1.0, 0.0, 0.0))
    assert img[50, 46].tolist() == [1.0, 0.0, 0.0]  # the cap reaches r beyond the end...
    assert img[50, 43].tolist() == [1.0, 1.0, 1.0]  # ...and no further
    assert img[46, 46].min() < 1.0 and img[42, 42].min() == 1.0   # round, not square


def test_hidden_modes(preview):
    s = _strokes([np.array([[10.0, 50.3], [190.0, 50.3]])], [2.0], visible=False)
    assert (_draw(preview, s) == 1.0).all()                         # off: hidden strokes not drawn
    faint = _draw(preview, s, hidden="faint")
    assert faint[50, 100, 0] == pytest.approx(0.7, abs=0.01)
    dashed = 1.0 - _draw(preview, s, hidden="dashed", dash=(6.0, 4.0))[50, 12:188, 0]
    on = dashed > 0.5
    assert 0.45 < on.mean() < 0.75                                 # 6 on, 4 off, round ends
    runs = np.flatnonzero(np.diff(on.astype(int)) != 0)
    assert len(runs) >= 30                                          # ~17 dashes
    with pytest.raises(ValueError):
        _draw(preview, s, hidden="dotted")


def test_supersampled_widths(preview):
    s = _strokes([np.array([[10.0, 25.3], [90.0, 25.3]])], [2.0], size=(100, 50))
    img = _draw(preview, s, size=(200, 100), scale=2.0)
    column = (1.0 - img[..., 0])[:, 60:140].sum(axis=0)
    assert np.allclose(column, 4.0, atol=0.15)                      # 2 output px = 4 target px


@pytest.mark.parametrize("kw", [{}, {"opacity": 0.5}, {"hidden": "dashed"}, {"hidden": "faint"},
                                {"scale": 2.0}])
def test_in_place_equals_coverage_texture(preview, kw):
    """opaque=True (coverage in the target's alpha, no depth buffer) draws the
    same pixels as the coverage-texture path: joins once, first stroke's colour."""
    polys = [np.array([[20.0, 20.0], [100.0, 60.0], [180.0, 25.0]]), np.array([[30.0, 80.0], [170.0, 15.0]]),
             np.array([[60.0, 90.0], [60.0, 10.0]])]
    st = _strokes(polys, [3.0, 2.0, 4.5])
    st.visible[-2:] = False
    colors = {"default": (0.8, 0.1, 0.2)}
    a = _draw(preview, st, color=colors, **kw)
    b = _draw(preview, st, color=colors, opaque=True, **kw)
    assert np.abs(a - b).max() <= 1.5 / 255
    assert (a < 0.99).any()


def test_depth_read_as_stored_equals_float(preview):
    """read_depth(dtype="u4") (the buffer's own unorm values) classifies as the float read does."""
    from toonshade.lines.preview import fit_matrices
    from .meshes import big_sphere
    mesh = big_sphere(20_000)
    size = (300, 240)
    model, view, proj = fit_matrices(mesh, size, 23.0, 11.5)
    frame = lines.prepare(mesh, model, view, proj, size)
    pv = preview
    pv.depth.render(mesh, frame.projector.mvp, size)
    fbo = pv.depth._fbo[3]
    box = (40, 30, 200, 180)
    d32, origin = lines.read_depth(fbo, viewport=box)
    u32, origin2 = lines.read_depth(fbo, viewport=box, dtype="u4")
    assert u32.dtype == np.uint32 and origin == origin2
    assert np.allclose(u32 / 4294967295.0, d32, atol=1e-6)
    a = frame.finish(d32, origin=origin)
    b = frame.finish(u32, origin=origin)
    assert len(a) == len(b) and np.allclose(a.points, b.points)
    # where the samples read, worked out before the depth (expect), is what finish would work out;
    # a window that turns out different from the one announced is worked out again
    for announced in (box, (0, 0, 300, 240), (41, 30, 200, 180)):
        again = lines.prepare(mesh, model, view, proj, size)
        again.expect(announced[:2], (announced[3], announced[2]), 1.0, "u4")
        c = again.finish(u32, origin=origin)
        assert len(c) == len(b) and np.array_equal(c.points, b.points) and np.array_equal(c.offsets, b.offsets)


def test_thin_leaves_out_only_points_on_straight_runs():
    """thin(): every other interior point of a straight run goes; a bend
    beyond the tolerance, a width change and the ends stay."""
    from toonshade.lines.ribbons import thin
    xs = np.linspace(0.0, 50.0, 11)
    straight = np.c_[xs, np.full(11, 5.0)]
    bent = straight.copy()
    bent[3, 1] += 0.5                                               # 0.5 px off the chord of its neighbours
    pts = np.concatenate([straight, bent])
    width = np.full(len(pts), 2.0)
    off = np.array([0, 11, 22])
    keep = thin(pts, width, off, tol=0.05)
    assert keep[[0, 10, 11, 21]].all()                               # the ends of both lines
    assert (~keep[1:10:2]).all() and keep[2:10:2].all()              # odd interior points of the straight run
    assert keep[11 + 3]                                              # the bent point
    wider = width.copy()
    wider[5] = 3.0                                                   # the ribbon's edge would move 0.5 px
    assert thin(pts, wider, off, tol=0.05)[5]


def test_quads_reach_past_joints_only_into_the_bend(preview, monkeypatch):
    """The cap room at joints (a quad reaches past a shared point only by
    sin(turn / 2) of its margin) draws the same pixels as full round caps
    at every segment end, bends, tapers and supersampling included."""
    from toonshade.lines import ribbons
    t = np.linspace(0.0, 5.0, 60)
    curve = np.c_[100 + 70 * np.cos(t), 50 + 35 * np.sin(1.7 * t)]
    zig = np.array([[20.0, 20.0], [40.0, 70.0], [60.0, 25.0], [65.0, 80.0], [120.0, 15.0]])
    st = _strokes([curve, zig], [3.0, 2.0])
    st.width[:20] = np.linspace(0.5, 3.0, 20)                       # a taper: radii grow, then stay
    for kw in ({}, {"opaque": True}, {"scale": 2.0}, {"hidden": "dashed"}):
        size = (400, 200) if "scale" in kw else (200, 100)
        a = _draw(preview, st, size=size, **kw)
        with monkeypatch.context() as m:
            m.setattr(ribbons, "_cap_room", lambda rec, a, b, dashed: np.ones((len(rec), 2), np.float32))
            b = _draw(preview, st, size=size, **kw)
        assert np.abs(a - b).max() <= 1 / 255, kw
        assert (a < 0.5).any()
