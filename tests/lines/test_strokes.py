"""Strokes: the Strokes sequence, taper, pressure, wobble anchored to the model."""
from __future__ import annotations

import numpy as np
import pytest

from toonshade import lines
from toonshade.lines.preview import fit_matrices
from toonshade.lines.strokes import value_noise

from .conftest import corner_view, front_view
from .meshes import cube, sphere


def test_strokes_sequence(preview):
    s = lines.compute_strokes(cube(), *corner_view(), (512, 512), ctx=preview.ctx, hidden="faint")
    assert len(s) == len(list(s)) == len(s.offsets) - 1
    st = s[0]
    assert st.points.shape == (len(st.width), 2) and st.model.shape == (len(st.width), 3)
    assert st.kind in lines.KINDS and isinstance(st.seed, int)
    assert st.arc[0] == 0 and np.all(np.diff(st.arc) >= 0)
    assert s[-1].kind == s[len(s) - 1].kind
    vis = s.select(s.stroke_visible)
    assert len(vis) == int(s.stroke_visible.sum()) and vis.stroke_visible.all()
    with pytest.raises(IndexError):
        s[len(s)]


def test_taper_goes_to_zero_at_free_ends_only(preview):
    m = cube()
    s = lines.compute_strokes(m, *corner_view(), (512, 512), ctx=preview.ctx, taper=12.0, width=3.0)
    creases = [st for st in s if st.kind == "crease"]
    lone = min(creases, key=lambda st: st.length)    # the inner crease chained with none
    # its far end touches the silhouette, its near end the other creases: no free end, no taper
    assert lone.width.min() == pytest.approx(3.0)
    # a closed stroke has no ends
    g = sphere(rings=48, segments=96)
    st = lines.compute_strokes(g, *front_view(), (512, 512), taper=12.0, width=3.0)[0]
    assert st.closed and st.width.min() == pytest.approx(3.0)
    # an open line alone: both ends free
    from toonshade.lines.chain import Polylines
    from toonshade.lines.strokes import StrokeStyle, build
    q = np.c_[np.linspace(0, 100, 51), np.zeros(51)]
    pl = Polylines(q, np.c_[q, np.zeros(51)], np.array([0, 51]), np.zeros(1, np.int8), np.ones(1, bool),
                   np.zeros(1, np.int64), np.zeros(1, bool))
    out = build(pl, StrokeStyle(width=3.0, kind_widths=(1.0, 1.0, 1.0, 1.0), taper=12.0, pressure=0.0, wobble=0.0,
                               wobble_scale=40.0, seed=0), (128, 128), lambda p: p[:, :2].copy(), 1.0)[0]
    assert out.width[0] == pytest.approx(0.0) and out.width[-1] == pytest.approx(0.0)
    assert out.width[len(out.width) // 2] == pytest.approx(3.0)
    assert np.all(np.diff(out.width[:6]) > 0)


def test_pressure_thins_within_bounds():
    m = sphere(rings=48, segments=96)
    s = lines.compute_strokes(m, *front_view(), (512, 512), pressure=0.6, width=4.0, wobble_scale=20.0)
    w = s[0].width
    assert w.max() <= 4.0 + 1e-9 and w.min() >= 4.0 * 0.4 - 1e-9
    assert w.max() - w.min() > 1.0


def test_noise_is_smooth_and_seeded():
    p = np.random.default_rng(0).random((1000, 3)) * 10
    a, b = value_noise(p, 1), value_noise(p, 2)
    assert 0 <= a.min() and a.max() <= 1 and not np.allclose(a, b)
    assert np.allclose(value_noise(p, 1), a)
    assert np.abs(value_noise(p + 1e-4, 1) - a).max() < 1e-2


def test_wobble_stays_with_the_model_in_a_turntable(preview):
    """A surface point keeps its wobble offset in two frames that both see it."""
    m = cube()
    kw = dict(wobble=2.0, wobble_scale=30.0, min_length=0)
    frames = []
    for yaw in (28.6, 43.0):
        model, view, proj = fit_matrices(m, (512, 512), yaw, 23.0, camera="sphere")    # a turntable's camera
        frames.append(lines.compute_strokes(m, model, view, proj, (512, 512), ctx=preview.ctx, **kw))
    a, b = frames
    # points at the cube's corners are exact model points in both frames
    corners = np.array([[x, y, z] for x in (-.5, .5) for y in (-.5, .5) for z in (-.5, .5)])

    def offsets(s):
        out = {}
        for i, c in enumerate(corners):
            hit = np.isclose(s.model, c, atol=1e-9).all(axis=1)
            if hit.any():
                out[i] = s.wobble[hit]
        return out

    oa, ob = offsets(a), offsets(b)
    common = set(oa) & set(ob)
    assert len(common) >= 4
    for i in common:
        assert np.allclose(oa[i], oa[i][0]) and np.allclose(ob[i], oa[i][0])
    # and the wobble does vary along the lines, by up to the amplitude
    assert np.ptp(a.wobble) > 1.0 and np.abs(a.wobble).max() <= 2.0 + 1e-9
