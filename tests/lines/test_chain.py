"""Chaining: list ranking, joins on the mesh and across gaps, junctions, litter."""
from __future__ import annotations

import numpy as np
import pytest

from toonshade import lines
from toonshade.lines.chain import Polylines, chain, order_chains
from toonshade.lines.visibility import CUT_NODE, Pieces

from .conftest import corner_view, front_view
from .meshes import cube, sphere


def _pieces(q0, q1, node0, node1, kind=0, visible=True):
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    n = len(q0)
    z = np.zeros((n, 1))
    return Pieces(np.hstack([q0, z]), np.hstack([q1, z]), q0, q1, np.asarray(node0, np.int64),
                  np.asarray(node1, np.int64), np.full(n, kind, np.int8), np.arange(n, dtype=np.int64),
                  np.full(n, visible))


def test_order_chains_path_in_any_order_and_orientation():
    rng = np.random.default_rng(1)
    # a path of 7 items: item i joins nodes i and i+1, shuffled and some flipped
    perm = rng.permutation(7)
    flip = rng.random(7) < 0.5
    a, b = np.arange(7), np.arange(1, 8)
    n0 = np.where(flip, b, a)[perm]
    n1 = np.where(flip, a, b)[perm]
    p = _pieces(np.c_[n0, np.zeros(7)], np.c_[n1, np.zeros(7)], n0 + 100, n1 + 100)
    lines_ = chain(p, gap=0, min_length=0)
    assert len(lines_) == 1 and not lines_.closed[0]
    xs = lines_.q[:, 0]
    assert list(xs) == list(range(8)) or list(xs) == list(range(7, -1, -1))


@pytest.mark.parametrize("seed", range(4))
def test_order_chains_walk_and_pointer_jumping_agree(seed, monkeypatch):
    """The Python walk (small inputs) and the pointer jumping (large; its cycles cut by a
    walk or by ranking) give the same order, orientation, chain numbers and cycles:
    paths, cycles, self-loops, singletons."""
    from toonshade.lines import chain as chain_module
    rng = np.random.default_rng(seed)
    for _ in range(300):
        n = int(rng.integers(1, 90))
        ends = rng.permutation(2 * n)
        link = np.full(2 * n, -1, np.int64)
        k = int(rng.integers(0, n + 1))
        link[ends[0:2 * k:2]], link[ends[1:2 * k:2]] = ends[1:2 * k:2], ends[0:2 * k:2]
        monkeypatch.setattr(chain_module, "SMALL", 10 ** 9)
        walked = order_chains(link)
        monkeypatch.setattr(chain_module, "SMALL", 0)
        for cycles_walked in (10 ** 9, 0):                 # cycles cut by walking them, or by ranking
            monkeypatch.setattr(chain_module, "SMALL_CYCLES", cycles_walked)
            jumped = order_chains(link)
            for a, b in zip(walked, jumped):
                assert a.dtype == b.dtype and np.array_equal(a, b), (n, link, cycles_walked)


def test_end_grouping_sorts_as_a_stable_argsort_would():
    """_group_order's packed sort puts ends in the order of a stable argsort by (class, node),
    cut ends (ids from 2^60) after the mesh's nodes; ids past 32 bits take the argsort itself."""
    from toonshade.lines.chain import _group_order
    rng = np.random.default_rng(7)
    for top in (50, 1 << 20, 1 << 40):
        node = rng.integers(0, top, 3000).astype(np.int64)               # shared ids: groups
        cut = rng.random(3000) < 0.25
        node[cut] = CUT_NODE + 2 * np.arange(int(cut.sum()))
        cls = rng.integers(0, 8, 3000).astype(np.int64)
        want = np.argsort(node.astype(np.uint64) | (cls.astype(np.uint64) << np.uint64(61)), kind="stable")
        assert np.array_equal(_group_order(node, cls), want), top


def test_order_chains_cycle_and_singletons():
    # items 0-1-2 in a cycle, 3 alone
    link = np.array([5, 2, 1, 4, 3, 0, -1, -1])
    item, rev, ch, closed = order_chains(link)
    assert sorted(item) == [0, 1, 2, 3]
    assert ch.max() == 1
    assert list(closed) == [True, False]


def test_junction_pairs_straightest():
    # a plus sign: four arms from the centre node 0; two straight strokes result
    c = np.zeros((4, 2))
    arms = np.array([[10.0, 0], [-10, 0], [0, 10], [0, -10]]) + 50
    p = _pieces(c + 50, arms, [0, 0, 0, 0], [1, 2, 3, 4])
    out = chain(p, gap=0, min_length=0)
    assert len(out) == 2
    for i in range(2):
        pts = out.q[out.offsets[i]:out.offsets[i + 1]]
        d = pts[-1] - pts[0]
        assert np.isclose(np.abs(d).max(), 20.0) and np.isclose(np.abs(d).min(), 0.0)


def test_gap_join_and_min_length():
    # two collinear pieces 2 px apart (no shared node), and a 3 px speck far away
    q0 = [[0.0, 0.0], [22.0, 0.0], [100.0, 100.0]]
    q1 = [[20.0, 0.0], [40.0, 0.0], [103.0, 100.0]]
    nodes = CUT_NODE + np.arange(6)
    p = _pieces(q0, q1, nodes[::2], nodes[1::2])
    assert len(chain(p, gap=0.5, min_length=0)) == 3
    joined = chain(p, gap=3.0, min_length=0)
    assert len(joined) == 2
    assert sorted(np.round(joined.lengths(), 6)) == [3.0, 40.0]
    assert len(chain(p, gap=3.0, min_length=8.0)) == 1          # the speck is litter
    # a join that turns back on itself is refused
    p2 = _pieces([[0.0, 0.0], [18.0, 2.0]], [[20.0, 0.0], [0.0, 2.0]], nodes[:2], nodes[2:4])
    assert len(chain(p2, gap=3.0, min_length=0)) == 2


