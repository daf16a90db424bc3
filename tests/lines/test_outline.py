"""The outline against the background is always drawn (issue "Lines that
never break"): every pixel of the coverage mask's boundary has ink within
2 px, on every shared fixture, the shipped examples and generated coarse
meshes, in three views, in `plotter` (lines only) through the camera of
`diffuse`. Coarse meshes are the hard case: their smooth contour runs
inside the polygons, so only the polygonal contour closes the outline."""
from __future__ import annotations

import numpy as np
import pytest

import toonshade

from . import meshes, quality

SIZE = 512


@pytest.fixture(scope="module")
def renderer(preview):
    r = toonshade.Renderer(SIZE, SIZE, context=preview.ctx)
    yield r
    r.close()
    preview.ctx.__enter__()


def _closure(renderer, mesh, yaw, pitch):
    return quality.closure(renderer, mesh, yaw, pitch)[0]


def _check(renderer, mesh, label):
    for yaw, pitch in quality.OUTLINE_VIEWS.values():
        c = _closure(renderer, mesh, yaw, pitch)
        assert c["boundary"] > 200, (label, yaw, pitch, c)
        assert c["drawn"] >= 0.995 and c["gap"] <= 3, (label, yaw, pitch, c)


@pytest.mark.parametrize("name", list(meshes.COARSE))
def test_coarse_meshes_have_a_closed_outline(renderer, name):
    _check(renderer, meshes.coarse(name), name)


@pytest.mark.parametrize("name", ["spot", "teapot", "torus_knot"])
def test_examples_have_a_closed_outline(renderer, name):
    from toonshade import examples
    _check(renderer, examples.load(name), name)


@pytest.mark.parametrize("rel", quality.OUTLINE_FIXTURES)
def test_fixtures_have_a_closed_outline(renderer, rel):
    path = quality.SHARED / rel
    if not path.exists():
        pytest.skip(f"{rel}: ../shared/models is absent")
    _check(renderer, toonshade.load(path), rel)


def test_the_smooth_contour_alone_leaves_a_coarse_outline_open(renderer, monkeypatch):
    """The check bites: without the polygonal contour, the icosahedron's
    outline opens (its smooth contour is a circle inside the polygons)."""
    from toonshade.lines import features
    monkeypatch.setattr(features, "face_contours", lambda topo, eye: features._empty())
    mesh = meshes.coarse("icosahedron")
    c = _closure(renderer, mesh, 0.0, 0.0)
    assert c["drawn"] < 0.9 and c["gap"] > 50


def test_the_coarse_contour_follows_the_rendered_silhouette(renderer):
    """On a coarse mesh the drawn outline lies on the coverage boundary: the
    ink's centre within 1 px of it (the plotter's line is 1 px either side),
    not a smooth curve cutting inside the polygons."""
    from scipy import ndimage
    mesh = meshes.coarse("icosahedron")
    for yaw, pitch in quality.OUTLINE_VIEWS.values():
        cover = renderer.render(mesh, "diffuse", yaw=yaw, pitch=pitch, transparent=True)[..., 3] > 0
        strokes = renderer.strokes(mesh, "plotter", yaw=yaw, pitch=pitch)
        pts = np.concatenate([s.points for s in strokes])
        # distance of each stroke point to the silhouette (the boundary between covered and not)
        edge = cover ^ ndimage.binary_erosion(cover)
        dist = ndimage.distance_transform_edt(~edge)
        ij = np.clip(np.floor(pts[:, ::-1]).astype(int), 0, SIZE - 1)
        inner_free = ndimage.binary_erosion(cover, iterations=3)       # creases inside are fine; an outline is not
        on_outline = ~inner_free[ij[:, 0], ij[:, 1]]
        assert on_outline.mean() > 0.9
        assert np.percentile(dist[ij[on_outline, 0], ij[on_outline, 1]], 95) <= 1.5


def test_a_crack_on_the_outline_is_drawn(renderer):
    """A cylinder made of two open halves whose seam (unwelded, 1e-5 apart:
    a crack, no boundary) runs along the silhouette seen from the front:
    the crack is the outline there, so it is drawn."""
    from toonshade.mesh.mesh import Mesh
    whole = meshes.cylinder(12, caps=False)
    pos = whole.positions.astype(np.float64)
    idx = whole.indices.astype(np.int64)
    side = pos[idx].mean(axis=1)[:, 2] < 0                          # the back half's triangles
    extra = pos.copy()
    extra[:, 0] += 1e-5 * np.sign(extra[:, 0])                      # the back half on its own vertices
    idx[side] += len(pos)
    mesh = meshes.with_auto_normals(Mesh(positions=np.concatenate([pos, extra]).astype(np.float32),
                                         indices=idx.astype(np.uint32), normals_from_file=False))
    from toonshade.lines import topology
    assert len(topology(mesh, 50.0).cracks) > 0
    c = _closure(renderer, mesh, 0.0, 0.0)
    assert c["drawn"] >= 0.995 and c["gap"] <= 3, c
