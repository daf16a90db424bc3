"""Topology: welding, edges, dihedral angles, static kinds, fans, the cache."""
from __future__ import annotations

import numpy as np

from toonshade.lines import topology
from toonshade.lines.topology import BORDER, BOUNDARY, CREASE

from toonshade.mesh.mesh import Mesh

from .meshes import cube, grid, sphere


def test_cube_welds_to_8_vertices_18_edges_12_creases():
    t = topology(cube(split=True), 50.0)
    assert t.vertex_count == 8
    assert t.edge_count == 18                       # 12 cube edges + 6 face diagonals
    assert t.kind_counts() == {"crease": 12, "boundary": 0, "border": 0}
    creases = t.static_edges[t.static_kind == CREASE]
    assert np.allclose(np.degrees(t.dihedral[creases]), 90.0)
    diagonals = np.setdiff1d(np.arange(t.edge_count), creases)
    assert np.allclose(t.dihedral[diagonals], 0.0, atol=1e-6)
    # flat shading: every cube edge separates two fans, the diagonals do not
    assert set(t.sharp_edges) == set(creases)
    assert len(t.fan_d) == 24                       # three fans at each corner


def test_crease_angle_decides():
    t = topology(cube(), 95.0)
    assert t.kind_counts()["crease"] == 0
    assert len(t.sharp_edges) == 0                  # smoothed across: one fan per corner
    assert len(t.fan_d) == 8


def test_grid_boundaries():
    t = topology(grid(8), 50.0)
    assert t.kind_counts() == {"crease": 0, "boundary": 32, "border": 0}
    b = t.static_edges[t.static_kind == BOUNDARY]
    assert (t.edge_faces[b, 1] == -1).all()
    v = t.positions[t.edge_vertices[b]]
    # every boundary edge lies on the square's rim
    on_rim = np.isclose(np.abs(v[..., 0]), 1.0).all(axis=1) | np.isclose(np.abs(v[..., 1]), 1.0).all(axis=1)
    assert on_rim.all()


def test_two_materials_border():
    t = topology(grid(8, material_split=True), 50.0)
    assert t.kind_counts() == {"crease": 0, "boundary": 32, "border": 8}
    b = t.static_edges[t.static_kind == BORDER]
    assert np.allclose(t.positions[t.edge_vertices[b]][..., 0], 0.0)      # the line x = 0


def test_sphere_seam_is_welded():
    m = sphere(rings=12, segments=24, split_seam=True)
    assert m.vertex_count == 13 * 25
    t = topology(m, 50.0)
    assert t.vertex_count == 11 * 24 + 2                # seam and poles joined
    assert t.kind_counts() == {"crease": 0, "boundary": 0, "border": 0}
    assert (t.edge_faces[:, 1] >= 0).all()
    assert t.edge_smooth.all()


def test_cache_per_mesh_and_geometry():
    m = sphere(rings=8, segments=16)
    a = topology(m, 50.0)
    assert topology(m, 50.0) is a
    assert topology(m, 60.0) is not a
    m.positions = m.positions * 2.0                 # a new array: recomputed
    b = topology(m, 50.0)
    assert b is not a
    assert np.isclose(np.abs(b.positions).max(), 2.0)


def _halves(left_n: int, right_n: int, gap: float) -> Mesh:
    """Two open grids side by side in the xy plane, not sharing vertices: the
    left one ``left_n`` squares high, the right one ``right_n`` (a T-junction
    where they differ), the right one moved ``gap`` along x (a crack)."""
    from toonshade.mesh.mesh import Mesh as _Mesh
    parts, idx, base = [], [], 0
    for n, x0 in ((left_n, -1.0), (right_n, 0.0 + gap)):
        xs = np.linspace(x0, x0 + 1.0, n + 1)
        ys = np.linspace(-1.0, 1.0, n + 1)
        x, y = np.meshgrid(xs, ys, indexing="xy")
        parts.append(np.stack([x, y, np.zeros_like(x)], -1).reshape(-1, 3))
        for i in range(n):
            for j in range(n):
                a = base + i * (n + 1) + j
                idx += [(a, a + 1, a + n + 2), (a, a + n + 2, a + n + 1)]
        base += (n + 1) ** 2
    return _Mesh(positions=np.concatenate(parts).astype(np.float32), indices=np.array(idx, np.uint32))


def _seam_boundaries(topo) -> int:
    """Boundary edges on the seam x = 0 (within 0.01)."""
    e = topo.static_edges[topo.static_kind == BOUNDARY]
    x = topo.positions[topo.edge_vertices[e]][:, :, 0]
    return int((np.abs(x) < 0.01).all(axis=1).sum())


def test_cracks_and_t_junctions_are_not_boundaries():
    # the same seam on both sides, unwelded and 1e-5 apart: a crack, no boundary on it
    t = topology(_halves(4, 4, 1e-5), 50.0)
    assert _seam_boundaries(t) == 0
    assert t.kind_counts()["boundary"] == 4 * 4 + 2 * 4 - 0        # the outer rim stays: 24 edges
    # a T-junction: 4 edges on one side of the seam, 2 long ones on the other
    t = topology(_halves(4, 2, 0.0), 50.0)
    assert _seam_boundaries(t) == 0
    assert t.kind_counts()["boundary"] == 4 + 4 + 2 + 2 + 4 + 2    # left 4+4+4, right 2+2+2, seams gone
    # a real slit, wider than the tolerance (1 % of the size): both sides are boundaries
    t = topology(_halves(4, 4, 0.03), 50.0)
    assert _seam_boundaries(t) == 4                                 # the left side's (the right one moved off)
    assert t.kind_counts()["boundary"] == 32


def test_crack_tolerance_is_tied_to_the_model_size():
    from toonshade.lines.topology import CRACK_TOLERANCE
    m = _halves(4, 4, 1e-5)
    m.positions *= 1000.0                                           # the same crack on a 1000x model: still a crack
    t = topology(m, 50.0)
    assert t.kind_counts()["boundary"] == 24
    assert 1e-5 < CRACK_TOLERANCE * np.sqrt(8) < 0.03


def test_a_seam_that_folds_stays_a_line():
    # the right half turned up by 90 degrees about the seam x = 0 (1e-5 apart): a fold, not a crack
    m = _halves(4, 4, 1e-5)
    right = m.positions[:, 0] > 1e-6
    x = m.positions[right, 0].copy()
    m.positions[right, 0] = 1e-5
    m.positions[right, 2] = x - 1e-5
    t = topology(m, 50.0)
    e = t.static_edges[t.static_kind == BOUNDARY]
    ends = t.positions[t.edge_vertices[e]]
    on_seam = (np.abs(ends[:, :, 0]) < 0.01).all(axis=1) & (np.abs(ends[:, :, 2]) < 0.01).all(axis=1)
    assert on_seam.sum() == 8                                       # both sides of the fold stay boundaries
    assert len(t.cracks) == 0
    # flat, the same seam is a crack, and one side of it stands for it on the outline
    t = topology(_halves(4, 4, 1e-5), 50.0)
    assert _seam_boundaries(t) == 0 and len(t.cracks) == 4
