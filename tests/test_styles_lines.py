"""Ink lines of toonshade's own styles (issue 6): width in output pixels,
no false depth edges, closed silhouettes, crease edges of a cube.

Line pixels are found by colour: the styles here draw a white flat model on
a red background with black lines, so darkness = line coverage.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage

from toonshade import Renderer
from toonshade.camera import Camera
from toonshade.mesh.mesh import Mesh
from toonshade.styles import apply_overrides, resolve_style

BACKGROUND = "#ff0000"


# -- meshes shared by the style tests ---------------------------------------------
def cube_mesh(rotation: np.ndarray | None = None) -> Mesh:
    """Unit cube centred at the origin, one normal per face (24 vertices)."""
    pos, nrm, idx = [], [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3)
            n[axis] = sign
            u = np.zeros(3)
            u[(axis + 1) % 3] = 1.0
            v = np.cross(n, u)
            base = len(pos)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                pos.append(0.5 * (n + a * u + b * v))
                nrm.append(n)
            idx += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    pos, nrm = np.array(pos, np.float32), np.array(nrm, np.float32)
    if rotation is not None:
        pos, nrm = pos @ rotation.T, nrm @ rotation.T
    return Mesh(positions=pos.astype(np.float32), indices=np.array(idx, np.uint32), normals=nrm.astype(np.float32))


def sphere_mesh(segments: int = 96, rings: int = 48) -> Mesh:
    """A smooth UV sphere of radius 1 (normals = positions)."""
    th = np.linspace(0, math.pi, rings + 1)
    ph = np.linspace(0, 2 * math.pi, segments + 1)
    t, p = np.meshgrid(th, ph, indexing="ij")
    pos = np.stack([np.sin(t) * np.cos(p), np.cos(t), -np.sin(t) * np.sin(p)], -1).reshape(-1, 3)
    idx = []
    w = segments + 1
    for i in range(rings):
        for j in range(segments):
            a, b, c, d = i * w + j, i * w + j + 1, (i + 1) * w + j + 1, (i + 1) * w + j
            idx += [(a, d, c), (a, c, b)]
    pos = pos.astype(np.float32)
    return Mesh(positions=pos, indices=np.array(idx, np.uint32), normals=pos.copy())


def plane_mesh(n: int = 16, size: float = 10.0) -> Mesh:
    """An n x n grid of quads in the xz plane, normal +y."""
    g = np.linspace(-size / 2, size / 2, n + 1)
    x, z = np.meshgrid(g, g, indexing="ij")
    pos = np.stack([x, np.zeros_like(x), z], -1).reshape(-1, 3).astype(np.float32)
    idx = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = i * (n + 1) + j, i * (n + 1) + j + 1, (i + 1) * (n + 1) + j + 1, (i + 1) * (n + 1) + j
            idx += [(a, b, c), (a, c, d)]
    nrm = np.tile(np.array([0, 1, 0], np.float32), (len(pos), 1))
    return Mesh(positions=pos, indices=np.array(idx, np.uint32), normals=nrm)


def line_style(*settings: str, base: str = "ink"):
    """White flat model, red background, opaque black lines, no paper or wobble."""
    style = resolve_style(base)
    return apply_overrides(style, ["tone.mode=flat", "color=#ffffff", f"background={BACKGROUND}",
                                   "lines.color=#000000", "lines.opacity=1", "lines.wobble=0",
                                   "lines.pressure=0", "lines.pencil=0", "paper.grain=0",
                                   "hatching.layers=0", *settings])


def model_mask(img: np.ndarray) -> np.ndarray:
    """Pixels that are not (nearly) pure background red."""
    r, g, b = (img[..., i].astype(int) for i in range(3))
    return ~((r > 200) & (g < 40) & (b < 40))


@pytest.fixture(scope="module")
def big_renderer():
    r = Renderer(512, 512)
    yield r
    r.close()


def silhouette_width(img: np.ndarray) -> float:
    """Mean measured width (px) of the lines on the left and right silhouettes of
    a face-on square: per row, the summed darkness in a window around the edge,
    where red background (g = 0 and r = 255) counts as no ink."""
    h, w = img.shape[:2]
    r = img[..., 0].astype(float) / 255
    g = img[..., 1].astype(float) / 255
    ink = 1.0 - np.maximum(r, g)          # black ink 1; white and red 0
    widths = []
    for y in range(int(h * 0.4), int(h * 0.6), max(1, h // 64)):
        row = ink[y]
        dark = np.nonzero(row > 0.25)[0]
        left, right = dark.min(), dark.max()
        for centre in (left, right):
            lo, hi = max(centre - 30, 0), min(centre + 31, w)
            seg = row[lo:hi]
            # only the run around this edge (the other edge is far away)
            widths.append(seg.sum())
    return float(np.mean(widths))


@pytest.mark.parametrize("method", ["mesh", "image"])
@pytest.mark.parametrize("width", [2, 3])
@pytest.mark.parametrize("size", [512, 2048])
def test_width_is_in_output_pixels(big_renderer, size, width, method):
    mesh = cube_mesh()
    cam = Camera(position=(0.0, 0.0, 3.0), near=0.5, far=10.0)
    style = line_style(f"lines.width={width}", "lines.creases=false", f"lines.method={method}")
    img = big_renderer.render(mesh, style=style, camera=cam, size=(size, size))
    measured = silhouette_width(img)
    assert abs(measured - width) <= 0.5, f"{method}: measured {measured:.2f} px at {size}x{size}"


@pytest.mark.parametrize("method", ["mesh", "image"])
def test_width_with_supersampling(big_renderer, method):
    cam = Camera(position=(0.0, 0.0, 3.0), near=0.5, far=10.0)
    img = big_renderer.render(cube_mesh(), style=line_style("lines.width=3", f"lines.method={method}"), camera=cam,
                              size=(512, 512), ssaa=2)
    assert 2.5 <= silhouette_width(img) <= 3.5


def test_mesh_lines_per_kind_width_and_colour(big_renderer):
    """lines.contour_width scales the outline; lines.contour_color colours it."""
    cam = Camera(position=(0.0, 0.0, 3.0), near=0.5, far=10.0)
    wide = big_renderer.render(cube_mesh(), style=line_style("lines.width=2", "lines.contour_width=2"),
                               camera=cam, size=(512, 512))
    assert abs(silhouette_width(wide) - 4.0) <= 0.5
    blue = big_renderer.render(cube_mesh(), style=line_style("lines.width=3", "lines.contour_color=#0000ff"),
                               camera=cam, size=(512, 512))
    core = blue[256, :, :3].astype(int)
    assert ((core[:, 2] == 255) & (core[:, 0] == 0) & (core[:, 1] == 0)).sum() >= 2


def test_scale_with_image(big_renderer):
    cam = Camera(position=(0.0, 0.0, 3.0), near=0.5, far=10.0)
    style = line_style("lines.width=3", "lines.scale_with_image=true")
    small = silhouette_width(big_renderer.render(cube_mesh(), style=style, camera=cam, size=(512, 512)))
    large = silhouette_width(big_renderer.render(cube_mesh(), style=style, camera=cam, size=(2048, 2048)))
    assert 2.5 <= small <= 3.5
    assert large / small == pytest.approx(4.0, rel=0.1), (small, large)


def test_width_zero_turns_lines_off(big_renderer):
    cam = Camera(position=(0.0, 0.0, 3.0), near=0.5, far=10.0)
    img = big_renderer.render(cube_mesh(), style=line_style("lines.width=0"), camera=cam, size=(256, 256))
    assert (img[..., :3].max(axis=2) > 200).all()      # only white and red: no ink


def test_no_false_depth_edges_on_a_grazing_plane(big_renderer, artifacts):
    """A large plane seen at 80 degrees from its normal: no line pixel inside it
    (the thesis's 8-bit depth Sobel drew stripes here)."""
    mesh = plane_mesh(n=24, size=10.0)
    angle = math.radians(80.0)
    eye = (0.0, 3.0 * math.cos(angle), 3.0 * math.sin(angle))
    cam = Camera(position=eye, target=(0.0, 0.0, 0.0), near=0.05, far=50.0)
    img = big_renderer.render(mesh, style=line_style("lines.width=2"), camera=cam, size=(512, 512))
    from toonshade.image import save_png
    save_png(img, artifacts / "styles_grazing_plane.png")
    mask = model_mask(img)
    assert mask.mean() > 0.2                         # the plane covers much of the view
    inside = ndimage.binary_erosion(mask, iterations=4)
    ink = 1.0 - img[..., 1].astype(float) / 255.0
    assert inside.sum() > 10000
    assert ink[inside].max() < 0.1, f"{(ink[inside] > 0.1).sum()} line pixels inside the plane"


@pytest.mark.parametrize("creases", [False, True])
def test_sphere_closed_silhouette_no_inner_lines(big_renderer, creases):
    img = big_renderer.render(sphere_mesh(), style=line_style("lines.width=2.5", f"lines.creases={str(creases).lower()}"),
                              size=(512, 512))
    mask = model_mask(img)
    ink = 1.0 - img[..., 1].astype(float) / 255.0
    line = (ink > 0.5) & mask
    inside = ndimage.binary_erosion(mask, iterations=5)
    assert inside.sum() > 50000
    assert not (ink[inside] > 0.1).any(), "inner lines on a smooth sphere"
    # closed: the white inside is cut off from the background by the line
    free = ~line
    labels, _ = ndimage.label(free)
    h, w = mask.shape
    assert labels[h // 2, w // 2] != labels[0, 0]
    # every boundary pixel of the model is ink
    boundary = mask & ~ndimage.binary_erosion(mask)
    assert ink[boundary].mean() > 0.5


def _rotation(yaw: float, pitch: float) -> np.ndarray:
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rx = np.array([[1, 0, 0], [0, cp, -sp], [0, sp, cp]])
    return rx @ ry


def _cube_edges_drawn(img: np.ndarray, rot: np.ndarray, cam: Camera) -> int:
    h, w = img.shape[:2]
    ink = 1.0 - img[..., 1].astype(float) / 255.0
    ink = ndimage.maximum_filter(ink, size=3)        # within a pixel of the edge
    mvp = cam.projection(w / h) @ cam.view
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]) @ rot.T
    clip = np.c_[corners, np.ones(8)] @ mvp.T
    px = np.c_[(clip[:, 0] / clip[:, 3] * 0.5 + 0.5) * w, (0.5 - clip[:, 1] / clip[:, 3] * 0.5) * h]
    drawn = 0
    for i in range(8):
        for j in range(i + 1, 8):
            if bin(i ^ j).count("1") != 1:           # corners differ in one coordinate: an edge
                continue
            ts = np.linspace(0.2, 0.8, 25)
            pts = px[i] + ts[:, None] * (px[j] - px[i])
            hits = ink[pts[:, 1].astype(int), pts[:, 0].astype(int)] > 0.5
            drawn += hits.mean() > 0.9
    return drawn


