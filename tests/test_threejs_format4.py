"""three.js JSON format 4: BufferGeometry and Object JSON.

The Object JSON files come from three.js r73 itself (Object3D.toJSON of a
scene with nested transforms, a mirror and a hidden subtree, holding each
model as Geometry, BufferGeometry and indexed BufferGeometry); r73's
ObjectLoader reads them back, and toonshade must give the same world-space
triangles and normals.
"""
from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

import toonshade
from conftest import ROOT, node_or_skip, shared_path
from threejs_models import make_model

SCRIPT = ROOT / "tests" / "js" / "r73_load.js"


def buffer_doc(**data) -> dict:
    return {"metadata": {"version": 4.4, "type": "BufferGeometry"}, "uuid": "g", "type": "BufferGeometry",
            "data": data}


def attr(values, size, typ="Float32Array") -> dict:
    return {"itemSize": size, "type": typ, "array": list(values)}


QUAD = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]


@pytest.mark.node
def test_r73_exported_scenes_match_r73_object_loader(tmp_path):
    node = node_or_skip()
    models = [json.loads(shared_path("models", "threejs", f).read_text())
              for f in ("Suzanne.js", "cube_fvc.js", "LeePerrySmith.js", "simple.js")]
    models.append(make_model(7, list(range(256)), n_uv=1))
    src, dst = tmp_path / "in.json", tmp_path / "out.json"
    src.write_text(json.dumps([{"model": m} for m in models]))
    subprocess.run([node, str(SCRIPT), "--scene", str(src), str(dst)], check=True, timeout=300)
    for i, ref in enumerate(json.loads(dst.read_text())):
        assert "error" not in ref, ref.get("error")
        mesh = toonshade.load(ref["object_json"])
        assert mesh.source_format == "threejs4-object"
        assert mesh.triangle_count == ref["triangles"], i
        idx = mesh.indices.reshape(-1)
        ref_p = np.asarray(ref["position"]).reshape(-1, 3)
        scale = np.abs(ref_p).max()
        np.testing.assert_allclose(mesh.positions[idx], ref_p, atol=2e-6 * scale, rtol=0, err_msg=f"model {i}")
        np.testing.assert_allclose(mesh.normals[idx], np.asarray(ref["normal"]).reshape(-1, 3), atol=2e-5,
                                   err_msg=f"model {i}")
        names = [mesh.materials[m].name for m in mesh.material_ids]
        assert names == ref["material"], f"model {i}"
        assert mesh.face_normals().shape == (mesh.triangle_count, 3)


def test_buffer_geometry_indexed_with_groups_uv2_and_rgba_colours():
    doc = buffer_doc(
        attributes={
            "position": attr(QUAD, 3),
            "normal": attr([0, 0, 1] * 4, 3),
            "uv": attr([0, 0, 1, 0, 1, 1, 0, 1], 2),
            "uv2": attr([0.5] * 8, 2),
            "color": attr([1, 0, 0, 1] * 4, 4),
        },
        index={"type": "Uint16Array", "array": [0, 1, 2, 0, 2, 3]},
        groups=[{"start": 0, "count": 3, "materialIndex": 0}, {"start": 3, "count": 3, "materialIndex": 1}],
    )
    mesh = toonshade.load(doc)
    assert mesh.source_format == "threejs4-buffergeometry"
    assert mesh.indices.tolist() == [[0, 1, 2], [0, 2, 3]]
    assert mesh.material_ids.tolist() == [0, 1]
    assert len(mesh.uv_layers) == 2 and np.all(mesh.uv_layers[1] == 0.5)
    assert mesh.colors.tolist() == [[1, 0, 0]] * 4
    np.testing.assert_array_equal(mesh.normals, [[0, 0, 1]] * 4)


def test_buffer_geometry_without_index_or_normals_gets_flat_normals():
    doc = buffer_doc(attributes={"position": attr([0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 1, 0], 3)})
    mesh = toonshade.load(json.dumps(doc).encode())
    assert mesh.triangle_count == 2
    np.testing.assert_allclose(mesh.normals[mesh.indices[0]], [[0, 0, 1]] * 3)
    np.testing.assert_allclose(mesh.normals[mesh.indices[1]], [[-1, 0, 0]] * 3)   # (B-A) x (C-A)