def test_dashes_of_one_line_join_across_three_gaps_when_straight():
    # three collinear dashes 7 px apart join at gap 3 (each heads straight at the next) ...
    q0 = [[0.0, 0.0], [27.0, 0.0], [54.0, 0.0]]
    q1 = [[20.0, 0.0], [47.0, 0.0], [74.0, 0.0]]
    nodes = CUT_NODE + np.arange(6)
    out = chain(_pieces(q0, q1, nodes[::2], nodes[1::2]), gap=3.0, min_length=0)
    assert len(out) == 1 and np.isclose(out.lengths()[0], 74.0)
    # ... but not across 10 px, nor when the next dash is offset sideways (not straight on)
    q0b, q1b = [[0.0, 0.0], [30.0, 0.0]], [[20.0, 0.0], [50.0, 0.0]]
    assert len(chain(_pieces(q0b, q1b, nodes[:2], nodes[2:4]), gap=3.0, min_length=0)) == 2
    q0c, q1c = [[0.0, 0.0], [26.0, 5.0]], [[20.0, 0.0], [46.0, 5.0]]
    assert len(chain(_pieces(q0c, q1c, nodes[:2], nodes[2:4]), gap=3.0, min_length=0)) == 2


def test_u_turn_spurs_are_trimmed_and_slits_kept():
    from toonshade.lines.chain import trim_spurs
    from toonshade.lines.measure import reversals
    # a line with a 6 px spur that goes out and back on itself
    spur = np.array([[0.0, 0.0], [20.0, 0.0], [26.0, 0.0], [20.2, 0.1], [40.0, 0.0]])
    p = _pieces(spur[:-1], spur[1:], CUT_NODE + np.arange(4), CUT_NODE + np.arange(1, 5))
    p.node0[1:] = p.node1[:-1]
    out = chain(p, gap=0, min_length=0)
    assert len(out) == 1 and len(reversals(out.q)) == 0
    assert np.isclose(out.q[:, 0].max(), 40.0)
    # a slit (the legs 3 px apart) is the outline of something thin: kept
    slit = Polylines(np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 3.0]]), np.zeros((3, 3)), np.array([0, 3]),
                     np.zeros(1, np.int8), np.ones(1, bool), np.zeros(1, np.int64), np.zeros(1, bool))
    assert len(trim_spurs(slit).q) == 3


def test_short_isolated_creases_are_dropped():
    from toonshade.lines.chain import CREASE_LENGTH
    from toonshade.lines.topology import CREASE
    q0, q1 = [[0.0, 0.0], [0.0, 50.0]], [[15.0, 0.0], [15.0, 50.0]]
    p = _pieces(q0, q1, CUT_NODE + np.array([0, 2]), CUT_NODE + np.array([1, 3]))
    assert 15.0 < CREASE_LENGTH * 8.0
    assert len(chain(p, gap=3.0, min_length=8.0)) == 2              # as contours both stay
    p.kind[:] = CREASE
    assert len(chain(p, gap=3.0, min_length=8.0)) == 0              # as isolated creases both go


def test_kinds_and_visibility_chain_apart():
    p = _pieces([[0.0, 0], [10, 0]], [[10.0, 0], [20, 0]], [0, 1], [1, 2])
    p.kind[1] = 1
    assert len(chain(p, gap=5, min_length=0)) == 2
    p = _pieces([[0.0, 0], [10, 0]], [[10.0, 0], [20, 0]], [0, 1], [1, 2])
    p.visible[1] = False
    assert len(chain(p, gap=5, min_length=0)) == 2


def test_sphere_contour_is_one_closed_stroke(preview):
    m = sphere(rings=48, segments=96)
    s = lines.compute_strokes(m, *front_view(), (512, 512), ctx=preview.ctx)
    assert len(s) == 1
    st = s[0]
    assert st.closed and st.kind == "contour" and st.visible.all()
    assert np.allclose(st.points[0], st.points[-1])
    radius = np.tan(np.arcsin(0.2)) / np.tan(np.radians(22.5)) * 256
    r = np.sqrt(((st.points - 256) ** 2).sum(axis=1))
    assert np.allclose(r, radius, atol=0.3)
    assert st.length == pytest.approx(2 * np.pi * radius, rel=0.01)


def test_min_length_drops_litter(preview):
    m = cube(0.04)                                    # a speck: a few pixels across
    model, view, proj = front_view()
    assert len(lines.compute_strokes(m, model, view, proj, (512, 512), ctx=preview.ctx, min_length=0)) >= 1
    assert len(lines.compute_strokes(m, model, view, proj, (512, 512), ctx=preview.ctx, min_length=20)) == 0


def test_cube_corner_view_chains(preview):
    s = lines.compute_strokes(cube(), *corner_view(), (512, 512), ctx=preview.ctx)
    kinds = sorted(st.kind for st in s)
    # the silhouette hexagon is one closed contour; the three inner creases meet at the
    # near corner: two chained straightest, one alone
    assert kinds == ["contour", "crease", "crease"]
    hexagon = [st for st in s if st.kind == "contour"][0]
    assert hexagon.closed and len(hexagon.points) == 7
