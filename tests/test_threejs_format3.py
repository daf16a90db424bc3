"""three.js JSON format 3: what each field of the file becomes on the Mesh."""
from __future__ import annotations

import io
import json

import numpy as np
import pytest

import toonshade
from conftest import shared_path
from threejs_models import make_model
from toonshade.mesh import facestream

SQUARE = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]          # counter-clockwise seen from +z


def corners(mesh, attr="positions"):
    return getattr(mesh, attr)[mesh.indices]


def test_quad_becomes_abd_then_bcd_with_flat_normals():
    mesh = toonshade.load({"vertices": SQUARE, "faces": [1, 0, 1, 2, 3]})
    np.testing.assert_array_equal(corners(mesh), np.array(SQUARE, np.float32).reshape(4, 3)[[[0, 1, 3], [1, 2, 3]]])
    np.testing.assert_array_equal(corners(mesh, "normals"), np.tile([0, 0, 1], (2, 3, 1)))
    assert mesh.indices.dtype == np.uint32 and mesh.positions.dtype == np.float32
    assert mesh.uv_layers == [] and mesh.colors is None
    assert mesh.material_ids.tolist() == [0, 0]
    assert mesh.source_format == "threejs3"


def test_scale_divides_positions():
    mesh = toonshade.load({"vertices": [2, 4, 6, 0, 0, 0, 2, 0, 0], "faces": [0, 0, 1, 2], "scale": 2})
    np.testing.assert_array_equal(mesh.bounds(), [[0, 0, 0], [1, 2, 3]])


def test_face_normal_bit_is_read_and_replaced_by_the_flat_normal():
    # r73's computeFaceNormals() overwrites the file's face normal
    mesh = toonshade.load({"vertices": SQUARE, "normals": [1, 0, 0], "faces": [17, 0, 1, 2, 3, 0]})
    np.testing.assert_array_equal(corners(mesh, "normals"), np.tile([0, 0, 1], (2, 3, 1)))


def test_vertex_normals_are_used_as_given_and_shared_vertices_welded():
    mesh = toonshade.load({"vertices": SQUARE, "normals": [0, 0, 2, 0, 1, 0],
                           "faces": [33, 0, 1, 2, 3, 0, 0, 0, 1]})
    assert mesh.vertex_count == 4                        # each position has one normal
    np.testing.assert_array_equal(corners(mesh, "normals")[1], [[0, 0, 2], [0, 0, 2], [0, 1, 0]])


def test_vertices_split_where_corners_differ():
    # the same vertex 0 with two different normals in two triangles
    mesh = toonshade.load({"vertices": SQUARE, "normals": [0, 0, 1, 1, 0, 0],
                           "faces": [32, 0, 1, 2, 0, 0, 0, 32, 0, 2, 3, 1, 0, 0]})
    assert mesh.vertex_count == 5
    np.testing.assert_array_equal(corners(mesh, "normals")[:, 0], [[0, 0, 1], [1, 0, 0]])
    assert mesh.extras["source_vertex"].tolist().count(0) == 2


def test_colours_face_vertex_then_face_then_white():
    model = {"vertices": SQUARE, "colors": [0xFF0000, 0x00FF00, 0x0000FF, 0x808080],
             "faces": [64, 0, 1, 2, 0,              # face colour red
                       192, 0, 2, 3, 3, 1, 2, 1,    # face colour grey, overridden by vertex colours
                       0, 1, 2, 3]}                 # neither: white
    mesh = toonshade.load(model)
    c = corners(mesh, "colors")
    np.testing.assert_array_equal(c[0], [[1, 0, 0]] * 3)
    np.testing.assert_array_equal(c[1], [[0, 1, 0], [0, 0, 1], [0, 1, 0]])
    np.testing.assert_array_equal(c[2], [[1, 1, 1]] * 3)
    grey = np.float32(128 / 255)
    assert toonshade.load({**model, "faces": [64, 0, 1, 2, 3]}).colors[0].tolist() == [grey] * 3


def test_uv_layers_skip_empty_ones_and_faces_without_uvs_get_zero():
    model = {"vertices": SQUARE, "uvs": [[0.5, 0.25, 1, 1], [0, 1], []],
             "faces": [8, 0, 1, 2, 1, 0, 1, 0, 0, 0,    # layer 0: uvs 1,0,1; layer 1: uv 0
                       0, 0, 2, 3]}
    mesh = toonshade.load(model)
    assert len(mesh.uv_layers) == 2
    np.testing.assert_array_equal(mesh.uv_layers[0][mesh.indices][0],
                                  [[1, 1], [0.5, 0.25], [1, 1]])
    np.testing.assert_array_equal(mesh.uv_layers[1][mesh.indices][0], [[0, 1]] * 3)
    np.testing.assert_array_equal(mesh.uv_layers[0][mesh.indices][1], [[0, 0]] * 3)
    # UV layers without any face using them give no UVs (r73: no uv attribute)
    assert toonshade.load({**model, "faces": [0, 0, 1, 2]}).uv_layers == []


def test_bit_2_face_uv_consumes_nothing():
    mesh = toonshade.load({"vertices": SQUARE, "uvs": [[0, 0]], "faces": [4, 0, 1, 2, 4, 0, 2, 3]})
    assert mesh.triangle_count == 2 and mesh.uv_layers == []


def test_materials_and_material_ids():
    model = {"vertices": SQUARE, "faces": [3, 0, 1, 2, 3, 1, 2, 0, 1, 2, 0],
             "materials": [{"DbgName": "skin", "DbgColor": 0xFF0000, "colorDiffuse": [0.5, 0.5, 0.25],
                            "shading": "Lambert"},
                           {"colorDiffuse": [0, 0, 1], "DbgColor": 0x00FF00}]}
    mesh = toonshade.load(model)
    assert mesh.material_ids.tolist() == [1, 1, 0]
    assert mesh.materials[0].name == "skin" and mesh.materials[0].color == (0.5, 0.5, 0.25)
    assert mesh.materials[0].extras["shading"] == "Lambert"
    assert mesh.materials[1].color == (0.0, 1.0, 0.0)     # the later key wins, as in r73