def test_geometry_document_is_format3_under_data():
    model = make_model(3, [0, 1, 33], n_uv=0, empty_uv_layer=False)
    doc = {"metadata": {"version": 4.4, "type": "Geometry"}, "uuid": "x", "type": "Geometry", "data": model}
    mesh = toonshade.load(doc)
    assert mesh.source_format == "threejs4-geometry"
    direct = toonshade.load(model)
    np.testing.assert_array_equal(mesh.positions[mesh.indices], direct.positions[direct.indices])


def object_doc(children, geometry=None, materials=None) -> dict:
    geometry = geometry or buffer_doc(attributes={"position": attr(QUAD, 3), "normal": attr([0, 0, 1] * 4, 3)},
                                      index={"type": "Uint32Array", "array": [0, 1, 2, 0, 2, 3]})
    return {"metadata": {"version": 4.4, "type": "Object"}, "geometries": [geometry],
            "materials": materials or [{"uuid": "m", "type": "MeshLambertMaterial", "color": 0xFF0000,
                                        "name": "red"}],
            "object": {"uuid": "root", "type": "Scene", "matrix": list(np.eye(4).reshape(-1)),
                       "children": children}}


def test_object_position_rotation_scale_and_mirror():
    # position / rotation / scale instead of a matrix; the mirrored copy keeps its front faces
    children = [
        {"uuid": "a", "type": "Mesh", "geometry": "g", "material": "m", "position": [10, 0, 0],
         "rotation": [0, 0, np.pi / 2], "scale": [2, 2, 2]},
        {"uuid": "b", "type": "Mesh", "geometry": "g", "material": "m",
         "matrix": [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1]},
        {"uuid": "c", "type": "Group", "visible": False,
         "children": [{"uuid": "d", "type": "Mesh", "geometry": "g", "material": "m"}]},
    ]
    mesh = toonshade.load(object_doc(children))
    assert mesh.triangle_count == 4
    a = mesh.positions[mesh.indices[:2]].reshape(-1, 3)
    np.testing.assert_allclose(a[:3], [[10, 0, 0], [10, 2, 0], [8, 2, 0]], atol=1e-5)
    b = mesh.positions[mesh.indices[2:]].reshape(-1, 3)
    assert np.allclose(b[:, 2], 5)
    assert np.all(mesh.face_normals()[:, 2] > 0.99)               # winding reversed by the mirror
    np.testing.assert_allclose(mesh.normals, np.tile([0, 0, 1], (len(mesh.normals), 1)), atol=1e-6)
    assert [m.name for m in mesh.materials] == ["red"]
    assert mesh.materials[0].color == (1.0, 0.0, 0.0)


def test_object_multimaterial_maps_groups_to_sub_materials():
    geometry = buffer_doc(attributes={"position": attr(QUAD, 3)},
                          index={"type": "Uint32Array", "array": [0, 1, 2, 0, 2, 3]},
                          groups=[{"start": 3, "count": 3, "materialIndex": 1}])
    materials = [{"uuid": "mm", "type": "MultiMaterial",
                  "materials": [{"uuid": "s0", "type": "MeshBasicMaterial", "name": "zero", "color": 255},
                                {"uuid": "s1", "type": "MeshBasicMaterial", "name": "one", "color": 65280}]}]
    mesh = toonshade.load(object_doc([{"uuid": "a", "type": "Mesh", "geometry": "g", "material": "mm"}],
                                     geometry, materials))
    assert [mesh.materials[i].name for i in mesh.material_ids] == ["zero", "one"]


