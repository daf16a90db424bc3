"""Feature segments: the smooth contour of a sphere, contours along sharp edges, static edges."""
from __future__ import annotations

import numpy as np

from toonshade.lines import topology
from toonshade.lines.features import FACE, SMOOTH, camera_in_model, face_contours, find_segments
from toonshade.lines.topology import BOUNDARY, CONTOUR, CREASE

from .conftest import corner_view, front_view
from .meshes import cube, grid, sphere


def test_sphere_contour_is_the_tangent_circle():
    m = sphere(rings=48, segments=96)
    model, view, _ = front_view(5.0)
    eye = camera_in_model(view @ model)
    assert np.allclose(eye, (0, 0, 5))
    every = find_segments(topology(m, 50.0), eye, {CONTOUR})
    assert len(every) > 100 and (every.kind == CONTOUR).all()
    segs = every.take(np.flatnonzero(every.role == SMOOTH))
    pts = np.concatenate([segs.p0, segs.p1])
    # the contour of the unit sphere seen from distance 5 is the circle z = 1/5, radius sqrt(24)/5
    # (its points lie on the mesh's chords, so a little inside the sphere)
    assert np.allclose(pts[:, 2], 0.2, atol=0.01)
    r = np.sqrt(pts[:, 0] ** 2 + pts[:, 1] ** 2)
    assert np.allclose(r, np.sqrt(24) / 5, atol=0.01)
    # each crossing of a smooth edge is one node shared by two segments: a closed loop
    nodes, counts = np.unique(np.concatenate([segs.node0, segs.node1]), return_counts=True)
    assert (counts == 2).all()


def test_sphere_face_contour_is_the_polygons_front_back_boundary():
    m = sphere(rings=48, segments=96)
    topo = topology(m, 50.0)
    eye = np.array([0.0, 0.0, 5.0])
    segs = face_contours(topo, eye)
    assert len(segs) > 100 and (segs.role == FACE).all()
    # every segment is a whole mesh edge between a face towards the camera and one away from it
    faces = topo.edge_faces[segs.element]
    g = topo.face_d[faces] - np.einsum("ijk,k->ij", topo.face_normals[faces], eye)
    assert ((g[:, 0] < 0) != (g[:, 1] < 0)).all()
    ends = topo.positions[topo.edge_vertices[segs.element]]
    assert np.allclose(np.sort(np.stack([segs.p0, segs.p1], 1), 1), np.sort(ends, 1))
    # the nodes are welded vertices, each on two segments: closed loops on the mesh
    nodes, counts = np.unique(np.concatenate([segs.node0, segs.node1]), return_counts=True)
    assert nodes.max() < topo.vertex_count and (counts % 2 == 0).all()
    # it lies on the tangent circle within a chord's sagitta (z = 1/5)
    assert np.allclose(np.concatenate([segs.p0, segs.p1])[:, 2], 0.2, atol=0.05)


def test_cube_corner_view_contour_edges():
    m = cube()
    model, view, _ = corner_view()
    segs = find_segments(topology(m, 50.0), camera_in_model(view @ model), {CONTOUR, CREASE})
    contour = segs.kind == CONTOUR
    crease = segs.kind == CREASE
    # the six silhouette edges are contours (front and back face), drawn once: not also as creases
    assert len(np.unique(segs.element[contour])) == 6
    assert crease.sum() == 6
    assert not set(segs.element[contour]) & set(segs.element[crease])
    # of the six remaining creases, the three at the far corner lie between back faces
    assert segs.behind[crease].sum() == 3
    far = np.array([-0.5, -0.5, -0.5])
    at_far = np.isclose(segs.p0[crease], far).all(axis=1) | np.isclose(segs.p1[crease], far).all(axis=1)
    assert (segs.behind[crease] == at_far).all()


def test_kinds_can_be_switched_off():
    m = cube()
    model, view, _ = corner_view()
    eye = camera_in_model(view @ model)
    assert (find_segments(topology(m, 50.0), eye, {CREASE}).kind == CREASE).sum() == 12
    assert len(find_segments(topology(m, 50.0), eye, set())) == 0


def test_open_grid_boundary_segments():
    m = grid(4)
    model, view, _ = front_view(5.0)
    segs = find_segments(topology(m, 50.0), camera_in_model(view @ model), {CONTOUR, BOUNDARY})
    assert (segs.kind == BOUNDARY).sum() == 16
    assert not segs.behind.any()                    # seen from the front
    back = find_segments(topology(m, 50.0), np.array([0.0, 0.0, -5.0]), {BOUNDARY})
    assert back.behind.all()                        # seen from behind its one face is culled
