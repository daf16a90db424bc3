"""Transformations and cameras against thesis.md section 1."""
import math

import numpy as np
import pytest

from toonshade import Mesh
from toonshade.camera import (THESIS_CAMERA, fit_camera, sphere_camera, frustum, look_at, model_matrix, normal_matrix,
                              orthographic, perspective, rotation_x, rotation_y, rotation_z, scale, translation)


def test_translation_matches_thesis():
    assert np.array_equal(translation(1, 2, 3), [[1, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]])


@pytest.mark.parametrize("a", [0.3, -1.2, math.pi / 2])
def test_rotations_match_thesis(a):
    c, s = math.cos(a), math.sin(a)
    assert np.allclose(rotation_x(a), [[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])
    assert np.allclose(rotation_y(a), [[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]])
    assert np.allclose(rotation_z(a), [[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def test_rotation_is_right_handed():
    # +90 degrees about z takes x to y, about x takes y to z, about y takes z to x
    assert np.allclose(rotation_z(math.pi / 2) @ [1, 0, 0, 1], [0, 1, 0, 1])
    assert np.allclose(rotation_x(math.pi / 2) @ [0, 1, 0, 1], [0, 0, 1, 1])
    assert np.allclose(rotation_y(math.pi / 2) @ [0, 0, 1, 1], [1, 0, 0, 1])


def test_scale_and_model_matrix_order():
    assert np.array_equal(scale(2, 3, 4), np.diag([2, 3, 4, 1]))
    m = model_matrix((1, 2, 3), (0.1, 0.2, 0.3), (2, 2, 2))
    expected = translation(1, 2, 3) @ rotation_x(0.1) @ rotation_y(0.2) @ rotation_z(0.3) @ scale(2)
    assert np.allclose(m, expected)


def test_frustum_matches_thesis_formula():
    l, r, b, t, n, f = -1.0, 2.0, -0.5, 1.5, 1.0, 100.0
    expected = [[2 * n / (r - l), 0, (r + l) / (r - l), 0], [0, 2 * n / (t - b), (t + b) / (t - b), 0],
                [0, 0, -(f + n) / (f - n), -2 * f * n / (f - n)], [0, 0, -1, 0]]
    assert np.allclose(frustum(l, r, b, t, n, f), expected)


def test_orthographic_matches_thesis_formula():
    l, r, b, t, n, f = -400.0, 400.0, -350.0, 350.0, 1.0, 10000.0
    expected = [[2 / (r - l), 0, 0, -(r + l) / (r - l)], [0, 2 / (t - b), 0, -(t + b) / (t - b)],
                [0, 0, -2 / (f - n), -(f + n) / (f - n)], [0, 0, 0, 1]]
    assert np.allclose(orthographic(l, r, b, t, n, f), expected)


def test_perspective_maps_near_and_far_to_depth_range():
    p = perspective(45.0, 800 / 700, 1.0, 10000.0)
    for dist, ndc in ((1.0, -1.0), (10000.0, 1.0)):
        clip = p @ [0, 0, -dist, 1]
        assert clip[2] / clip[3] == pytest.approx(ndc, abs=1e-9)
    # the top of the view at distance 1 is tan(22.5 degrees)
    top = p @ [0, math.tan(math.radians(22.5)), -1, 1]
    assert top[1] / top[3] == pytest.approx(1.0)


def test_thesis_camera_view():
    v = THESIS_CAMERA.view
    assert THESIS_CAMERA.fov == 45 and THESIS_CAMERA.near == 1 and THESIS_CAMERA.far == 10000
    assert np.allclose(v @ [0, 1, 2.5, 1], [0, 0, 0, 1])                 # the eye goes to the origin
    d = math.hypot(1, 2.5)
    assert np.allclose(v @ [0, 0, 0, 1], [0, 0, -d, 1])                  # the target straight ahead
    assert np.allclose(v[:3, :3] @ v[:3, :3].T, np.eye(3))               # rigid


def test_look_at_straight_down_does_not_fail():
    v = look_at((0, 5, 0), (0, 0, 0))
    assert np.allclose(v @ [0, 0, 0, 1], [0, 0, -5, 1])


def test_normal_matrix_keeps_normals_perpendicular_under_nonuniform_scale():
    mv = look_at((0, 1, 2.5), (0, 0, 0)) @ rotation_y(0.4) @ scale(3, 1, 0.5)
    tangent = np.array([1.0, -1.0, 0.0])
    normal = np.array([1.0, 1.0, 0.0])
    t2 = mv[:3, :3] @ tangent
    n2 = normal_matrix(mv) @ normal
    assert abs(np.dot(t2, n2)) < 1e-9


def test_sphere_camera_encloses_the_bounding_sphere():
    pos = np.array([[10, 20, 30], [14, 20, 30], [10, 26, 30], [10, 20, 35]], dtype=float)
    mesh = Mesh(positions=pos, indices=[[0, 1, 2], [0, 2, 3]])
    centre, radius = mesh.bounding_sphere()
    for aspect in (0.5, 1.0, 2.0):
        cam = sphere_camera(mesh, aspect)
        proj = cam.projection(aspect) @ cam.view
        extreme = []
        for axis in np.eye(3):
            for sign in (-1, 1):
                p = proj @ np.append(centre + sign * radius * axis, 1.0)
                extreme.append(np.abs(p[:3] / p[3]))
        extreme = np.array(extreme)
        assert extreme[:, :2].max() <= 1.0 and extreme[:, :2].max() > 0.8   # fills, never cut
        assert extreme[:, 2].max() <= 1.0                                     # inside near/far


def _ndc(cam, aspect, points):
    h = np.c_[points, np.ones(len(points))] @ (cam.projection(aspect) @ cam.view).T
    return h[:, :3] / h[:, 3:]


def test_frame_points_centres_the_projected_bounds_and_fills_the_limiting_side():
    from toonshade.camera import FIT_FILL, frame_points
    rng = np.random.default_rng(1)
    for shape in ([3, 1, 0.5], [0.1, 3, 0.5], [1, 1, 8]):
        pts = rng.normal(size=(500, 3)) * shape + [5, -2, 1]
        for aspect in (0.5, 1.0, 16 / 9):
            n = _ndc(frame_points(pts, aspect), aspect, pts)
            lo, hi = n.min(axis=0), n.max(axis=0)
            assert np.allclose((lo[:2] + hi[:2]) / 2, 0, atol=2e-3)          # centred
            assert abs(max(hi[0] - lo[0], hi[1] - lo[1]) / 2 - FIT_FILL) < 2e-3   # fills its share
            assert lo[2] > -1 and hi[2] < 1                                   # inside near / far


def test_frame_sphere_keeps_the_sphere_inside_its_share_whatever_turns_inside():
    from toonshade.camera import FIT_FILL, frame_sphere
    centre, radius = np.array([1.0, 2.0, 3.0]), 2.0
    for aspect in (0.5, 1.0, 2.0):
        cam = frame_sphere(centre, radius, aspect)
        dirs = np.random.default_rng(2).normal(size=(4000, 3))
        pts = centre + radius * dirs / np.linalg.norm(dirs, axis=1, keepdims=True)
        n = _ndc(cam, aspect, pts)
        extent = max(np.abs(n[:, 0]).max(), np.abs(n[:, 1]).max())
        assert FIT_FILL - 0.01 < extent <= FIT_FILL + 1e-6
        assert np.abs(n[:, 2]).max() < 1


def test_fit_camera_frames_the_turned_model():
    from toonshade.camera import FIT_FILL, rotation_y
    pos = np.array([[0, 0, 0], [8, 0, 0], [0, 1, 0], [0, 0, 1], [8, 1, 1]], dtype=float)
    mesh = Mesh(positions=pos, indices=[[0, 1, 2], [0, 2, 3], [1, 4, 2]])
    for yaw in (0.0, 0.7, 1.6):
        model = rotation_y(yaw)
        cam = fit_camera(mesh, 1.0, model)
        turned = pos @ model[:3, :3].T
        n = _ndc(cam, 1.0, turned)
        lo, hi = n.min(axis=0), n.max(axis=0)
        assert np.allclose((lo[:2] + hi[:2]) / 2, 0, atol=2e-3)
        assert abs(max(hi[0] - lo[0], hi[1] - lo[1]) / 2 - FIT_FILL) < 2e-3


def _bumpy_blob(n: int = 90, m: int = 70) -> Mesh:
    """A closed bumpy surface of n*m vertices (over HULL_MIN_POINTS), most of them inside its hull."""
    u = np.linspace(0, 2 * np.pi, n, endpoint=False)[:, None]
    v = np.linspace(0.02, np.pi - 0.02, m)[None, :]
    r = 1 + 0.15 * np.sin(5 * u) * np.sin(4 * v)
    pos = np.stack([r * np.sin(v) * np.cos(u), 1.3 * r * np.cos(v), r * np.sin(v) * np.sin(u)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n), np.arange(m - 1), indexing="ij")
    a, b, c, d = i * m + j, ((i + 1) % n) * m + j, ((i + 1) % n) * m + j + 1, i * m + j + 1
    tri = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)]).reshape(-1, 3)
    return Mesh(positions=pos.astype(np.float32), indices=tri.astype(np.uint32))


def test_the_hull_is_rented_first_and_frames_the_same():
    """hull_points hands out every used vertex HULL_RENT times, then the
    convex hull's vertices; cameras and screen bounds are the same numbers
    from either (the extremes are hull vertices)."""
    from toonshade.camera import frame_points, project, screen_bounds
    from toonshade.mesh.mesh import HULL_MIN_POINTS, HULL_RENT
    mesh = _bumpy_blob()
    used = mesh.positions.astype(np.float64)
    assert len(used) > HULL_MIN_POINTS
    sizes = [len(mesh.hull_points()) for _ in range(HULL_RENT + 2)]
    assert sizes[:HULL_RENT] == [len(used)] * HULL_RENT
    hull = mesh.hull_points()
    assert sizes[HULL_RENT:] == [len(hull)] * 2 and len(hull) < len(used) / 2
    assert {tuple(p) for p in hull} <= {tuple(p) for p in used}
    for az in range(0, 360, 45):
        for el in (-40, 0, 35):
            a, e = math.radians(az), math.radians(el)
            d = (math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a))
            cam = frame_points(used, 1.25, 45.0, d)
            assert frame_points(hull, 1.25, 45.0, d) == cam
            mvp = cam.projection(1.25) @ cam.view
            assert screen_bounds(project(hull, mvp), (500, 400), 2) == screen_bounds(project(used, mvp), (500, 400), 2)
    small = Mesh(positions=used[:300].astype(np.float32), indices=np.array([[0, 1, 2]], np.uint32))
    assert all(len(small.hull_points()) == 3 for _ in range(HULL_RENT + 2))      # few vertices: no hull ever


def test_a_still_of_a_large_mesh_imports_no_scipy(tmp_path):
    import subprocess
    import sys
    import trimesh
    mesh = _bumpy_blob()
    path = tmp_path / "blob.ply"
    trimesh.Trimesh(mesh.positions, mesh.indices, process=False).export(path, vertex_normal=False)
    code = ("import sys, toonshade; r = toonshade.Renderer(96, 96); m = toonshade.load(sys.argv[1]); "
            "img = r.render(m, style='cel'); print(int((img[..., :3] < 40).all(-1).sum() > 20), 'scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["1", "False"]
