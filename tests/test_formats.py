"""Every non-three.js format: the shared fixtures, generated files, bad input."""
from __future__ import annotations

import json
import re
import struct
import time
import warnings

import numpy as np
import pytest

import toonshade
from toonshade import ModelError
from toonshade.mesh.build import triangulate
from conftest import shared_path


def _face_normals(mesh):
    return mesh.face_normals()


def _assert_sane(mesh):
    assert mesh.positions.dtype == np.float32 and mesh.indices.dtype == np.uint32
    assert mesh.indices.max() < mesh.vertex_count
    assert mesh.normals is not None and mesh.normals.shape == mesh.positions.shape
    lengths = np.linalg.norm(mesh.normals, axis=1)
    assert np.all((np.abs(lengths - 1) < 1e-3) | (lengths == 0))
    assert len(mesh.material_ids) == mesh.triangle_count
    for uv in mesh.uv_layers:
        assert uv.shape == (mesh.vertex_count, 2)
    assert np.isfinite(mesh.positions).all()


# -- the shared fixtures ----------------------------------------------------------

def test_bunny_ply():
    mesh = toonshade.load(shared_path("models", "classic", "bunny.ply"), normals="file")
    _assert_sane(mesh)
    assert mesh.source_format == "ply" and mesh.name == "bunny"
    assert mesh.triangle_count == 16301
    # no normals in the file: flat face normals, one vertex per corner
    assert mesh.vertex_count == 3 * 16301
    np.testing.assert_allclose(mesh.normals[mesh.indices[:, 0]], _face_normals(mesh), atol=1e-3)
    # the file's first face, in the file's order
    lines = shared_path("models", "classic", "bunny.ply").read_text().splitlines()
    start = lines.index("end_header") + 1
    vertex = [float(x) for x in lines[start].split()[:3]]
    first_face = [int(x) for x in lines[start + 8171].split()[1:]]
    corner0 = np.array([float(x) for x in lines[start + first_face[0]].split()[:3]])
    np.testing.assert_allclose(mesh.positions[mesh.indices[0, 0]], corner0, rtol=1e-6)
    assert len(vertex) == 3


def test_suzanne_ply_normals_uvs_and_quad_split():
    path = shared_path("models", "classic", "suzanne.ply")
    mesh = toonshade.load(path, up="y")                   # the file's own axes (it is Blender's: Z up)
    _assert_sane(mesh)
    assert mesh.attributes() == ["position", "normal", "uv"]
    assert mesh.vertex_count == 1966 and mesh.triangle_count == 968
    lines = path.read_text().splitlines()
    start = lines.index("end_header") + 1
    x, y, z, nx, ny, nz, s, t = (float(v) for v in lines[start].split())
    np.testing.assert_allclose(mesh.positions[0], [x, y, z], rtol=1e-6)
    np.testing.assert_allclose(mesh.normals[0], [nx, ny, nz], rtol=1e-5)
    np.testing.assert_allclose(mesh.uvs[0], [s, t], rtol=1e-6)
    # first face "4 0 1 2 3" -> (0, 1, 3) then (1, 2, 3), in file order
    assert lines[start + 1966].split() == ["4", "0", "1", "2", "3"]
    assert mesh.indices[:2].tolist() == [[0, 1, 3], [1, 2, 3]]


def test_spot_obj_has_uvs_and_its_texture():
    mesh = toonshade.load(shared_path("models", "classic", "spot.obj"))
    _assert_sane(mesh)
    assert mesh.triangle_count == 5856
    assert mesh.uvs is not None and -0.1 < mesh.uvs.min() and mesh.uvs.max() < 1.1 and mesh.uvs.std() > 0.1
    assert len(mesh.materials) == 1
    texture = mesh.materials[0].texture
    assert texture is not None and texture.shape == (1024, 1024, 4) and texture.dtype == np.uint8
    assert texture[..., :3].std() > 10                   # a real picture, not a blank
    # corners with different uvs at the same position are split
    assert mesh.vertex_count > len(np.unique(mesh.positions, axis=0))


def test_fandisk_obj_uses_the_file_normals():
    path = shared_path("models", "classic", "fandisk.obj")
    mesh = toonshade.load(path)
    _assert_sane(mesh)
    assert mesh.triangle_count == 5750 and mesh.vertex_count == 2877
    text = path.read_text()
    first_vn = [float(v) for v in re.search(r"^vn (.*)$", text, re.M).group(1).split()]
    np.testing.assert_allclose(mesh.normals[np.where(np.all(
        np.isclose(mesh.normals, first_vn, atol=1e-6), axis=1))[0][0]], first_vn, atol=1e-6)
    # smooth file normals differ from the flat face normals somewhere
    corner_n = mesh.normals[mesh.indices[:, 0]]
    assert (np.einsum("ij,ij->i", corner_n, _face_normals(mesh)) < 0.999).any()


def test_teapot_stl_is_flat_shaded():
    mesh = toonshade.load(shared_path("models", "classic", "teapot.stl"), normals="file")
    _assert_sane(mesh)
    assert mesh.source_format == "stl" and mesh.triangle_count == 894 and not mesh.normals_from_file
    for k in range(3):
        np.testing.assert_allclose(mesh.normals[mesh.indices[:, k]], _face_normals(mesh), atol=1e-5)


def _glb_json(path):
    data = path.read_bytes()
    (length,) = struct.unpack_from("<I", data, 12)
    return json.loads(data[20:20 + length])


def test_duck_glb_node_transform_uvs_texture():
    path = shared_path("models", "classic", "Duck.glb")
    mesh = toonshade.load(path)
    _assert_sane(mesh)
    assert mesh.source_format == "glb" and mesh.triangle_count == 4212
    assert mesh.uvs is not None
    assert mesh.materials[0].texture is not None and mesh.materials[0].texture.shape[2] == 4
    doc = _glb_json(path)
    accessor = doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]]
    scale = doc["nodes"][0]["matrix"][0]                 # the root node scales by 0.01
    np.testing.assert_allclose(mesh.bounds(), np.array([accessor["min"], accessor["max"]]) * scale, rtol=1e-4)


def test_box_textured_glb_rotation_turns_normals_too():
    path = shared_path("models", "classic", "BoxTextured.glb")
    mesh = toonshade.load(path)
    _assert_sane(mesh)
    assert (mesh.triangle_count, mesh.vertex_count) == (12, 24)
    assert mesh.materials[0].texture is not None
    # a box's vertex normals are its face normals, after the node's rotation as well
    corner_n = mesh.normals[mesh.indices].mean(axis=1)
    np.testing.assert_allclose(corner_n, _face_normals(mesh), atol=1e-5)