def test_skin_bones_animation_kept_per_vertex():
    mesh = toonshade.load(shared_path("models", "threejs", "simple.js"))
    raw = json.loads(shared_path("models", "threejs", "simple.js").read_text())
    src = mesh.extras["source_vertex"]
    assert mesh.extras["skin_indices"].shape == (mesh.vertex_count, 4)
    np.testing.assert_array_equal(mesh.extras["skin_weights"][:, :2],
                                  np.array(raw["skinWeights"], np.float32).reshape(-1, 2)[src])
    assert mesh.extras["bones"] == raw["bones"]
    assert len(mesh.extras["animations"]) == len(raw["animations"])
    assert mesh.extras["influencesPerVertex"] == raw.get("influencesPerVertex", 2)


def test_morph_targets_scaled_and_per_vertex():
    model = {"vertices": SQUARE, "scale": 2, "faces": [1, 0, 1, 2, 3],
             "morphTargets": [{"name": "up", "vertices": [v + 2 for v in SQUARE]}]}
    mesh = toonshade.load(model)
    target = mesh.extras["morph_targets"][0]
    assert target["name"] == "up"
    np.testing.assert_allclose(target["positions"], mesh.positions + 1)


def test_thesis_model():
    path = shared_path("models", "thesis", "monkey.json")
    mesh = toonshade.load(path)
    assert mesh.name == "SuzanneGeometry" and mesh.triangle_count == 11_700 * 2 + 800
    assert mesh.vertex_count == 12_207                         # one normal per position: nothing split
    raw = json.loads(path.read_text())
    np.testing.assert_allclose(mesh.positions, np.array(raw["vertices"]).reshape(-1, 3)[mesh.extras["source_vertex"]] / 1.5,
                               rtol=1e-6)
    assert np.isfinite(mesh.normals).all()


def test_every_source_kind_gives_the_same_mesh():
    path = shared_path("models", "threejs", "cube_fvc.js")
    data = path.read_bytes()
    meshes = [toonshade.load(path), toonshade.load(data), toonshade.load(io.BytesIO(data)),
              toonshade.load(json.loads(data))]
    for m in meshes[1:]:
        np.testing.assert_array_equal(m.positions[m.indices], meshes[0].positions[meshes[0].indices])
        np.testing.assert_array_equal(m.colors[m.indices], meshes[0].colors[meshes[0].indices])
    assert meshes[0].name == "cube_fvc"


def python_record_starts(faces, n_uv):
    starts, p = [], 0
    while p < len(faces):
        starts.append(p)
        p += facestream.record_layout(faces[p], n_uv).length
    return starts


@pytest.mark.parametrize("seed", range(4))
def test_record_starts_runs_and_doubling_agree_with_a_plain_walk(seed):
    rng = np.random.default_rng(seed)
    types = [int(t) for t in rng.integers(0, 256, 300)] if seed % 2 else [33] * 500 + [0] * 3 + [43] * 200
    model = make_model(seed, types, n_uv=2)
    faces = np.array(model["faces"], dtype=np.int64)
    expected = python_record_starts(model["faces"], 2)
    assert facestream.record_starts(faces, 2, "x").tolist() == expected
    assert facestream._starts_by_doubling(faces, 0, facestream.length_table(2), "x", "faces", 0).tolist() == expected


def test_crease_angle_option_smooths_and_keeps_sharp_edges():
    cube = toonshade.load(shared_path("models", "threejs", "cube_fvc.js"), normals="file")
    assert cube.vertex_count == 36                             # flat normals: every triangle its own corners
    sharp = toonshade.load(shared_path("models", "threejs", "cube_fvc.js"), crease_angle=30)
    np.testing.assert_allclose(sharp.normals[sharp.indices], cube.normals[cube.indices], atol=1e-6)
    smooth = toonshade.load(shared_path("models", "threejs", "cube_fvc.js"), crease_angle=180)
    corner_dirs = smooth.positions / np.linalg.norm(smooth.positions, axis=1, keepdims=True)
    assert ((smooth.normals * corner_dirs).sum(axis=1) > 0.9).all()      # area-weighted, so not exactly
    _, at = np.unique(smooth.positions.round(4), axis=0, return_inverse=True)
    for k in range(8):                                                    # one normal per cube corner
        group = smooth.normals[at.reshape(-1) == k]
        np.testing.assert_array_equal(group, np.broadcast_to(group[0], group.shape))
    np.testing.assert_array_equal(smooth.colors[smooth.indices], cube.colors[cube.indices])
    np.testing.assert_array_equal(smooth.positions[smooth.indices], cube.positions[cube.indices])


def test_crease_angle_welds_flat_split_vertices():
    model = {"vertices": SQUARE + [0.5, 0.5, 0.5], "faces": [0, 0, 1, 4, 0, 1, 2, 4, 0, 2, 3, 4, 0, 3, 0, 4]}
    flat = toonshade.load(model)
    assert flat.vertex_count == 12
    smooth = toonshade.load(model, crease_angle=120)
    assert smooth.vertex_count == 5
    apex = int(np.flatnonzero(smooth.positions[:, 2] == 0.5)[0])
    np.testing.assert_allclose(smooth.normals[apex], [0, 0, 1], atol=1e-6)
    with pytest.raises(toonshade.ModelError, match="crease_angle"):
        toonshade.load(model, crease_angle=-1)
