"""The example models shipped inside the package."""
from __future__ import annotations

import numpy as np
import pytest

import toonshade
from toonshade import examples
from toonshade.examples import ExampleNotFound, generate


def test_names_and_paths_inside_the_package():
    assert examples.names() == ["spot", "teapot", "torus_knot"]
    package = examples.__file__.rsplit("/", 1)[0]
    for name in examples.names():
        path = examples.path(name)
        assert path.is_file() and str(path).startswith(package)
        assert path.stat().st_size < 1.5 * 2**20
        assert examples.info(name).licence


def test_no_gpl_model_is_shipped():
    files = [p.name.lower() for p in examples.path("spot").parent.iterdir()]
    assert not any("monkey" in f or "suzanne" in f for f in files)


def test_unknown_example_lists_the_known_ones():
    with pytest.raises(ExampleNotFound, match=r"no example model named 'cow' \(known: spot, teapot, torus_knot\)"):
        examples.load("cow")
    assert issubclass(ExampleNotFound, toonshade.ToonshadeError)


def test_spot_has_uvs_and_texture():
    mesh = examples.load("spot")
    assert mesh.name == "spot" and mesh.source_format == "obj"
    assert mesh.triangle_count == 5856 and mesh.uvs is not None
    texture = mesh.materials[0].texture
    assert texture.shape == (1024, 1024, 4) and texture[..., :3].std() > 10


def test_spot_faces_the_camera_with_smooth_normals():
    mesh = examples.load("spot")
    p = mesh.positions
    centre = (p.min(axis=0) + p.max(axis=0)) / 2
    horns = p[p[:, 1] > p[:, 1].max() - 0.15]
    assert horns[:, 2].mean() > centre[2] + 0.2        # the head is towards +Z, where cameras sit
    # smooth: the file's normals, not flat ones; vertices split only at UV seams
    assert mesh.vertex_count < 2 * len(np.unique(p, axis=0))
    corner = mesh.normals[mesh.indices[:, 0]]
    assert (np.einsum("ij,ij->i", corner, mesh.face_normals()) < 0.9999).mean() > 0.5
    assert np.einsum("ij,ij->i", mesh.normals[mesh.indices].mean(axis=1), mesh.face_normals()).min() > 0


def test_teapot_is_y_up_and_smooth_with_creases():
    mesh = examples.load("teapot")
    assert mesh.triangle_count == 894
    lo, hi = mesh.bounds()
    size = hi - lo
    # Y up: the teapot is wider (spout to handle, along x) than tall, and x/z are symmetric about 0
    assert size[0] == pytest.approx(2.0, abs=1e-4) and size[1] < size[0]
    assert abs(lo[2] + hi[2]) < 1e-3
    # welded: fewer vertices than corners, normals not all flat
    assert mesh.vertex_count < 3 * mesh.triangle_count
    corner = mesh.normals[mesh.indices[:, 0]]
    assert (np.einsum("ij,ij->i", corner, mesh.face_normals()) < 0.999).mean() > 0.3
    # the lid is on top: the highest vertices face up
    top = mesh.positions[:, 1] > hi[1] - 0.01
    assert mesh.normals[top, 1].mean() > 0.9


def test_torus_knot_normals_point_outward_and_match_generator():
    mesh = examples.load("torus_knot")
    assert mesh.attributes() == ["position", "normal", "uv"]
    # smooth normals agree with the faces around them and point the same way as the winding
    corner = mesh.normals[mesh.indices].mean(axis=1)
    corner /= np.linalg.norm(corner, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", corner, mesh.face_normals()).min() > 0.9
    positions, normals, uvs, tris = generate.torus_knot()
    assert mesh.triangle_count == len(tris)
    np.testing.assert_allclose(mesh.positions[mesh.indices], positions[tris], atol=1e-5)
    np.testing.assert_allclose(mesh.uvs[mesh.indices], uvs[tris], atol=1e-5)


def test_generator_output_is_what_is_committed(tmp_path, monkeypatch):
    monkeypatch.setattr(generate, "OUT", tmp_path)
    generate.main(["--classic", str(tmp_path / "absent")])        # only the generated model
    assert (tmp_path / "torus_knot.obj").read_text() == examples.path("torus_knot").read_text()


def test_load_passes_options(monkeypatch):
    seen = {}
    import importlib
    load_module = importlib.import_module("toonshade.mesh.load")
    real = load_module.load

    def spy(source, format=None, **kwargs):
        seen.update(kwargs)
        return real(source, format)
    monkeypatch.setattr(load_module, "load", spy)
    examples.load("teapot", crease_angle=45)
    assert seen == {"crease_angle": 45, "up": "y"}                  # (examples are Y up: load_options)


def test_examples_are_reachable_after_import_toonshade_alone():
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-c", "import toonshade; print(toonshade.examples.names())"],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "spot" in out.stdout
