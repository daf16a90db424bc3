"""Topology: welding, edges, dihedral angles, static kinds, fans, the cache."""
from __future__ import annotations

import numpy as np

from toonshade.lines import topology
from toonshade.lines.topology import BORDER, BOUNDARY, CREASE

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
