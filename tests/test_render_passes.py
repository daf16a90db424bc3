"""The thesis style's passes, with exact expectations."""
import math

import numpy as np
import pytest

from toonshade import Mesh
from toonshade.camera import Camera
from toonshade.styles import Thesis

B = (0.0, 0.6, 0.5)
CAM = Camera(position=(0.0, 0.0, 5.0), near=1.0, far=10.0)


def quad(x0, x1, y0, y1, z):
    pos = [(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)]
    return pos, [(0, 1, 2), (0, 2, 3)]


def plane(z=0.0, size=20.0):
    pos, idx = quad(-size, size, -size, size, z)
    return Mesh(positions=pos, indices=idx, normals=[(0, 0, 1)] * 4)


def expected_tone(f):
    return [round(min(f * c, 1.0) * 255) for c in B]


@pytest.mark.parametrize("t,factor", [(-0.9, 0.5), (-0.61, 0.5), (-0.3, 0.7), (0.09, 0.7), (0.11, 1.0),
                                      (0.5, 1.0), (0.96, 1.0), (0.98, 3.0), (1.0, 3.0)])
def test_plane_facing_the_camera_gets_exactly_the_band_colour(renderer, t, factor):
    # the plane's view-space normal is (0, 0, 1); a light at angle acos(t) gives N.L = t
    light = (math.sqrt(max(0.0, 1 - t * t)), 0.0, t)
    img = renderer.render(plane(), style=Thesis(light=light), camera=CAM, size=(32, 32))
    inner = img[2:-2, 2:-2].reshape(-1, 4)
    assert (inner[:, :3] == expected_tone(factor)).all(), np.unique(inner, axis=0)
    assert (inner[:, 3] == 255).all()


def test_band_thresholds_and_factors_are_parameters(renderer):
    style = Thesis(light=(0.0, 0.0, 1.0), bands=(-0.5, 0.0, 1.5), factors=(0.1, 0.2, 0.4, 3.0))
    img = renderer.render(plane(), style=style, camera=CAM, size=(16, 16))
    assert (img[8, 8, :3] == expected_tone(0.4)).all()


def window_depth(distance, near=CAM.near, far=CAM.far):
    ndc = (far + near) / (far - near) - 2 * far * near / ((far - near) * distance)
    return 0.5 * ndc + 0.5


def distance_for(depth, near=CAM.near, far=CAM.far):
    ndc = 2 * depth - 1
    return 2 * far * near / ((far - near) * ((far + near) / (far - near) - ndc))


def step_mesh(step):
    """Left half at distance 4, right half `step` farther in window depth."""
    z_left = 5.0 - 4.0
    z_right = 5.0 - distance_for(window_depth(4.0) + step)
    p1, i1 = quad(-20, 0, -20, 20, z_left)
    p2, i2 = quad(0, 20, -20, 20, z_right)
    return Mesh(positions=p1 + p2, indices=i1 + [tuple(j + 4 for j in t) for t in i2], normals=[(0, 0, 1)] * 8)


@pytest.mark.parametrize("step,edge", [(0.0075, True), (0.0025, False), (0.0045, False), (0.0055, True)])
def test_depth_step_gives_edge_exactly_above_threshold(renderer, step, edge):
    # Sobel across a vertical step of height d gives t = 4d: 0.02 <=> d = 0.005
    style = Thesis(light=(0.0, 0.0, 1.0), depth_bits=24)
    img = renderer.render(step_mesh(step), style=style, camera=CAM, size=(32, 16))
    black = (img[:, :, :3] == 0).all(axis=2)
    if edge:
        cols = np.flatnonzero(black.all(axis=0))
        assert list(cols) == [15, 16]                  # the two columns beside the step, full height
        assert black.sum() == 2 * 16
    else:
        assert not black.any()


def test_eight_bit_depth_quantises_like_the_thesis_texture(renderer):
    # a step of 1.2 levels of 1/255 rounds to one level (t = 4/255 < 0.02) or two (8/255 > 0.02)
    style8 = Thesis(light=(0.0, 0.0, 1.0), depth_bits=8)
    d0 = window_depth(4.0)
    levels = d0 * 255
    # left depth at level k + 0.45 (rounds to k), right at k + 1.65 (rounds to k + 2)
    offset = (math.floor(levels) + 0.45 - levels) / 255
    step = 1.2 / 255
    z_l = 5.0 - distance_for(d0 + offset)
    z_r = 5.0 - distance_for(d0 + offset + step)
    p1, i1 = quad(-20, 0, -20, 20, z_l)
    p2, i2 = quad(0, 20, -20, 20, z_r)
    mesh = Mesh(positions=p1 + p2, indices=i1 + [tuple(j + 4 for j in t) for t in i2], normals=[(0, 0, 1)] * 8)
    img8 = renderer.render(mesh, style=style8, camera=CAM, size=(32, 16))
    img24 = renderer.render(mesh, style=Thesis(light=(0.0, 0.0, 1.0), depth_bits=24), camera=CAM, size=(32, 16))
    assert (img8[:, :, :3] == 0).all(axis=2).any()         # quantised: 2 levels = 7.8/255 > 0.02 -> edge
    assert not (img24[:, :, :3] == 0).all(axis=2).any()    # exact: 4 * 1.2/255 = 0.0188 < 0.02 -> none


def test_silhouette_against_background_is_an_edge(renderer):
    pos, idx = quad(-1, 1, -1, 1, 0.0)
    mesh = Mesh(positions=pos, indices=idx, normals=[(0, 0, 1)] * 4)
    img = renderer.render(mesh, style=Thesis(light=(0, 0, 1)), camera=CAM, size=(64, 64))
    black = (img[:, :, :3] == 0).all(axis=2)
    assert black[32, :].sum() == 4 and black[:, 32].sum() == 4      # 2 px on each side of the square
    assert (img[32, 32, :3] == expected_tone(3.0)).all()
    assert (img[0, 0, :3] == [0xEE, 0xEE, 0xFA]).all()


def test_ssaa_keeps_the_edges_of_the_output_size(renderer):
    """Supersampled, the Sobel neighbours are ssaa texels apart: the same
    edges as at 1x, anti-aliased, not edges of a third of the width."""
    pos, idx = quad(-1, 1, -1, 1, 0.0)
    mesh = Mesh(positions=pos, indices=idx, normals=[(0, 0, 1)] * 4)
    one = renderer.render(mesh, style=Thesis(light=(0, 0, 1)), camera=CAM, size=(64, 64))
    three = renderer.render(mesh, style=Thesis(light=(0, 0, 1)), camera=CAM, size=(64, 64), ssaa=3)
    dark = lambda img: (img[..., :3].astype(int).sum(axis=2) < 200).sum()
    assert abs(dark(three) - dark(one)) <= 0.25 * dark(one)