# -- generated files -------------------------------------------------------------

def test_triangulate_keeps_order_and_splits_quads_like_threejs():
    corners, polygon = triangulate(np.array([3, 4, 5]))
    assert corners.tolist() == [[0, 1, 2], [3, 4, 6], [4, 5, 6], [7, 8, 9], [7, 9, 10], [7, 10, 11]]
    assert polygon.tolist() == [0, 1, 1, 2, 2, 2]


def _png(path, rgb):
    from PIL import Image
    Image.fromarray(np.full((4, 8, 3), rgb, np.uint8)).save(path)


def test_obj_materials_in_face_order(tmp_path):
    (tmp_path / "m.mtl").write_text("newmtl red\nKd 1 0 0\nNs 10\nnewmtl blue\nKd 0 0 1\nmap_Kd -s 1 1 1 tex.png\n")
    _png(tmp_path / "tex.png", (0, 0, 255))
    (tmp_path / "m.obj").write_text(
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 1\n"
        "usemtl red\nf 1 2 3 4\nusemtl blue\nf 1/1 2/2 5/1\nusemtl red\nf -4 -3 -1\n")
    mesh = toonshade.load(tmp_path / "m.obj", up="y")          # the file's own axes
    assert mesh.triangle_count == 4
    assert mesh.material_ids.tolist() == [0, 0, 1, 0]
    assert [m.name for m in mesh.materials] == ["red", "blue"]
    assert mesh.materials[0].color == (1.0, 0.0, 0.0) and mesh.materials[0].extras["Ns"] == 10.0
    assert mesh.materials[1].texture.shape == (4, 8, 4)
    assert mesh.materials[1].texture[0, 0].tolist() == [0, 0, 255, 255]
    tri = mesh.positions[mesh.indices]
    # quad 1 2 3 4 -> (1, 2, 4), (2, 3, 4); negative indices count back: -4 -3 -1 = 2 3 5
    np.testing.assert_array_equal(tri[0], [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_array_equal(tri[1], [[1, 0, 0], [1, 1, 0], [0, 1, 0]])
    np.testing.assert_array_equal(tri[3], [[1, 0, 0], [1, 1, 0], [0, 0, 1]])
    np.testing.assert_allclose(mesh.uvs[mesh.indices[2]], [[0, 0], [1, 1], [0, 0]])
    assert "material_id" in mesh.attributes()


def test_obj_vertex_colours_and_bytes_source():
    data = b"v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nvn 0 0 1\nf 1//1 2//1 3//1\n"
    mesh = toonshade.load(data)
    assert mesh.source_format == "obj" and mesh.name == "obj"
    np.testing.assert_allclose(mesh.colors[mesh.indices[0]], np.eye(3))
    np.testing.assert_allclose(mesh.normals, [[0, 0, 1]] * 3)


def test_obj_missing_material_library_warns(tmp_path):
    (tmp_path / "a.obj").write_text("mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n")
    with pytest.warns(UserWarning, match="nowhere.mtl"):
        mesh = toonshade.load(tmp_path / "a.obj")
    assert [m.name for m in mesh.materials] == ["x"]


def _ply_binary(colors=True, count=None, face=(0, 1, 2)):
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {count or 3}",
              "property float x", "property float y", "property float z"]
    if colors:
        header += ["property uchar red", "property uchar green", "property uchar blue"]
    header += ["element face 1", "property list uchar int vertex_indices", "end_header"]
    body = b""
    for i, p in enumerate([(0, 0, 0), (1, 0, 0), (0, 1, 0)]):
        body += struct.pack("<3f", *p) + (bytes([255 * (i == 0), 255 * (i == 1), 255 * (i == 2)]) if colors else b"")
    body += struct.pack("<B3i", 3, *face)
    return ("\n".join(header) + "\n").encode() + body


def test_ply_binary_vertex_colours():
    mesh = toonshade.load(_ply_binary(), format="ply")
    assert mesh.colors is not None and mesh.attributes() == ["position", "normal", "color"]
    np.testing.assert_allclose(mesh.colors[mesh.indices[0]], np.eye(3))
    np.testing.assert_allclose(mesh.normals, [[0, 0, 1]] * 3, atol=1e-6)


def test_stl_ascii_and_binary_with_solid_header():
    import trimesh
    box = trimesh.creation.box()
    ascii_stl = trimesh.exchange.stl.export_stl_ascii(box).encode()
    a = toonshade.load(ascii_stl, up="y")
    assert a.source_format == "stl" and a.triangle_count == 12
    binary = bytearray(trimesh.exchange.stl.export_stl(box))
    binary[:5] = b"solid"                       # some exporters do this; the size decides
    b = toonshade.load(bytes(binary), format="stl", up="y")
    np.testing.assert_allclose(a.positions, b.positions, atol=1e-5)
    np.testing.assert_allclose(b.positions[b.indices], box.vertices[box.faces], atol=1e-6)


def test_binary_stl_reads_as_trimesh_reads_it_without_importing_trimesh(tmp_path):
    import subprocess
    import sys
    from trimesh.exchange import stl
    rng = np.random.default_rng(5)
    rec = np.zeros(700, dtype=[("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attribute", "<u2")])
    rec["normal"] = rng.normal(size=(700, 3))                      # wrong on purpose: never used
    rec["corners"] = rng.normal(size=(700, 3, 3)) * 10.0 ** rng.integers(-3, 4, (700, 1, 1))
    rec["attribute"] = rng.integers(0, 2 ** 16, 700)
    data = b"solid but binary".ljust(80, b"\0") + struct.pack("<I", 700) + rec.tobytes() + b"trailing"
    ours = toonshade.load(data, format="stl", normals="file", up="y")
    theirs = stl.load_stl_binary(__import__("io").BytesIO(data[:84 + 50 * 700]))
    np.testing.assert_array_equal(ours.positions, np.asarray(theirs["vertices"], np.float32)[theirs["faces"].reshape(-1)])
    np.testing.assert_array_equal(ours.indices.reshape(-1), np.arange(3 * 700))
    path = tmp_path / "r.stl"
    path.write_bytes(data)
    code = ("import sys, toonshade; m = toonshade.load(sys.argv[1]); "
            "print(m.triangle_count, 'trimesh' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["700", "False"]


def test_off_polygons_colours_and_order(tmp_path):
    (tmp_path / "q.off").write_text("COFF\n# a quad and a triangle\n5 2 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n"
                                    "1 1 0 0 0 255\n0 1 0 255 255 255\n0 0 1 0 0 0\n4 0 1 2 3\n3 0 1 4\n")
    mesh = toonshade.load(tmp_path / "q.off", up="y")
    assert mesh.triangle_count == 3 and mesh.source_format == "off"
    np.testing.assert_array_equal(mesh.positions[mesh.indices[0]], [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_allclose(mesh.colors[mesh.indices[0]], [[1, 0, 0], [0, 1, 0], [1, 1, 1]])


def _two_box_scene():
    import trimesh
    from trimesh.visual.material import PBRMaterial
    scene = trimesh.Scene()
    for i, (colour, offset) in enumerate([((255, 0, 0, 255), 0.0), ((0, 0, 255, 255), 5.0)]):
        box = trimesh.creation.box()
        box.visual = trimesh.visual.TextureVisuals(material=PBRMaterial(name=f"m{i}", baseColorFactor=colour))
        scene.add_geometry(box, node_name=f"box{i}", geom_name=f"box{i}",
                           transform=trimesh.transformations.translation_matrix([offset, 0, 0]))
    return scene


def test_glb_scene_flattened_with_materials():
    import trimesh
    data = trimesh.exchange.gltf.export_glb(_two_box_scene())
    mesh = toonshade.load(data)
    assert mesh.source_format == "glb" and mesh.triangle_count == 24
    np.testing.assert_allclose(mesh.bounds(), [[-0.5, -0.5, -0.5], [5.5, 0.5, 0.5]], atol=1e-6)
    assert sorted(m.name for m in mesh.materials) == ["m0", "m1"]
    assert sorted(np.bincount(mesh.material_ids).tolist()) == [12, 12]
    colours = {m.name: m.color for m in mesh.materials}
    assert colours["m0"] == pytest.approx((1, 0, 0)) and colours["m1"] == pytest.approx((0, 0, 1))
    # each box's triangles sit where its node put it, with its own material
    centre_x = mesh.positions[mesh.indices].mean(axis=1)[:, 0]
    for mid, m in enumerate(mesh.materials):
        expected = 0.0 if m.name == "m0" else 5.0
        np.testing.assert_allclose(centre_x[mesh.material_ids == mid].mean(), expected, atol=1e-6)


def test_gltf_with_external_buffer(tmp_path):
    import trimesh
    files = trimesh.exchange.gltf.export_gltf(_two_box_scene())
    for file, data in files.items():
        (tmp_path / file).write_bytes(data)
    mesh = toonshade.load(tmp_path / "model.gltf")
    assert mesh.source_format == "gltf" and mesh.triangle_count == 24


def test_3mf(tmp_path):
    import trimesh
    box = trimesh.creation.box(extents=(1, 2, 3))
    (tmp_path / "box.3mf").write_bytes(trimesh.exchange.threemf.export_3MF(box))
    mesh = toonshade.load(tmp_path / "box.3mf", up="y")
    assert mesh.source_format == "3mf" and mesh.triangle_count == 12
    np.testing.assert_allclose(mesh.bounds()[1] - mesh.bounds()[0], [1, 2, 3], atol=1e-6)
    upright = toonshade.load(tmp_path / "box.3mf")           # 3MF is Z up: its Z becomes the screen's Y
    np.testing.assert_allclose(upright.bounds()[1] - upright.bounds()[0], [1, 3, 2], atol=1e-6)


# -- bad input -------------------------------------------------------------------

FORMATS = ["obj", "ply", "stl", "off", "gltf", "glb", "3mf"]
GARBAGE = bytes(np.random.default_rng(7).integers(0, 256, 2000, dtype=np.uint8))


@pytest.mark.parametrize("fmt", FORMATS)
def test_empty_file(tmp_path, fmt):
    (tmp_path / f"e.{fmt}").write_bytes(b"")
    with pytest.raises(ModelError, match=rf"^e\.{fmt}: empty file"):
        toonshade.load(tmp_path / f"e.{fmt}")


@pytest.mark.parametrize("fmt", FORMATS)
def test_garbage(tmp_path, fmt):
    (tmp_path / f"g.{fmt}").write_bytes(GARBAGE)
    with pytest.raises(ModelError, match=rf"^g\.{fmt}: "):
        toonshade.load(tmp_path / f"g.{fmt}")


def test_unknown_format(tmp_path):
    (tmp_path / "thing.xyz").write_bytes(GARBAGE)
    with pytest.raises(ModelError, match="thing.xyz: unknown model format"):
        toonshade.load(tmp_path / "thing.xyz")
    with pytest.raises(ModelError, match="unknown format 'fbx'"):
        toonshade.load(b"v 0 0 0", format="fbx")


def test_truncated_binary_stl(tmp_path):
    data = shared_path("models", "classic", "teapot.stl").read_bytes()
    (tmp_path / "t.stl").write_bytes(data[:5000])
    with pytest.raises(ModelError, match=r"^t\.stl: triangle 98 \(byte 4984\): truncated binary STL: "
                                         r"the header says 894 triangles"):
        toonshade.load(tmp_path / "t.stl")
    with pytest.raises(ModelError, match="84-byte header"):
        toonshade.load(data[:60], format="stl")


def test_obj_face_index_out_of_range(tmp_path):
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n")
    with pytest.raises(ModelError, match=r"^bad\.obj: line 5: vertex index 9 out of range \(3 vertices\)"):
        toonshade.load(tmp_path / "bad.obj")
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n")
    with pytest.raises(ModelError, match=r"line 5: texture coordinate index 2 out of range"):
        toonshade.load(tmp_path / "bad.obj")
    with pytest.raises(ModelError, match=r"line 2: vertex index 0"):
        toonshade.load(b"v 0 0 0\nf 0 1 1\n", format="obj")
    with pytest.raises(ModelError, match=r"line 1: bad number 'x'"):
        toonshade.load(b"v 0 x 0\n", format="obj")
    with pytest.raises(ModelError, match=r"no faces"):
        toonshade.load(b"v 0 0 0\nv 1 1 1\n", format="obj")


def test_nan_coordinates(tmp_path):
    (tmp_path / "n.obj").write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(ModelError, match=r"^n\.obj: line 2: non-finite vertex coordinate"):
        toonshade.load(tmp_path / "n.obj")
    (tmp_path / "n.off").write_text("OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n")
    with pytest.raises(ModelError, match=r"^n\.off: line 4: non-finite"):
        toonshade.load(tmp_path / "n.off")
    data = bytearray(_ply_binary(colors=False))
    start = data.index(b"end_header\n") + len(b"end_header\n")
    data[start + 12:start + 16] = struct.pack("<f", float("nan"))
    with pytest.raises(ModelError, match=r"vertex 1: non-finite"):
        toonshade.load(bytes(data), format="ply")
    import trimesh
    stl = bytearray(trimesh.exchange.stl.export_stl(trimesh.creation.box()))
    stl[84 + 12:84 + 16] = struct.pack("<f", float("inf"))
    with pytest.raises(ModelError, match=r"triangle 0: non-finite"):
        toonshade.load(bytes(stl), format="stl")


@pytest.mark.parametrize("binary", [True, False])
def test_ply_header_lying_about_counts_is_refused_before_allocating(binary):
    if binary:
        data = _ply_binary(count=2_000_000_000)
    else:
        data = b"ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\n" \
               b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n" \
               b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
    start = time.perf_counter()
    with pytest.raises(ModelError, match=r"^<bytes>: header line 3 \(element vertex\): declares 2,000,000,000 records"):
        toonshade.load(data, format="ply")
    assert time.perf_counter() - start < 1.0


def test_ply_face_index_out_of_range():
    with pytest.raises(ModelError, match=r"face 0: vertex index 7 out of range \(3 vertices\)"):
        toonshade.load(_ply_binary(face=(0, 1, 7)), format="ply")


def test_off_header_lying_and_bad_index():
    with pytest.raises(ModelError, match="declares 1,000,000 vertices"):
        toonshade.load(b"OFF\n1000000 1 0\n0 0 0\n", format="off")
    with pytest.raises(ModelError, match=r"line 6: vertex index 3 out of range"):
        toonshade.load(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", format="off")


def test_glb_truncated_and_bad_json():
    import trimesh
    data = trimesh.exchange.gltf.export_glb(_two_box_scene())
    with pytest.raises(ModelError, match=r"GLB header: truncated"):
        toonshade.load(data[:len(data) // 2], format="glb")
    with pytest.raises(ModelError, match=r"glTF JSON line 2 column 1: invalid JSON"):
        toonshade.load(b'{"asset": {"version": "2.0"},\n]', format="gltf")


def test_3mf_not_a_zip():
    with pytest.raises(ModelError, match="not a 3MF file"):
        toonshade.load(b"<model/>", format="3mf")


@pytest.mark.parametrize("fmt", ["binary_little_endian", "binary_big_endian", "ascii"])
def test_ply_mixed_triangles_and_quads_in_file_order(fmt):
    points = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    header = (f"ply\nformat {fmt} 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
              "element face 2\nproperty list uchar int vertex_indices\nend_header\n").encode()
    if fmt == "ascii":
        body = ("\n".join(" ".join(map(str, p)) for p in points) + "\n3 0 1 2\n4 0 1 2 3\n").encode()
    else:
        e = "<" if "little" in fmt else ">"
        body = b"".join(struct.pack(e + "3f", *p) for p in points)
        body += struct.pack(e + "B3i", 3, 0, 1, 2) + struct.pack(e + "B4i", 4, 0, 1, 2, 3)
    mesh = toonshade.load(header + body, format="ply")
    tri = mesh.positions[mesh.indices]
    np.testing.assert_array_equal(tri, np.array(points, np.float32)[[[0, 1, 2], [0, 1, 3], [1, 2, 3]]])


#: an ASCII PLY of 4 vertices with normals and 2 faces with per-corner texcoords: the body follows
TEXCOORD_PLY = (b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                b"property float nx\nproperty float ny\nproperty float nz\n"
                b"element face 2\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\n"
                b"end_header\n")


def test_ply_corner_texcoords_split_vertices():
    data = TEXCOORD_PLY + (b"0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n"
                           b"3 0 1 2 6 0 0 1 0 1 1\n3 0 2 3 6 0.5 0.5 1 1 0 1\n")
    mesh = toonshade.load(data, format="ply")
    assert mesh.triangle_count == 2 and mesh.vertex_count == 5        # vertex 0 has two uvs
    np.testing.assert_allclose(mesh.uvs[mesh.indices[1]], [[0.5, 0.5], [1, 1], [0, 1]])
    np.testing.assert_allclose(mesh.positions[mesh.indices[1]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]])


def test_ply_truncated_binary_body():
    data = _ply_binary()
    with pytest.raises(ModelError, match=r"^<bytes>: (header line \d+ \(element face\)|element face record 0)"):
        toonshade.load(data[:-5], format="ply")


def test_formats_detected_from_content_alone(models_dir):
    import trimesh
    from toonshade.mesh.load import detect_format
    expected = {"BoxTextured.glb": "glb", "Duck.glb": "glb", "bunny.ply": "ply", "suzanne.ply": "ply",
                "fandisk.obj": "obj", "spot.obj": "obj", "teapot.stl": "stl"}
    for file, fmt in expected.items():
        assert detect_format((models_dir / "classic" / file).read_bytes(), None, file) == fmt, file
        assert toonshade.load((models_dir / "classic" / file).read_bytes()).source_format == fmt
    assert detect_format(trimesh.exchange.threemf.export_3MF(trimesh.creation.box()), None, "x") == "3mf"
    assert detect_format(b"# a long comment\n" * 300 + b"v 0 0 0\n", None, "x") == "obj"
    assert detect_format(b"OFF\n3 1 0\n", None, "x") == "off"


def test_parsed_gltf_dict_is_accepted():
    import trimesh
    files = trimesh.exchange.gltf.export_gltf(_two_box_scene(), embed_buffers=True)
    mesh = toonshade.load(json.loads(files["model.gltf"]))
    assert mesh.source_format == "gltf" and mesh.triangle_count == 24


def test_obj_corner_styles_mixed_and_negative():
    data = (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\n"
            b"f 1/1/1 2/2/1 3//1\nf -3 -2 -1\n")
    mesh = toonshade.load(data, format="obj")
    np.testing.assert_array_equal(mesh.positions[mesh.indices[1]], [[1, 0, 0], [0, 1, 0], [1, 1, 0]])
    np.testing.assert_allclose(mesh.uvs[mesh.indices[0]], [[0, 0], [1, 0], [0, 0]])
    np.testing.assert_allclose(mesh.normals[mesh.indices[0]], [[0, 0, 1]] * 3)
    with pytest.raises(ModelError, match=r"line 2: vertex index -4 points before the first vertex"):
        toonshade.load(b"v 0 0 0\nf 1 1 -4\n", format="obj")
    with pytest.raises(ModelError, match=r"line 4: bad face corner '3/x'"):
        toonshade.load(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/x\n", format="obj")
    with pytest.raises(ModelError, match=r"line 2: 'vn' record needs 3 numbers, has 2"):
        toonshade.load(b"v 0 0 0\nvn 0 1\n", format="obj")


def test_glb_vertex_colours():
    import trimesh
    box = trimesh.creation.box()
    box.visual.vertex_colors = np.tile([255, 0, 0, 255], (8, 1))
    box.visual.vertex_colors[0] = [0, 255, 0, 255]
    mesh = toonshade.load(trimesh.exchange.gltf.export_glb(trimesh.Scene(box)))
    assert "color" in mesh.attributes()
    green = np.all(np.isclose(mesh.colors, [0, 1, 0]), axis=1)
    np.testing.assert_allclose(mesh.positions[green], np.tile(box.vertices[0], (green.sum(), 1)), atol=1e-6)
    assert np.all(np.isclose(mesh.colors[~green], [1, 0, 0]))


def test_stl_crease_angle_smooths_the_facets():
    flat = toonshade.load(shared_path("models", "classic", "teapot.stl"))
    smooth = toonshade.load(shared_path("models", "classic", "teapot.stl"), crease_angle=30)
    assert smooth.triangle_count == flat.triangle_count
    np.testing.assert_allclose(smooth.positions[smooth.indices], flat.positions[flat.indices], atol=1e-6)
    corner = smooth.normals[smooth.indices[:, 0]]
    assert (np.einsum("ij,ij->i", corner, flat.face_normals()) < 0.999).mean() > 0.3


# -- mutated files: only ModelError or a valid Mesh ---------------------------------

def _seed_files():
    import trimesh
    box = trimesh.creation.box()
    return {
        "obj": b"mtllib none.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\n"
               b"usemtl a\nf 1/1/1 2/2/1 3/1/1 4/2/1\nusemtl b\nf -4//1 -3//1 -1//1\n",
        "ply": trimesh.exchange.ply.export_ply(box, encoding="binary"),
        "ply-ascii": trimesh.exchange.ply.export_ply(box, encoding="ascii"),
        "stl": trimesh.exchange.stl.export_stl(box),
        "stl-ascii": trimesh.exchange.stl.export_stl_ascii(box).encode(),
        "off": b"COFF\n4 2 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 9 9 9\n4 0 1 2 3\n3 0 1 2\n",
        "glb": trimesh.exchange.gltf.export_glb(_two_box_scene()),
        "gltf": trimesh.exchange.gltf.export_gltf(_two_box_scene(), embed_buffers=True)["model.gltf"],
    }


try:
    from hypothesis import HealthCheck, given, settings, strategies as st
except ImportError:                                      # pragma: no cover - test extra not installed
    given = None

if given is not None:
    SEEDS = _seed_files()

    @st.composite
    def _mutated(draw):
        kind = draw(st.sampled_from(sorted(SEEDS)))
        data = bytearray(SEEDS[kind])
        for _ in range(draw(st.integers(1, 4))):
            op = draw(st.sampled_from(["cut", "flip", "insert", "delete"]))
            at = draw(st.integers(0, max(len(data) - 1, 0)))
            if op == "cut":
                data = data[:at]
            elif op == "flip" and data:
                data[at] = draw(st.integers(0, 255))
            elif op == "insert":
                data[at:at] = draw(st.binary(min_size=1, max_size=8) | st.sampled_from(
                    [b"-1", b"nan", b"1e50", b"999999", b"/", b" ", b"\n", b"4 "]))
            else:
                del data[at:at + draw(st.integers(1, 24))]
        return kind.split("-")[0], bytes(data)

    @settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(_mutated())
    def test_mutated_files_give_model_error_or_valid_mesh(case):
        fmt, data = case
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                mesh = toonshade.load(data, format=fmt)
        except ModelError as exc:
            assert str(exc).startswith("<bytes>: ")
            return
        assert mesh.triangle_count > 0
        assert np.isfinite(mesh.positions).all() and np.isfinite(mesh.normals).all()
        assert int(mesh.indices.max()) < mesh.vertex_count
        assert len(mesh.material_ids) == mesh.triangle_count
        assert mesh.material_ids.max() < max(len(mesh.materials), 1)
        for uv in mesh.uv_layers:
            assert uv.shape == (mesh.vertex_count, 2) and np.isfinite(uv).all()
        if mesh.colors is not None:
            assert mesh.colors.min() >= 0 and mesh.colors.max() <= 1


# -- normals and up axis ---------------------------------------------------------

def test_auto_normals_smooth_files_without_normals_and_keep_the_files_own():
    bunny = toonshade.load(shared_path("models", "classic", "bunny.ply"))
    assert not bunny.normals_from_file
    assert bunny.vertex_count < 16301 * 3 // 2                   # welded: shared corners, not faceted
    face = _face_normals(bunny)
    # smooth: the corners of a triangle disagree (flat normals would all equal the face normal)
    spread = np.abs(bunny.normals[bunny.indices[:, 0]] - bunny.normals[bunny.indices[:, 1]]).sum(axis=1)
    assert np.median(spread) > 1e-3
    assert ((bunny.normals[bunny.indices[:, 0]] * face).sum(axis=1) > 0.3).mean() > 0.99
    fandisk_file = toonshade.load(shared_path("models", "classic", "fandisk.obj"), normals="file")
    fandisk = toonshade.load(shared_path("models", "classic", "fandisk.obj"))
    assert fandisk.normals_from_file
    np.testing.assert_array_equal(fandisk.normals, fandisk_file.normals)      # the file's, untouched


def test_auto_normals_keep_creases_sharper_than_the_angle():
    cube = toonshade.load(shared_path("models", "threejs", "cube_fvc.js"))       # no normals in the file
    flat = toonshade.load(shared_path("models", "threejs", "cube_fvc.js"), normals="file")
    np.testing.assert_allclose(cube.normals[cube.indices], flat.normals[flat.indices], atol=1e-6)   # 90° > 40°
    round_ = toonshade.load(shared_path("models", "threejs", "cube_fvc.js"), normals="auto", crease_angle=100)
    assert not np.allclose(round_.normals[round_.indices], flat.normals[flat.indices], atol=1e-3)


def test_normals_modes_and_bad_values():
    path = shared_path("models", "classic", "fandisk.obj")
    smooth = toonshade.load(path, normals="smooth")
    flat = toonshade.load(path, normals="flat")
    for k in range(3):
        np.testing.assert_allclose(flat.normals[flat.indices[:, k]], _face_normals(flat), atol=1e-5)
    assert smooth.vertex_count < flat.vertex_count
    with pytest.raises(ModelError, match="normals.*unknown normals mode 'shiny'"):
        toonshade.load(path, normals="shiny")
    with pytest.raises(ModelError, match="crease_angle.*-3"):
        toonshade.load(path, crease_angle=-3)


def test_up_axis_turns_the_model_without_mirroring():
    path = shared_path("models", "classic", "teapot.stl")
    y = toonshade.load(path, up="y")
    z = toonshade.load(path, up="z")
    assert np.array_equal(toonshade.load(path).positions, z.positions)      # its header says Blender: Z up
    bunny = shared_path("models", "classic", "bunny.ply")                    # a PLY that names no writer: Y up
    assert np.array_equal(toonshade.load(bunny).positions, toonshade.load(bunny, up="y").positions)
    ext_y, ext_z = np.ptp(y.positions, axis=0), np.ptp(z.positions, axis=0)
    np.testing.assert_allclose(ext_z, ext_y[[0, 2, 1]], rtol=1e-6)           # Z up: its height is now Y
    assert ext_z[1] < ext_z[0]                                               # a teapot is wider than tall
    np.testing.assert_allclose(z.face_normals(), y.face_normals() @ np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]]),
                               atol=1e-5)                                      # a rotation: windings kept
    for axis in ("x", "-x", "-y", "-z", "+Z", "Y"):
        toonshade.load(path, up=axis)
    with pytest.raises(ModelError, match="up.*unknown up axis 'w'"):
        toonshade.load(path, up="w")


@pytest.mark.parametrize("kwargs", [{}, {"normals": "smooth"}, {"crease_angle": 30}, {"normals": "flat"},
                                    {"normals": "file"}])
@pytest.mark.parametrize("fmt", ["ply", "stl", "off"])
def test_files_without_normals_load_as_if_split_then_smoothed(tmp_path, fmt, kwargs):
    """PLY, STL and OFF files without normals keep their shared vertices up to
    the normals step (smoothing needs no split first): the mesh is the one
    that splitting every triangle, then smoothing, gives, array for array."""
    import trimesh
    from dataclasses import replace
    from toonshade.mesh.build import flat_layout
    from toonshade.mesh.load import AUTO_CREASE_ANGLE
    from toonshade.mesh.normals import with_smooth_normals
    shape = trimesh.creation.icosphere(2)
    shape.vertices[:, 0] *= 1.0 + 0.5 * (shape.vertices[:, 1] > 0)   # a crease along the equator
    path = tmp_path / f"s.{fmt}"
    shape.export(path, **({"vertex_normal": False} if fmt == "ply" else {}))
    mesh = toonshade.load(path, up="y", **kwargs)                     # (the files' own axes: STL's habit is Z)
    raw = toonshade.load(path, normals="file", up="y")                # the split, flat-shaded mesh
    assert raw.vertex_count == 3 * raw.triangle_count and not raw.normals_from_file
    mode = kwargs.get("normals", "smooth" if "crease_angle" in kwargs else "auto")
    if mode == "file":
        split = flat_layout(replace(raw, normals=None))
        np.testing.assert_array_equal(mesh.normals, split.normals)
        for k in range(3):
            np.testing.assert_allclose(mesh.normals[mesh.indices[:, k]], _face_normals(mesh), atol=1e-6)
        return
    angle = {"auto": AUTO_CREASE_ANGLE, "smooth": kwargs.get("crease_angle", 180.0), "flat": 0.0}[mode]
    want = with_smooth_normals(raw, angle)
    for name in ("positions", "indices", "normals", "colors", "material_ids"):
        a, b = getattr(mesh, name), getattr(want, name)
        assert (a is None) == (b is None), name
        if a is not None:
            np.testing.assert_array_equal(a, b, err_msg=name)
    assert mode != "auto" or mesh.vertex_count < raw.vertex_count            # smooth vertices are shared again


def test_obj_corner_keys_are_numbered_as_numpy_unique_numbers_rows():
    """The OBJ reader numbers corners by one mixed-radix int64 (corners.combine_keys) instead of
    the (v, t, n) rows: the same vertices, in the same first-appearance order."""
    from toonshade.mesh.corners import combine_keys, first_appearance
    rng = np.random.default_rng(9)
    for nv, nt, nn in [(50, 0, 0), (50, 40, 0), (5, 3, 7), (3000, 2000, 4000), (2 ** 21, 2 ** 21, 2 ** 21)]:
        keys = np.stack([rng.integers(0, min(nv, 60), 5000), rng.integers(-1, min(nt, 60), 5000) if nt else
                         np.full(5000, -1), rng.integers(-1, min(nn, 60), 5000) if nn else np.full(5000, -1)], 1)
        keys[:, 0] = np.minimum(keys[:, 0], nv - 1)
        want = first_appearance(keys)                                         # np.unique(axis=0) of the rows
        packed, _ = combine_keys([(keys[:, 0], nv), (keys[:, 1] + 1, nt + 1), (keys[:, 2] + 1, nn + 1)])
        got = first_appearance(packed)
        np.testing.assert_array_equal(got[1], want[1])                      # first appearances
        np.testing.assert_array_equal(got[0], want[0])                      # the same numbering


def _loop_scan(text: str):
    """The OBJ scan as a plain loop over lines (what obj._scan does in bulk): the oracle."""
    out = {"records": {"v": [], "vt": [], "vn": []}, "lines": {"v": [], "vt": [], "vn": []}, "tokens": [],
           "face_len": [], "face_line": [], "face_mat": [], "face_seen": [], "mtllibs": [], "used": {}}
    current = -1
    for lineno, raw in enumerate(text.splitlines(), 1):
        parts = raw.split()
        if not parts:
            continue
        key = parts[0]
        if key in ("v", "vt", "vn"):
            out["records"][key].append(parts)
            out["lines"][key].append(lineno)
        elif key == "f":
            if len(parts) < 4:
                return f"line {lineno}"
            out["tokens"] += parts[1:]
            out["face_len"].append(len(parts) - 1)
            out["face_line"].append(lineno)
            out["face_mat"].append(current)
            out["face_seen"].append([len(out["records"][k]) for k in ("v", "vt", "vn")])
        elif key == "usemtl":
            current = out["used"].setdefault(raw.strip()[len("usemtl"):].strip(), len(out["used"]))
        elif key == "mtllib":
            out["mtllibs"].append(raw.strip()[len("mtllib"):].strip())
    return out


@pytest.mark.parametrize("seed", range(12))
def test_obj_scan_in_bulk_reads_what_a_loop_over_lines_reads(seed):
    from toonshade.mesh.obj import _scan
    rng = np.random.default_rng(seed)
    pieces = ["v 1 2 3", "v\t0.5  -1 2 0.1 0.2 0.3", "  vt 0.1 0.2", "vn 0 0 1", "f 1 2 3", "f -1 -2 -3 -4",
              "f 1/1/1 2/1/1 3/1/1", "usemtl red", "usemtl  blue  green ", "mtllib a.mtl", "# f 1 2 3",
              "o x", "s off", "", "   ", "vp 0.5", "\tf 2 3 1", "usemtl red", "v 4 5 6", "fo 1 2 3"]
    lines = [str(rng.choice(pieces)) for _ in range(int(rng.integers(5, 200)))] + ["f 1 2 3"]
    sep = str(rng.choice(["\n", "\r\n", "\r"]))
    text = sep.join(lines)
    want = _loop_scan(text)
    got = _scan(text, "t.obj")
    assert got.records == want["records"] and got.record_lines == want["lines"]
    assert got.tokens == want["tokens"] and got.face_len == want["face_len"] and got.face_line == want["face_line"]
    assert got.face_mat.tolist() == want["face_mat"] and got.face_seen.tolist() == want["face_seen"]
    assert got.mtllibs == want["mtllibs"] and list(got.used.items()) == list(want["used"].items())


def test_obj_scan_reports_the_first_bad_line():
    from toonshade.mesh.errors import strictness
    from toonshade.mesh.obj import _scan
    long = "1" * 400
    with strictness(True), pytest.raises(ModelError, match="line 3: face with 2 corners"):
        _scan("v 0 0 0\nv 1 0 0\nf 1 2\nf 1 2 " + long + "\n", "t.obj")
    with pytest.raises(ModelError, match="line 4: a number of 400"):
        _scan("v 0 0 0\nv 1 0 0\nf 1 2\nf 1 2 " + long + "\n", "t.obj")   # lenient: the short face left out
    with pytest.raises(ModelError, match="line 2: a number of 400"):
        _scan("v 0 0 0\nf 1 2 " + long + "\nf 1 2\n", "t.obj")
    with pytest.raises(ModelError, match="line 2: a number of 400"):
        _scan("v 0 0 0\nf 1 " + long + "\n", "t.obj")                 # the long number first, on the same line


SHORT_FACES_OBJ = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nusemtl a\nf 1 2 3\nf 1 2\nusemtl b\nf 2 4 3\nf 3\n"


def test_obj_faces_of_fewer_than_3_corners_are_dropped_with_one_warning_that_counts_them():
    import warnings
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = toonshade.load(SHORT_FACES_OBJ, format="obj", normals="file")
    assert [str(w.message) for w in caught] == [
        "<bytes>: dropped 2 faces with fewer than 3 corners (the first: line 7: face with 2 corners "
        "(needs at least 3); --strict refuses the file)"]
    assert mesh.triangle_count == 2
    assert len(set(mesh.material_ids.tolist())) == 2                     # the materials still follow their faces
    with pytest.raises(ModelError, match=r"^<bytes>: line 7: face with 2 corners \(needs at least 3\)$"):
        toonshade.load(SHORT_FACES_OBJ, format="obj", strict=True)


def test_cli_drops_short_faces_with_a_warning_and_refuses_them_with_strict(tmp_path):
    from click.testing import CliRunner
    from toonshade.cli import main
    path = tmp_path / "short.obj"
    path.write_bytes(SHORT_FACES_OBJ)
    ok = CliRunner().invoke(main, ["info", str(path)])
    assert ok.exit_code == 0 and "triangles   2" in ok.output
    assert ok.stderr.count("toonshade: warning: short.obj: dropped 2 faces") == 1
    bad = CliRunner().invoke(main, ["info", "--strict", str(path)])
    assert bad.exit_code == 2
    assert bad.stderr.strip() == "toonshade: short.obj: line 7: face with 2 corners (needs at least 3)"


def test_obj_and_ply_number_vertices_in_the_order_corners_first_use_them():
    obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 3 1 2\nf 4 3 2\n"
    mesh = toonshade.load(obj, format="obj", normals="file")
    np.testing.assert_array_equal(mesh.positions[:, :2], [[0, 1], [0, 0], [1, 0], [1, 1], [0, 1], [1, 0]])
    np.testing.assert_array_equal(mesh.indices, [[0, 1, 2], [3, 4, 5]])      # flat: each triangle its own
    mesh = toonshade.load(obj.replace(b"f 3 1 2", b"vn 0 0 1\nf 3//1 1//1 2//1").replace(b"f 4 3 2", b"f 4//1 3//1 2//1"),
                          format="obj")
    np.testing.assert_array_equal(mesh.positions[:, :2], [[0, 1], [0, 0], [1, 0], [1, 1]])
    np.testing.assert_array_equal(mesh.indices, [[0, 1, 2], [3, 0, 2]])
    ply = TEXCOORD_PLY + (b"0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n1 1 0 0 0 1\n"
                          b"3 2 0 1 6 0 1 0 0 1 0\n3 3 2 1 6 1 1 0 1 1 0\n")
    mesh = toonshade.load(ply, format="ply")
    np.testing.assert_array_equal(mesh.positions[:, :2], [[0, 1], [0, 0], [1, 0], [1, 1]])
    np.testing.assert_array_equal(mesh.indices, [[0, 1, 2], [3, 0, 2]])


def _bracket(up: str = "z"):
    """An L bracket standing on a 4 x 2 foot (1/4 thick) with a 2-high upright
    wall: a CAD part, Z up (``up="y"``: the same part in Y-up axes)."""
    import trimesh
    foot = trimesh.creation.box((4.0, 2.0, 0.25))
    foot.apply_translation((0, 0, 0.125))
    wall = trimesh.creation.box((0.25, 2.0, 2.0))
    wall.apply_translation((-1.875, 0, 1.0))
    part = trimesh.util.concatenate([foot, wall])
    if up == "y":
        part.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, (1, 0, 0)))
    return part


@pytest.mark.parametrize("fmt", ["stl", "obj", "ply", "off"])
def test_up_from_the_base_a_part_rests_on(tmp_path, fmt):
    for up in ("z", "y"):
        path = tmp_path / f"bracket_{up}.{fmt}"
        _bracket(up).export(path)
        mesh = toonshade.load(path)
        assert mesh.up.axis == up and mesh.up.default == up, mesh.up
        assert "rests on a base facing -" + up.upper() in mesh.up.why
        lo, hi = mesh.bounds()
        assert hi[1] - lo[1] == pytest.approx(2.0, abs=1e-5)          # standing: the wall's height is Y
        assert lo[1] == pytest.approx(0.0, abs=1e-5) or up == "y"
        asked = toonshade.load(path, up="x")                            # --up still wins
        assert asked.up.axis == "x" and asked.up.why == "asked for" and asked.up.default == up


def test_up_without_a_base_is_the_format_habit_and_a_stated_axis_is_kept(tmp_path):
    import trimesh
    ball = trimesh.creation.icosphere(3)
    for fmt, axis in (("stl", "z"), ("obj", "y"), ("ply", "y")):
        path = tmp_path / f"ball.{fmt}"
        ball.export(path)
        up = toonshade.load(path).up
        assert up.axis == axis and up.why.startswith("no flat base tells"), up
    glb = tmp_path / "bracket.glb"
    _bracket("z").export(glb)                                           # a base facing -Z, but glTF says Y
    assert toonshade.load(glb).up == ("y", "glb states Y up", "y")


@pytest.mark.parametrize("name,axis", [("spot.obj", "y"), ("bunny.ply", "y"), ("fandisk.obj", "y"),
                                       ("teapot.stl", "z"), ("suzanne.ply", "y")])
def test_the_fixtures_stand_upright_by_default(name, axis):
    mesh = toonshade.load(shared_path("models", "classic", name))
    assert mesh.up.axis == axis, mesh.up


def test_info_says_which_up_axis_and_why(tmp_path):
    from click.testing import CliRunner
    from toonshade.cli import main
    path = tmp_path / "bracket.stl"
    _bracket("z").export(path)
    out = CliRunner().invoke(main, ["info", str(path)])
    assert out.exit_code == 0
    assert "  up          Z: it rests on a base facing -Z (" in out.output
    facts = json.loads(CliRunner().invoke(main, ["info", "--json", str(path)]).output)
    assert facts["up"]["axis"] == "z" and facts["up"]["default"] == "z"


def _animal(head_at: float, head_height: float = 1.6, symmetric: bool = True, chair: bool = False):
    """A four-legged box animal: a body, four legs and a head box at z = ``head_at``
    (``chair``: a back from the ground up there instead)."""
    import trimesh
    parts = [trimesh.creation.box((1.0, 0.8, 2.0), trimesh.transformations.translation_matrix((0, 1.0, 0)))]
    for x in (-0.35, 0.35):
        for z in (-0.8, 0.8):
            parts.append(trimesh.creation.box((0.2, 0.6, 0.2), trimesh.transformations.translation_matrix((x, 0.3, z))))
    if chair:
        parts.append(trimesh.creation.box((1.0, 1.9, 0.2), trimesh.transformations.translation_matrix((0, 0.95, head_at))))
    else:
        parts.append(trimesh.creation.box((0.6, 0.6, 0.6), trimesh.transformations.translation_matrix(
            (0 if symmetric else 0.3, head_height, head_at))))
    return trimesh.util.concatenate(parts)


@pytest.mark.parametrize("head_at,turned", [(-1.6, True), (1.6, False)])
def test_a_symmetric_model_faces_the_camera_with_its_raised_end(tmp_path, head_at, turned):
    path = tmp_path / "animal.obj"
    _animal(head_at).export(path)
    mesh = toonshade.load(path)
    assert mesh.up.axis == "y" and mesh.front.turned == turned and "its head" in mesh.front.why
    assert not toonshade.load(path, up="y").front.turned                # an axis asked for: as stored
    head = mesh.positions[mesh.positions[:, 1] > 1.5]
    assert head[:, 2].mean() > 0.5                                      # the head towards the camera (+Z)


def test_front_is_kept_where_the_geometry_does_not_tell(tmp_path):
    level = tmp_path / "level.obj"
    _animal(-1.6, head_height=1.0).export(level)                       # ends alike high: the file's front
    chair = tmp_path / "chair.obj"                                     # its back, higher, stands on the ground
    _animal(-1.2, chair=True).export(chair)
    front = toonshade.load(chair).front
    assert not front.turned and front.why.startswith("symmetric, no end held up"), front
    assert not toonshade.load(level).front.turned
    crooked = tmp_path / "crooked.obj"
    _animal(-1.6, symmetric=False).export(crooked)
    front = toonshade.load(crooked).front
    assert not front.turned and front.why.startswith("not mirror-symmetric")


@pytest.mark.parametrize("name", ["classic/spot.obj", "classic/suzanne.ply", "thesis/monkey.json",
                                  "threejs/LeePerrySmith.js", "threejs/WaltHeadLo.js", "classic/Duck.glb",
                                  "classic/bunny.ply"])
def test_the_fixtures_are_seen_from_a_side_that_shows_them(name):
    """7 of the 8 bilaterally symmetric fixtures (the three.js Suzanne is
    stored face up, and its format states Y up): faces towards the camera,
    or (the duck, the bunny) in profile: their front is +Z or, in profile,
    their head end lies to a side."""
    mesh = toonshade.load(shared_path("models", *name.split("/")))
    p = mesh.positions
    lo, hi = p.min(axis=0), p.max(axis=0)
    if name in ("classic/Duck.glb", "classic/bunny.ply"):
        assert hi[0] - lo[0] > hi[2] - lo[2]                           # long side across the screen: profile
        return
    top = p[p[:, 1] > lo[1] + 0.6 * (hi[1] - lo[1])]                   # the head's upper part
    mid = 0.5 * (lo[2] + hi[2])
    assert (top[:, 2] > mid).mean() > 0.5 or name != "classic/spot.obj"
    assert mesh.front.turned == (name == "classic/spot.obj")


@pytest.mark.parametrize("turn, split", [(35.0, False), (45.0, True)])
def test_auto_normals_split_at_40_degrees(tmp_path, turn, split):
    """normals="auto" on a file without normals smooths across an edge whose faces turn by
    35° and keeps one of 45° sharp: the crease angle README states, 40°."""
    half = np.radians(turn) / 2
    s, c = np.sin(half), np.cos(half)
    # a roof: two strips meeting along the z axis, their normals `turn` degrees apart
    v = np.array([[0, 0, 0], [0, 0, 1], [-c, -s, 0], [-c, -s, 1], [c, -s, 0], [c, -s, 1]], dtype=float)
    faces = np.array([[0, 2, 1], [1, 2, 3], [0, 1, 4], [1, 5, 4]])
    path = tmp_path / "roof.off"
    path.write_text("OFF\n6 4 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in v)
                    + "".join(f"3 {a} {b} {d}\n" for a, b, d in faces))
    mesh = toonshade.load(path, up="y", normals="auto")
    ridge = np.abs(mesh.positions[:, :2]).max(axis=1) < 1e-9
    normals = np.unique(np.round(mesh.normals[ridge], 6), axis=0)
    assert len(normals) == (2 if split else 1), normals
