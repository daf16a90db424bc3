"""The line peer itself: three.js r187's OutlineEffect sees the camera toonshade used."""
from __future__ import annotations

import numpy as np
import pytest

from toonshade.camera import look_at, perspective
from toonshade.mesh import Mesh

outline_reference = pytest.importorskip("outline_reference")


@pytest.fixture(scope="module")
def reference():
    ref = outline_reference.open_or_skip()
    yield ref
    ref.close()


def _sphere(n=48):
    th, ph = np.meshgrid(np.linspace(0, np.pi, n), np.linspace(0, 2 * np.pi, 2 * n, endpoint=False), indexing="ij")
    p = np.stack([np.sin(th) * np.cos(ph), np.cos(th), np.sin(th) * np.sin(ph)], -1).reshape(-1, 3)
    i = np.arange(n * 2 * n).reshape(n, 2 * n)
    j = np.roll(i, -1, axis=1)
    a, b, c, d = i[:-1], j[:-1], j[1:], i[1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return Mesh(positions=p.astype(np.float32), indices=faces.astype(np.uint32), normals=p.astype(np.float32))


def test_outline_of_a_sphere_is_a_ring_where_our_camera_puts_its_contour(reference):
    size = 256
    view = look_at((0, 0, 5), (0, 0, 0))
    proj = perspective(30, 1.0, 1, 10)
    img = reference.render(_sphere(), np.eye(4), view, proj, size, size)
    mask = outline_reference.line_mask(img)
    assert reference.revision == "187"
    ys, xs = np.nonzero(mask)
    assert len(xs) > 100
    # the sphere's contour: radius 1 seen from distance 5 -> angular radius asin(1/5)
    expected = np.tan(np.arcsin(1 / 5)) / np.tan(np.radians(15)) * size / 2
    r = np.hypot(xs + 0.5 - size / 2, ys + 0.5 - size / 2)
    assert abs(np.median(r) - expected) < 3
    assert mask[size // 2, size // 2] == False          # noqa: E712 - the inside is white
    ours = np.zeros_like(mask)
    ours[ys, np.clip(xs + 2, 0, size - 1)] = True
    assert outline_reference.completeness(mask, ours, radius=2) == 1.0
    assert outline_reference.completeness(mask, np.roll(ours, 6, axis=1), radius=2) < 0.5