def test_cube_nine_visible_edges(big_renderer, artifacts):
    rot = _rotation(math.radians(35.0), math.radians(30.0))
    cam = Camera(position=(0.0, 0.0, 3.2), near=0.5, far=10.0)
    img = big_renderer.render(cube_mesh(rot), style=line_style("lines.width=2.5"), camera=cam, size=(512, 512))
    from toonshade.image import save_png
    save_png(img, artifacts / "styles_cube_edges.png")
    assert _cube_edges_drawn(img, rot, cam) == 9
    # without creases only the six silhouette edges remain
    img = big_renderer.render(cube_mesh(rot), style=line_style("lines.width=2.5", "lines.creases=false"),
                              camera=cam, size=(512, 512))
    assert _cube_edges_drawn(img, rot, cam) == 6


def test_material_borders(big_renderer):
    """Two materials on one flat plane: a line along their border only with lines.materials on."""
    from toonshade.mesh.mesh import Material
    mesh = plane_mesh(n=8, size=2.0)
    centres = mesh.positions[mesh.indices].mean(axis=1)
    mesh.material_ids = (centres[:, 0] > 0).astype(np.int32)
    mesh.materials = [Material("a", (1.0, 1.0, 1.0)), Material("b", (1.0, 1.0, 1.0))]
    cam = Camera(position=(0.0, 3.0, 0.01), near=0.5, far=10.0)
    style = line_style("lines.width=2").replace(color=None)
    on = big_renderer.render(mesh, style=style, camera=cam, size=(256, 256))
    off = big_renderer.render(mesh, style=apply_overrides(style, ["lines.materials=false"]), camera=cam,
                              size=(256, 256))
    ink_on = 1.0 - on[..., 1].astype(float) / 255.0
    ink_off = 1.0 - off[..., 1].astype(float) / 255.0
    mid = ink_on[96:160, 120:136]                    # the border runs down the middle (x = 0)
    assert mid.max(axis=1).min() > 0.9
    assert ink_off[96:160, 120:136].max() < 0.1
