"""Visibility against a depth pass: a cube's hidden edges, a sphere's whole
contour, one sphere hiding another; the rules the test follows."""
from __future__ import annotations

import numpy as np
import pytest

from toonshade import lines
from toonshade.lines import visibility
from toonshade.lines.features import camera_in_model, find_segments
from toonshade.lines.topology import CONTOUR, CREASE
from toonshade.mesh.mesh import Mesh

from .conftest import corner_view, front_view
from .meshes import cube, sphere

SIZE = (512, 512)


def _pieces(pv, mesh, model, view, proj, kinds=(CONTOUR, CREASE), ssaa=1, **kw):
    frame = lines.prepare(mesh, model, view, proj, SIZE)
    depth = pv.depth.render(mesh, frame.projector.mvp, (SIZE[0] * ssaa, SIZE[1] * ssaa))
    segs = find_segments(frame.topology, camera_in_model(frame.model_view), set(kinds))
    return visibility.classify(segs, frame.projector, depth, scale=ssaa, **kw), frame


@pytest.mark.parametrize("ssaa", [1, 2])
def test_cube_from_a_corner_nine_visible_three_hidden(preview, ssaa):
    m = cube()
    pieces, _ = _pieces(preview, m, *corner_view(), ssaa=ssaa)
    vis_edges = set(pieces.element[pieces.visible])
    hid_edges = set(pieces.element[~pieces.visible])
    assert len(vis_edges) == 9
    assert len(hid_edges) == 3 and not vis_edges & hid_edges        # no stub of a hidden edge shows
    t = lines.topology(m, 50.0)
    far = t.positions[t.edge_vertices[list(hid_edges)]]
    assert np.isclose(far, -0.5).all(axis=2).any(axis=1).all()      # the three at the far corner


def test_cube_strokes_hidden_flagged(preview):
    m = cube()
    model, view, proj = corner_view()
    s = lines.compute_strokes(m, model, view, proj, SIZE, ctx=preview.ctx, hidden="dashed", min_length=0)
    vis = s.stroke_visible
    assert vis.any() and (~vis).any()
    assert lines.compute_strokes(m, model, view, proj, SIZE, ctx=preview.ctx).stroke_visible.all()   # 'off'
    # visible strokes have as much length as the nine edges' projections
    frame = lines.prepare(m, model, view, proj, SIZE)
    t = frame.topology
    crease = t.static_edges
    q = frame.projector.pixels(frame.projector.clip(t.positions))[0]
    ev = t.edge_vertices[crease]
    length = np.sqrt(((q[ev[:, 0]] - q[ev[:, 1]]) ** 2).sum(axis=1))
    far = np.isclose(t.positions[ev], -0.5).all(axis=2).any(axis=1)
    assert s.lengths()[vis].sum() == pytest.approx(length[~far].sum(), rel=0.02)
    assert s.lengths()[~vis].sum() == pytest.approx(length[far].sum(), rel=0.05)


def test_contour_never_hidden_by_its_own_faces(preview):
    """A sphere before a wall: the contour's far side is the wall, not the
    background, and the faces beside it are nearer than it."""
    s = sphere(rings=24, segments=48)                # coarse: the trap is widest
    wall = np.array([[-4, -4, -2], [4, -4, -2], [4, 4, -2], [-4, 4, -2]], np.float32)
    m = Mesh(positions=np.concatenate([s.positions, wall]),
             indices=np.concatenate([s.indices, np.array([[0, 1, 2], [0, 2, 3]]) + s.vertex_count]))
    pieces, _ = _pieces(preview, m, *front_view(), kinds=(CONTOUR,))
    assert len(pieces) > 100 and pieces.visible.all()
    # the naive test (no neighbourhood, no bias) hides much of it: the rule matters
    naive, _ = _pieces(preview, m, *front_view(), kinds=(CONTOUR,), reach=0.0, max_tan=0.0,
                       min_run=0.0, jump=0.0)
    assert (~naive.visible).sum() > 0.2 * len(naive)


def test_sphere_behind_sphere_is_cut(preview):
    a = sphere(rings=24, segments=48)
    b = sphere(0.5, rings=24, segments=48)
    pos = np.concatenate([a.positions, b.positions + np.float32([0.6, 0.0, 1.5])])
    idx = np.concatenate([a.indices, b.indices + a.vertex_count])
    m = Mesh(positions=pos, indices=idx)
    s = lines.compute_strokes(m, *front_view(6.0), SIZE, ctx=preview.ctx, hidden="faint")
    vis = s.stroke_visible
    assert (~vis).any()                             # the far sphere's contour behind the near one
    front = lines.compute_strokes(m, *front_view(6.0), SIZE, ctx=preview.ctx)
    assert front.stroke_visible.all()
    # hidden points lie inside the near sphere's disc on screen
    model, view, proj = front_view(6.0)
    frame = lines.prepare(m, model, view, proj, SIZE)
    c = frame.projector.pixels(frame.projector.clip(np.array([[0.6, 0.0, 1.5]])))[0][0]
    hidden_pts = np.concatenate([st.points for st in s if not st.visible[0]])
    r_near = np.sqrt(((hidden_pts - c) ** 2).sum(axis=1))
    visible_pts = np.concatenate([st.points for st in s if st.visible[0]])
    assert r_near.max() < np.sqrt(((visible_pts - c) ** 2).sum(axis=1)).max()


def test_without_depth_all_visible():
    m = cube()
    model, view, proj = corner_view()
    s = lines.compute_strokes(m, model, view, proj, SIZE, hidden="faint")
    # no depth: only what lies between back faces counts as hidden
    assert s.stroke_visible.sum() >= 1
    hidden = [st for st in s if not st.visible[0]]
    assert all(np.isclose(st.model, -0.5).all(axis=1).any() for st in hidden)
