"""Feature lines of one frame, as segments on the mesh (vectorised numpy).

* **Occluding contours of the smooth surface** (Hertzmann & Zorin 2000):
  g = n . (p - c) at each corner from its smoothing fan's normal
  (:mod:`~toonshade.lines.topology`), c the camera centre in model space (g
  is the same in model, world and eye space: normals are covectors). In
  every triangle whose corners do not share a sign the zero set is one
  segment between the two crossed sides, found by linear interpolation.
  Inner contours (a fold behind itself) are found like outer ones; which
  parts show is :mod:`~toonshade.lines.visibility`'s business.
* **Contours along sharp edges** (whose two sides are shaded with different
  normals: flat-shaded parts, creases): g interpolated along the edge from
  each side's own normals; where the two sides' signs differ, one faces the
  camera and the other away, and that part of the edge is contour. With flat
  normals this is the face contour (front/back face boundary); on smooth
  parts it closes the gap the smooth contour leaves where it meets a crease.
* **Creases, boundaries, material borders**: the static edges of the
  topology. A static edge that is contour along its whole length this
  frame is drawn once, as a contour. Static edges whose faces all face away are flagged
  ``behind`` (the toon geometry pass culls back faces: on a closed mesh they
  are hidden, on an open one nothing is drawn there).

Every segment carries its ``kind``, the mesh element it came from
(``element``: the face of a smooth-contour segment, else the edge) and the
ids of its two end *nodes*, equal where segments meet on the mesh: welded
vertex ``v`` -> ``v``; the contour's crossing of a smooth edge ``e`` ->
``V + e``; its crossing of a sharp edge, per side (face ``f``, side ``k``)
-> ``V + E + 3f + k`` (the two sides' normals differ, so do their points).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .topology import CONTOUR, Topology

#: ``tan`` of a smooth-contour segment: the surface is seen edge-on there
EDGE_ON = 1e3

#: ``Segments.role``: where a segment lies. ``EXACT``: on the mesh's edges as
#: the polygons are rasterised (static edges, contours along sharp edges);
#: ``SMOOTH``: the interpolated contour, inside the polygons; ``FACE``: the
#: polygonal contour of smooth edges, drawn where the smooth one is not
#: (:func:`toonshade.lines.visibility.classify` states the rule); ``RIM``: the
#: polygonal contour along sharp and static edges, drawn only as the outline
#: (inside it those edges draw their own lines)
EXACT, SMOOTH, FACE, RIM = 0, 1, 2, 3


@dataclass(eq=False)
class Segments:
    """Line segments on the mesh, model space."""

    p0: np.ndarray          # (S, 3) float64
    p1: np.ndarray          # (S, 3)
    node0: np.ndarray       # (S,) int64
    node1: np.ndarray       # (S,) int64
    kind: np.ndarray        # (S,) int8, see topology.KINDS
    element: np.ndarray     # (S,) int64: face (smooth contour) or edge id
    tan: np.ndarray         # (S,) tan of the angle between the view ray and the surface normal
    behind: np.ndarray      # (S,) bool: on faces that all face away (hidden without a depth test)
    role: np.ndarray        # (S,) int8: EXACT, SMOOTH, FACE or RIM
    faces: np.ndarray       # (S, 2) the faces whose depth says whether an edge is seen (its faces
                            # towards the camera, :func:`seen_faces`); -1 for none (smooth contour)

    FIELDS = ("p0", "p1", "node0", "node1", "kind", "element", "tan", "behind", "role", "faces")

    def __len__(self) -> int:
        return len(self.kind)

    def take(self, index: np.ndarray) -> "Segments":
        return Segments(*(getattr(self, name).take(index, axis=0) for name in self.FIELDS))

    @staticmethod
    def concatenate(parts: list["Segments"]) -> "Segments":
        return Segments(*(np.concatenate([getattr(p, name) for p in parts]) for name in Segments.FIELDS))


def camera_in_model(model_view: np.ndarray) -> np.ndarray:
    """The camera centre (eye-space origin) in model coordinates."""
    return np.linalg.solve(np.asarray(model_view, np.float64), np.array([0.0, 0.0, 0.0, 1.0]))[:3]


def smooth_contours(topo: Topology, eye: np.ndarray, g_fan: np.ndarray | None = None) -> Segments:
    """The interpolated contour: one segment per triangle whose corners'
    g = n . (p - eye) do not all share a sign (g > 0 counts as positive)."""
    if g_fan is None:
        g_fan = topo.fan_d - topo.fan_normals @ eye
    pos = g_fan > 0
    fc0, fc1, fc2, fc_flat, corners_flat, edges_flat = _flat(topo)
    s0, s1, s2 = pos.take(fc0), pos.take(fc1), pos.take(fc2)     # (column-wise: reductions over
    mixed = (s0 != s1) | (s0 != s2)                               #  a length-3 axis are slow)
    if topo.solid is not None:
        mixed &= topo.solid                                       # no contour inside a degenerate face
    mixed = np.flatnonzero(mixed)
    if len(mixed) == 0:
        return _empty()
    a0, a1, a2 = s0.take(mixed), s1.take(mixed), s2.take(mixed)
    # side k joins corner k and k+1; exactly two sides change sign: the one
    # that does not is where corners k and k+1 agree
    k_same = np.where(a0 == a1, 0, np.where(a1 == a2, 1, 2))
    m3 = 3 * mixed
    nv, ne = topo.vertex_count, topo.edge_count
    # the crossed sides run from corner c1 to c2 and from c2 to c0 (flat, F*3)
    c1, c2 = m3 + (k_same + 1) % 3, m3 + (k_same + 2) % 3
    c0 = m3 + k_same
    g = [g_fan.take(fc_flat.take(c)) for c in (c0, c1, c2)]
    pts = [topo.positions.take(corners_flat.take(c), axis=0) for c in (c0, c1, c2)]

    def crossing(a, b, ia):
        t = g[a] / (g[a] - g[b])
        p = pts[a] + t[:, None] * (pts[b] - pts[a])
        edge = edges_flat.take(ia)
        node = np.where(topo.edge_smooth.take(edge), nv + edge, nv + ne + ia)
        return p, node

    p0, n0 = crossing(1, 2, c1)                                   # side k_same + 1
    p1, n1 = crossing(2, 0, c2)                                   # side k_same + 2
    m = len(mixed)
    return Segments(p0, p1, n0, n1, np.full(m, CONTOUR, np.int8), mixed.astype(np.int64),
                    np.full(m, EDGE_ON), np.zeros(m, bool), np.full(m, SMOOTH, np.int8), np.full((m, 2), -1, np.int64))


def _kept(topo: Topology, key, make):
    """``make()``, worked out once per topology (what does not depend on the
    view) and kept on it under ``key``."""
    cache = topo.__dict__.setdefault("_view_free", {})
    value = cache.get(key)
    if value is None:
        value = cache[key] = make()
    return value


def _flat(topo: Topology) -> tuple:
    """The corners' fans as three contiguous columns, and the fans, welded
    vertices and edges of the corners flat (face f's corner k at 3f + k)."""
    if topo.rest is not None:                  # a pose: the rest's corners, fans and edges
        return _flat(topo.rest)

    def make():
        fc = topo.fan_of_corner
        return (np.ascontiguousarray(fc[:, 0]), np.ascontiguousarray(fc[:, 1]), np.ascontiguousarray(fc[:, 2]),
                np.ascontiguousarray(fc).reshape(-1), np.ascontiguousarray(topo.corners).reshape(-1),
                np.ascontiguousarray(topo.face_edges).reshape(-1))
    return _kept(topo, "flat corners", make)


def sharp_contours(topo: Topology, g_fan: np.ndarray, eye: np.ndarray) -> Segments:
    """The contour along sharp edges: where the two sides' g, each linear
    along the edge from its own fans' normals, have opposite signs (one side
    faces the camera, the other away). With flat normals this is the face
    contour; its ends are the smooth contour's crossings of the edge (the
    same node ids), or the edge's vertices."""
    se = topo.sharp_edges
    if len(se) == 0:
        return _empty()
    ev0, ev1, half_a, half_b, q0, q1, se64 = _sharp_table(topo)
    g = g_fan.take(topo.sharp_fans)                               # (S, side, end)
    ga0, ga1, gb0, gb1 = g[:, 0, 0], g[:, 0, 1], g[:, 1, 0], g[:, 1, 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        ta = np.where((ga0 > 0) != (ga1 > 0), ga0 / (ga0 - ga1), 2.0)
        tb = np.where((gb0 > 0) != (gb1 > 0), gb0 / (gb0 - gb1), 2.0)
    k = len(se)
    # breakpoints 0 <= t1 <= t2 <= 1 with their nodes; 2.0 = no crossing on that side
    first_a = ta <= tb
    t1 = np.where(first_a, ta, tb)
    t2 = np.where(first_a, tb, ta)
    starts, ends = np.empty((k, 3)), np.empty((k, 3))
    nodes_a, nodes_b = np.empty((k, 3), np.int64), np.empty((k, 3), np.int64)
    starts[:, 0] = 0.0
    np.minimum(t1, 1.0, out=starts[:, 1])
    np.minimum(t2, 1.0, out=starts[:, 2])
    ends[:, :2] = starts[:, 1:]
    ends[:, 2] = 1.0
    nodes_a[:, 0] = ev0
    nodes_a[:, 1] = np.where(t1 > 1.0, ev1, np.where(first_a, half_a, half_b))
    nodes_a[:, 2] = np.where(t2 > 1.0, ev1, np.where(first_a, half_b, half_a))
    nodes_b[:, :2] = nodes_a[:, 1:]
    nodes_b[:, 2] = ev1
    mid = 0.5 * (starts + ends)
    sa = (ga0[:, None] + mid * (ga1 - ga0)[:, None]) > 0
    sb = (gb0[:, None] + mid * (gb1 - gb0)[:, None]) > 0
    at = np.flatnonzero((sa != sb) & (ends > starts))             # flat (edge, piece): 3 pieces an edge
    if len(at) == 0:
        return _empty()
    row = at // 3
    p0, p1 = q0.take(row, axis=0), q1.take(row, axis=0)
    ta_, tb_ = starts.reshape(-1).take(at), ends.reshape(-1).take(at)
    m = len(row)
    ef = topo.edge_faces.take(se64.take(row), axis=0)
    return Segments(p0 + ta_[:, None] * (p1 - p0), p0 + tb_[:, None] * (p1 - p0), nodes_a.reshape(-1).take(at),
                    nodes_b.reshape(-1).take(at), np.full(m, CONTOUR, np.int8), se64.take(row),
                    np.full(m, EDGE_ON), np.zeros(m, bool), np.zeros(m, np.int8),
                    seen_faces(topo, ef[:, 0], ef[:, 1], eye))


def _sharp_table(topo: Topology) -> tuple:
    """The view-independent part of :func:`sharp_contours`: the sharp edges'
    end vertices, the node ids of their sides' crossings, their end points and
    the edges as int64."""
    def make():
        se = topo.sharp_edges
        ev = topo.edge_vertices[se]
        base = topo.vertex_count + topo.edge_count
        return (np.ascontiguousarray(ev[:, 0], np.int64), np.ascontiguousarray(ev[:, 1], np.int64),
                topo.sharp_half[:, 0] + base, topo.sharp_half[:, 1] + base,
                topo.positions[ev[:, 0]], topo.positions[ev[:, 1]], se.astype(np.int64))
    return _kept(topo, "sharp edges", make)


def _static_table(topo: Topology, want: frozenset) -> tuple:
    """The view-independent part of :func:`static_lines` for the kinds in
    ``want``: the edges, their kinds, end vertices and points, and their
    faces' planes (-1 / zero where a face is missing)."""
    def make():
        wanted = np.zeros(int(max(want)) + 1, bool)                     # table lookups, not np.isin (sorts)
        wanted[list(want)] = True
        k = topo.static_kind.astype(np.int64)
        sel = wanted[k.clip(0, len(wanted) - 1)] & (k < len(wanted))
        edges, kind = topo.static_edges[sel], topo.static_kind[sel]
        v = topo.edge_vertices[edges]
        faces = topo.edge_faces[edges]                                  # (K, 2), -1 missing
        has = faces >= 0
        fc = faces.clip(0)
        p0, p1 = topo.positions[v[:, 0]], topo.positions[v[:, 1]]
        return edges, kind, v, p0, p1, has, topo.face_normals[fc], topo.face_d[fc], 0.5 * (p0 + p1)
    return _kept(topo, ("static edges", want), make)


def static_lines(topo: Topology, eye: np.ndarray, kinds: set[int], drop: np.ndarray | None = None) -> Segments:
    """The static edges (creases, boundaries, borders) of the kinds asked
    for, less the edges in ``drop`` (drawn as contours already)."""
    want = frozenset(kinds - {CONTOUR})
    if not want or len(topo.static_edges) == 0:
        return _empty()
    table = _static_table(topo, want)
    if drop is not None and len(drop) and len(table[0]):
        dropped = np.zeros(topo.edge_count, bool)
        dropped[drop] = True
        keep = np.flatnonzero(~dropped.take(table[0]))
        table = tuple(x.take(keep, axis=0) for x in table)
    edges, kind, v, p0, p1, has, normals, d, centre = table
    if len(edges) == 0:
        return _empty()
    # signed n . (p - eye) of each face's plane; < 0: faces the camera
    fg = d - normals @ eye
    front = (fg < 0) & has
    f0, f1 = front[:, 0], front[:, 1]
    mid = centre - eye
    dist = np.maximum(np.sqrt(np.einsum("ij,ij->i", mid, mid)), 1e-30)
    cos = np.maximum(np.where(f0, -fg[:, 0] / dist, 0.0), np.where(f1, -fg[:, 1] / dist, 0.0))
    cos = np.clip(cos, 1e-3, 1.0)
    tan = np.sqrt(1.0 - cos * cos) / cos
    behind = ~(f0 | f1)
    ef = topo.edge_faces.take(edges, axis=0)
    return Segments(p0, p1, v[:, 0].copy(), v[:, 1].copy(), kind, edges.astype(np.int64), tan, behind,
                    np.zeros(len(edges), np.int8), seen_faces(topo, ef[:, 0], ef[:, 1], eye, f0, f1))


def _face_table(topo: Topology) -> tuple:
    """The edges that can carry the polygonal contour :func:`face_contours`
    draws: two faces with an area, with their faces, ends and role (``RIM``
    where the edge is sharp or has a static kind, else ``FACE``); and the
    cracks (open edges on others), ``RIM`` whatever the view (one face given
    twice): where they make the outline, they are it."""
    rest = topo.rest
    if rest is not None and np.array_equal(topo.solid, rest.solid):     # a pose whose faces all keep an area
        e, f0, f1, v0, v1, _, _, role = _face_table(rest)
        return _kept(topo, "face contour edges", lambda: (e, f0, f1, v0, v1, topo.positions.take(v0, axis=0),
                                                          topo.positions.take(v1, axis=0), role))

    def make():
        ef = topo.edge_faces
        ok = (ef[:, 1] >= 0) & topo.solid.take(ef[:, 0].clip(0)) & topo.solid.take(ef[:, 1].clip(0))
        rim = ~topo.edge_smooth
        rim[topo.static_edges] = True
        cracks = topo.cracks if topo.cracks is not None else np.zeros(0, np.int64)
        rim[cracks] = True
        e = np.concatenate([np.flatnonzero(ok), cracks])
        f1 = np.where(ef[e, 1] >= 0, ef[e, 1], ef[e, 0])
        ev = topo.edge_vertices.take(e, axis=0)
        return (e, np.ascontiguousarray(ef[e, 0]), np.ascontiguousarray(f1), np.ascontiguousarray(ev[:, 0]),
                np.ascontiguousarray(ev[:, 1]), topo.positions.take(ev[:, 0], axis=0),
                topo.positions.take(ev[:, 1], axis=0), np.where(rim.take(e), RIM, FACE).astype(np.int8))
    return _kept(topo, "face contour edges", make)


def face_contours(topo: Topology, eye: np.ndarray) -> Segments:
    """The polygonal contour: the edges between a face that faces the
    camera and one that faces away (face normals), ``FACE`` on smooth edges,
    ``RIM`` on sharp and static ones. Exact for the polygons the depth buffer
    holds, so it is what the rasterised silhouette is made of; its nodes are
    the welded vertices."""
    e, f0, f1, v0, v1, p0, p1, role = _face_table(topo)
    if len(e) == 0:
        return _empty()
    front = (topo.face_d - topo.face_normals @ eye) < 0
    at = np.flatnonzero((front.take(f0) != front.take(f1)) | (f0 == f1))
    m = len(at)
    a, b = f0.take(at), f1.take(at)
    return Segments(p0.take(at, axis=0), p1.take(at, axis=0), v0.take(at), v1.take(at),
                    np.full(m, CONTOUR, np.int8), e.take(at).astype(np.int64), np.full(m, EDGE_ON),
                    np.zeros(m, bool), role.take(at), seen_faces(topo, a, b, eye, front.take(a), front.take(b)))


def seen_faces(topo: Topology, f0: np.ndarray, f1: np.ndarray, eye: np.ndarray,
               front0: np.ndarray | None = None, front1: np.ndarray | None = None) -> np.ndarray:
    """(S, 2): of the faces ``f0``, ``f1`` (-1: none) of each edge, those that
    face the camera (the one in both slots where only one does; -1 where
    neither does): an edge is seen where one of them is
    (:func:`toonshade.lines.visibility.sample`). The toon geometry pass culls
    back faces, so a face turned away holds no depth of its own."""
    f1 = np.where(f1 >= 0, f1, f0)
    if front0 is None or front1 is None:
        g = topo.face_d - topo.face_normals @ eye
        front0, front1 = g.take(f0) < 0, g.take(f1) < 0
    out = np.empty((len(f0), 2), np.int64)
    out[:, 0] = np.where(front0, f0, np.where(front1, f1, -1))
    out[:, 1] = np.where(front1, f1, np.where(front0, f0, -1))
    return out


def _edge_lengths(topo: Topology) -> np.ndarray:
    """(E,) model-space length of every edge."""
    def make():
        ev = topo.edge_vertices
        d = topo.positions[ev[:, 1]] - topo.positions[ev[:, 0]]
        dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
        return np.sqrt(dx * dx + dy * dy + dz * dz)
    return _kept(topo, "edge lengths", make)


def find_segments(topo: Topology, eye: np.ndarray, kinds: set[int]) -> Segments:
    """Every feature segment of the kinds asked for, seen from ``eye`` (model space)."""
    parts = []
    drop = None
    if CONTOUR in kinds:
        g_fan = topo.fan_d - topo.fan_normals @ eye
        parts.append(smooth_contours(topo, eye, g_fan))
        parts.append(face_contours(topo, eye))
        sharp = sharp_contours(topo, g_fan, eye)
        parts.append(sharp)
        if len(sharp):
            # a static edge that is contour from end to end is drawn once, as contour
            d = sharp.p1 - sharp.p0
            dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
            done = np.bincount(sharp.element, weights=np.sqrt(dx * dx + dy * dy + dz * dz),
                               minlength=topo.edge_count)
            on = np.flatnonzero(done > 0)
            drop = on[done.take(on) >= 0.999 * _edge_lengths(topo).take(on)]
    parts.append(static_lines(topo, eye, kinds, drop))
    return Segments.concatenate(parts)


def _empty() -> Segments:
    z3 = np.zeros((0, 3))
    zi = np.zeros(0, np.int64)
    return Segments(z3, z3, zi, zi, np.zeros(0, np.int8), zi, np.zeros(0), np.zeros(0, bool), np.zeros(0, np.int8),
                    np.zeros((0, 2), np.int64))