def test_object_instancing_beyond_memory_is_refused_before_allocating():
    # 3000 nodes referencing one 200,000-triangle geometry: a few MB of JSON
    # describing 600 million triangles.
    geometry = buffer_doc(attributes={"position": attr([0, 0, 0, 1, 0, 0, 0, 1, 0], 3),
                                      "normal": attr([0, 0, 1] * 3, 3)},
                          index={"type": "Uint32Array", "array": [0, 1, 2] * 200_000})
    children = [{"uuid": f"n{i}", "type": "Mesh", "geometry": "g"} for i in range(3000)]
    with pytest.raises(toonshade.ModelError, match=r"object: flattening 3000 mesh instances would need"):
        toonshade.load(object_doc(children, geometry), max_triangles=10 ** 9)
    # by default the triangle limit refuses it at the instance that passes it, while walking the tree
    with pytest.raises(toonshade.ModelError, match=r"object.children\[99\]: flattening 100 mesh instances "
                                                   r"would have 20,000,000 triangles"):
        toonshade.load(object_doc(children, geometry), max_triangles=19_999_999)


@pytest.mark.parametrize("doc, pattern", [
    (buffer_doc(attributes={"normal": attr([0, 0, 1], 3)}), r"data\.attributes: missing attribute 'position'"),
    (buffer_doc(attributes={"position": attr(QUAD, 3)}, index={"type": "Uint16Array", "array": [0, 1, 9]}),
     r"data\.index\.array\[2\]: vertex index 9 out of range \(4 vertices\)"),
    (buffer_doc(attributes={"position": attr(QUAD, 3)}, index={"type": "Uint16Array", "array": [0, 1, 70000]}),
     r"data\.index\.array\[2\]: 70000 does not fit Uint16Array"),
    (buffer_doc(attributes={"position": attr(QUAD, 3, "Float16Array")}), r"unknown typed array 'Float16Array'"),
    (buffer_doc(attributes={"position": attr(QUAD, 2)}), r"position\.itemSize: expected 3, got 2"),
    (buffer_doc(attributes={"position": attr(QUAD, 3), "uv": attr([0, 0], 2)}), r"uv: 1 items for 4 positions"),
    (buffer_doc(attributes={"position": attr(QUAD[:9] + ["x"], 3)}), r"position\.array\[9\]: not a number"),
    (buffer_doc(attributes={"position": attr([1e39, 0, 0], 3)}), r"position\.array\[0\]: 1e\+39 does not fit"),
    (buffer_doc(attributes={"position": attr(QUAD, 3)}), r"4 positions without an index"),
    (buffer_doc(attributes={"position": attr([], 3)}), r"empty model"),
    (buffer_doc(attributes={"position": attr(QUAD, 3)}, index={"array": [0, 1, 2]},
                groups=[{"start": 0, "count": 6}]), r"groups\[0\]: start 0 \+ count 6 is past the 3 indices"),
    (buffer_doc(attributes={"position": attr(QUAD, 3)}, index={"array": [0, 1, 2]},
                groups=[{"start": 0, "count": 3, "materialIndex": 2 ** 63}]),
     r"groups\[0\]\.materialIndex: expected an integer in 0 \.\. 2\*\*31-1, got 9223372036854775808"),
    (object_doc([{"uuid": "a", "type": "Mesh", "geometry": "nope"}]),
     r"object\.children\[0\]\.geometry: geometry 'nope' is not in 'geometries'"),
    (object_doc([{"uuid": "a", "type": "Mesh", "geometry": "g", "material": "zz"}]),
     r"object\.children\[0\]\.material: material 'zz' is not in 'materials'"),
    (object_doc([{"uuid": "a", "type": "Mesh", "geometry": "g", "matrix": [1, 0, 0]}]),
     r"object\.children\[0\]\.matrix: expected 16 numbers, got 3"),
    (object_doc([{"uuid": "a", "type": "Mesh", "geometry": "g"}], {"uuid": "g", "type": "TorusGeometry"}),
     r"geometries\[0\]\.type: geometry type 'TorusGeometry' is not supported"),
    (object_doc([{"uuid": "a", "type": "Group"}]), r"object: empty model: no visible Mesh"),
    (object_doc([{"uuid": "a", "type": "Mesh", "geometry": "g"}],
                {"uuid": "g", "type": "Geometry", "data": {"vertices": [0, 0, 0], "faces": [0, 0, 0, 5]}}),
     r"geometries\[0\]\.data\.faces\[3\] \(record 0\): vertex index 5 out of range \(1 vertices\)"),
])
def test_format4_errors_name_the_place(doc, pattern):
    with pytest.raises(toonshade.ModelError, match=pattern):
        toonshade.load(doc)
