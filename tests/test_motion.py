"""glTF clips played (toonshade.motion, toonshade.mesh.gltf_rig): known answers on generated
files, the interpolations, hostile files, the `animate` command, lines in motion."""
from __future__ import annotations

import math

import numpy as np
import pytest

from gltf_files import bent_cylinder, edited, morph_box, moving_boxes
from toonshade.mesh.errors import ModelError
from toonshade.motion import ClipError, load_animation, sample
from toonshade.mesh.gltf_rig import Channel


def top(mesh):
    return mesh.positions[-12:].astype(float).mean(axis=0)       # the tube's last ring


@pytest.mark.parametrize("interp", ["LINEAR", "CUBICSPLINE"])
def test_a_skinned_tube_bends_about_its_second_joint(interp):
    anim = load_animation(bent_cylinder(interp), "tube.glb")
    assert anim.clips == ["bend"]
    np.testing.assert_allclose(top(anim.mesh_at(0.0)), (0, 2, 0), atol=1e-6)
    np.testing.assert_allclose(top(anim.mesh_at(1.0)), (-1, 1, 0), atol=1e-6)   # 90 degrees about the elbow
    half = top(anim.mesh_at(0.5))
    np.testing.assert_allclose(half, (-math.sin(math.pi / 4), 1 + math.cos(math.pi / 4), 0), atol=1e-6)
    low = anim.mesh_at(1.0).positions[:12].astype(float)                         # the root's ring stays
    np.testing.assert_allclose(low, anim.rest.positions[:12], atol=1e-6)
    n = anim.mesh_at(1.0).normals[-12:].astype(float)
    np.testing.assert_allclose(n[0], (0, 1, 0), atol=1e-5)                       # (1, 0, 0) turned 90 degrees
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1, atol=1e-5)


def test_a_morph_target_blends_linearly_and_a_step_clip_jumps():
    anim = load_animation(morph_box(), "box.glb")
    assert anim.clips == ["grow", "jump"]
    assert anim.mesh_at(0.25, "grow").positions[:, 1].max() == pytest.approx(1.25)
    assert anim.mesh_at(0.49, "jump").positions[:, 1].max() == pytest.approx(1.0)
    assert anim.mesh_at(0.5, "jump").positions[:, 1].max() == pytest.approx(2.0)
    assert anim.mesh_at(0.25, 1).positions[:, 1].max() == pytest.approx(1.0)      # by number
    assert anim.mesh_at(0.0).positions[:, 2].min() == pytest.approx(0.5)          # its node's translation
    with pytest.raises(ClipError, match="no clip 'walk'.*'grow', 'jump'"):
        anim.mesh_at(0.0, "walk")


def test_node_animation_moves_children_with_their_parent():
    anim = load_animation(moving_boxes(), "boxes.glb")
    m = anim.mesh_at(0.25)
    np.testing.assert_allclose(m.positions[:8].mean(axis=0), (0.5, 0, 0), atol=1e-6)
    np.testing.assert_allclose(m.positions[8:].mean(axis=0), (0.5, 1.5, 0), atol=1e-6)
    turned = m.positions[8:] - m.positions[8:].mean(axis=0)
    np.testing.assert_allclose(np.abs(turned[:, [0, 2]]).max(), math.sqrt(0.5), atol=1e-6)    # 45 of 180 degrees
    lo, hi = anim.bounds()
    assert lo[0] == pytest.approx(-0.5) and hi[0] == pytest.approx(2.5)


def test_poses_share_the_rest_layout():
    anim = load_animation(bent_cylinder(), "tube.glb")
    m = anim.mesh_at(0.3)
    assert m.rest is anim.rest and anim.rest.rest is None
    assert np.array_equal(m.indices, anim.rest.indices) and m.vertex_count == anim.rest.vertex_count


def channel(path, times, values, how):
    return Channel(0, path, np.asarray(times, float), np.asarray(values, float), how)


def test_sampling_holds_the_ends_and_interpolates_between():
    c = channel("translation", [1.0, 2.0], [[0, 0, 0], [2, 4, 6]], "LINEAR")
    np.testing.assert_allclose(sample(c, 0.0), (0, 0, 0))
    np.testing.assert_allclose(sample(c, 1.5), (1, 2, 3))
    np.testing.assert_allclose(sample(c, 9.0), (2, 4, 6))
    s = channel("scale", [0.0, 1.0], [[1, 1, 1], [3, 3, 3]], "STEP")
    np.testing.assert_allclose(sample(s, 0.99), (1, 1, 1))
    # cubic: value 0 -> 1 with tangents 0 is smoothstep; tangents scale by the key interval
    cs = channel("translation", [0.0, 2.0], [[[0] * 3, [0] * 3, [0] * 3], [[0] * 3, [1] * 3, [0] * 3]], "CUBICSPLINE")
    np.testing.assert_allclose(sample(cs, 0.5), [3 * 0.25 ** 2 - 2 * 0.25 ** 3] * 3)
    ct = channel("translation", [0.0, 2.0], [[[0] * 3, [0] * 3, [1] * 3], [[1] * 3, [2] * 3, [0] * 3]], "CUBICSPLINE")
    np.testing.assert_allclose(sample(ct, 1.0), [1.0] * 3)                     # the line v = t (tangent 1/s)


def test_rotations_slerp_the_shorter_way():
    q0 = (0, 0, 0, 1)
    q1 = (0, 0, -math.sin(math.radians(170) / 2), -math.cos(math.radians(170) / 2))   # 170 degrees, sign flipped
    q = sample(channel("rotation", [0, 1], [q0, q1], "LINEAR"), 0.5)
    assert abs(2 * math.degrees(math.acos(min(1.0, abs(q[3]))))) == pytest.approx(85.0, abs=1e-6)
    assert np.linalg.norm(q) == pytest.approx(1.0)


def skinned(change):
    return edited(bent_cylinder(), change)


@pytest.mark.parametrize("change, place", [
    (lambda d: d["nodes"][2].update(children=[1]), "child of node 2"),                         # a cycle
    (lambda d: d["nodes"][2].update(children=[2]), "its own child"),
    (lambda d: d["skins"][0].update(joints=[1, 99]), "skins[0].joints[1]"),
    (lambda d: d["skins"][0].update(joints=[1]), "JOINTS_0"),                                  # joint 1 of 1
    (lambda d: d["accessors"][0].update(count=10 ** 9), "accessors[0]"),                       # past its view
    (lambda d: d["bufferViews"][0].update(byteLength=10 ** 9), "bufferViews[0]"),
    (lambda d: d["animations"][0]["samplers"][0].update(interpolation="BEZIER"), "samplers[0].interpolation"),
    (lambda d: d["animations"][0]["channels"][0]["target"].update(path="colour"), "target.path"),
    (lambda d: d["animations"][0]["channels"][0]["target"].update(node=7), "target.node"),
    (lambda d: d["skins"][0].update(joints=list(range(3)) * 2000), "skins[0].joints"),       # past MAX_JOINTS
    (lambda d: d["meshes"][0]["primitives"][0].update(indices=42), "indices"),
    (lambda d: d["nodes"][0].update(translation=[0, "a", 0]), "nodes[0].translation"),
])
def test_hostile_files_are_one_line_naming_the_place(change, place):
    with pytest.raises(ModelError) as err:
        load_animation(skinned(change), "bad.glb")
    text = str(err.value)
    assert text.startswith("bad.glb: ") and place in text and "\n" not in text, text


def test_nan_keys_and_times_out_of_order_are_refused():
    def nan_time(d):
        view = d["bufferViews"][d["accessors"][d["animations"][0]["samplers"][0]["input"]]["bufferView"]]
        view["byteOffset"] = d["bufferViews"][0]["byteOffset"]          # the times read from the positions
    with pytest.raises(ModelError, match="samplers\\[0\\].input"):
        load_animation(skinned(nan_time), "bad.glb")
    glb = bytearray(bent_cylinder())
    out = glb.rfind(np.array([0.0, 0.0, 0.0, 1.0], "<f4").tobytes())          # the first rotation key
    glb[out:out + 4] = np.array([np.nan], "<f4").tobytes()
    with pytest.raises(ModelError, match="not a finite number"):
        load_animation(bytes(glb), "nan.glb")


def test_weights_are_normalised_and_negative_ones_refused():
    glb = bent_cylinder()
    anim = load_animation(glb, "tube.glb")
    w = anim.rig.parts[0].weights
    np.testing.assert_allclose(w.sum(axis=1), 1.0)
    raw = bytearray(glb)
    ones = np.array([1.0, 0.0, 0.0, 0.0], "<f4").tobytes()
    at = raw.find(ones)
    raw[at:at + 16] = np.array([2.0, 0.0, 0.0, 0.0], "<f4").tobytes()       # a row summing to 2
    np.testing.assert_allclose(load_animation(bytes(raw), "t.glb").rig.parts[0].weights.sum(axis=1), 1.0)
    raw[at:at + 16] = np.array([-1.0, 0.0, 0.0, 0.0], "<f4").tobytes()
    with pytest.raises(ModelError, match="negative weight"):
        load_animation(bytes(raw), "t.glb")


def test_a_file_that_does_not_move_says_so():
    anim = load_animation(edited(morph_box(), lambda d: d.pop("animations")), "still.glb")
    with pytest.raises(ClipError, match="no animation clips"):
        anim.times()


def test_frame_times_and_the_loop():
    anim = load_animation(bent_cylinder(), "tube.glb")
    assert len(anim.times(fps=10)) == 11 and len(anim.times(fps=10, loop=True)) == 10
    with pytest.raises(ClipError, match="fps"):
        anim.times(fps=0)
    with pytest.raises(ClipError, match="finite"):
        anim.mesh_at(float("nan"))


def near(a: np.ndarray, b: np.ndarray) -> float:
    """The share of ``a``'s pixels within a pixel of ``b``'s."""
    grown = b.copy()
    for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1)):
        grown |= np.roll(np.roll(b, dy, axis=0), dx, axis=1)
    return float((a & grown).sum() / max(a.sum(), 1))


def test_a_pose_draws_the_lines_of_the_same_mesh_made_anew():
    """Lines in motion: the topology of a pose on its rest pose's edges draws what a topology
    made from the posed positions alone draws."""
    from dataclasses import replace

    from toonshade import Renderer
    from toonshade.motion import clip_camera
    anim = load_animation(bent_cylinder(degrees=100.0), "tube.glb")
    cam = clip_camera(anim, None, 30.0, 1.0)
    with Renderer(256, 256) as r:
        for t in (0.0, 0.4, 1.0):
            posed = anim.mesh_at(t)
            a = r.render(posed, style="ink", camera=cam)[..., :3].min(axis=2) < 80
            b = r.render(replace(posed, rest=None), style="ink", camera=cam)[..., :3].min(axis=2) < 80
            assert a.sum() > 300
            assert near(a, b) > 0.99 and near(b, a) > 0.99, t
        # and they move: the bent tube's lines are where the straight tube's are not
        first = r.render(anim.mesh_at(0.0), style="ink", camera=cam)[..., :3].min(axis=2) < 80
        last = r.render(anim.mesh_at(1.0), style="ink", camera=cam)[..., :3].min(axis=2) < 80
        assert (first & last).sum() < 0.5 * last.sum()


def test_animate_writes_the_clip(tmp_path):
    import imageio.v3 as iio
    from click.testing import CliRunner

    from toonshade.cli import main
    model = tmp_path / "tube.glb"
    model.write_bytes(bent_cylinder())
    out = tmp_path / "tube.gif"
    res = CliRunner().invoke(main, ["animate", str(model), "-o", str(out), "--fps", "5", "--size", "96x96",
                                    "--style", "cel", "-q"])
    assert res.exit_code == 0, res.output
    frames = iio.imread(out)
    assert len(frames) == 6
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 1.0
    looped = tmp_path / "loop"
    res = CliRunner().invoke(main, ["animate", str(model), "-o", str(looped), "--fps", "5", "--size", "64x64",
                                    "--loop", "-q"])
    assert res.exit_code == 0, res.output
    assert len(list(looped.glob("*.png"))) == 5


@pytest.mark.parametrize("args, message", [
    (["--clip", "walk"], "no clip 'walk'"),
    (["--example", "spot"], "--example is not for animate"),
    (["--normals", "flat"], "--normals is not for animate"),
    (["--fps", "0"], "fps must be a positive number"),
])
def test_animate_refuses_in_one_line(tmp_path, args, message):
    import subprocess
    import sys
    model = tmp_path / "tube.glb"
    model.write_bytes(bent_cylinder())
    res = subprocess.run([sys.executable, "-c", "from toonshade.cli import main; main()", "animate", str(model), "-o", str(tmp_path / "x.gif"),
                          *args], capture_output=True, text=True)
    assert res.returncode == 2, res.stderr
    assert message in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert not (tmp_path / "x.gif").exists()


def test_a_poses_topology_is_the_one_made_from_its_positions():
    """Edges and kinds (compared through the mesh's own vertex numbers, the welded ones being
    a matter of order), faces' and every corner's fan normal."""
    import importlib
    from dataclasses import replace
    topo = importlib.import_module("toonshade.lines.topology")
    anim = load_animation(bent_cylinder(degrees=100.0), "tube.glb")
    posed = anim.mesh_at(0.6)
    a, b = topo.topology(posed, 60.0), topo.topology(replace(posed, rest=None), 60.0)

    def canon(t):
        rep = np.zeros(t.vertex_count, np.int64)
        rep[t.welded] = np.arange(len(t.welded))
        ev = np.sort(rep[t.edge_vertices], axis=1)
        order = np.lexsort((ev[:, 1], ev[:, 0]))
        kinds = np.full(t.edge_count, -1)
        kinds[t.static_edges] = t.static_kind
        return ev[order], t.dihedral[order], kinds[order]

    (ea, da, ka), (eb, db, kb) = canon(a), canon(b)
    assert np.array_equal(ea, eb) and np.array_equal(ka, kb)
    # the creases are the rest pose's, and so the dihedral angles they were judged by
    np.testing.assert_allclose(da, canon(topo.topology(anim.rest, 60.0))[1], atol=1e-9)
    assert not np.allclose(da, db, equal_nan=True)                    # (the pose's own differ: it bends)
    np.testing.assert_allclose(a.face_normals, b.face_normals, atol=1e-9)
    np.testing.assert_allclose(a.fan_normals[a.fan_of_corner], b.fan_normals[b.fan_of_corner], atol=1e-6)
    assert np.allclose(a.fan_d[a.fan_of_corner], b.fan_d[b.fan_of_corner], atol=1e-6)


def test_renderer_frames_plays_a_clip_under_one_camera():
    import toonshade
    anim = toonshade.load_animation(moving_boxes(), "boxes.glb")
    with toonshade.Renderer(96, 80) as r:
        frames = list(r.frames(anim, fps=4, style="diffuse", transparent=True))
    assert len(frames) == 5
    xs = [np.flatnonzero((f[..., 3] > 0).any(axis=0)).mean() for f in frames]
    assert all(b > a for a, b in zip(xs, xs[1:])), xs          # the boxes slide right; the camera holds
    for f in frames:                                            # and it frames the whole clip: never cut off
        cov = f[..., 3] > 0
        assert not (cov[0].any() or cov[-1].any() or cov[:, 0].any() or cov[:, -1].any())


def test_info_lists_the_clips(tmp_path):
    import json

    from click.testing import CliRunner

    from toonshade.cli import main
    path = tmp_path / "box.glb"
    path.write_bytes(morph_box())
    res = CliRunner().invoke(main, ["info", str(path), "--json"])
    assert res.exit_code == 0, res.output
    clips = json.loads(res.output)["clips"]
    assert [(c["name"], c["end"]) for c in clips] == [("grow", 1.0), ("jump", 0.5)]
    res = CliRunner().invoke(main, ["info", str(path)])
    assert "clips       2: grow (0-1 s), jump (0-0.5 s)" in res.output


def test_a_textured_clip_keeps_its_base_colour_texture_and_uvs_as_the_still_reader_does():
    from conftest import shared_path
    from toonshade import load
    path = shared_path("models", "classic", "Duck.glb")
    rig, still = load_animation(path).rest, load(path, normals="file")
    assert rig.triangle_count == still.triangle_count
    assert np.array_equal(rig.materials[0].texture, still.materials[0].texture)
    np.testing.assert_allclose(rig.uv_layers[0], still.uv_layers[0], atol=1e-6)
    np.testing.assert_allclose(rig.positions, still.positions, atol=1e-6)


def test_a_texture_past_the_limit_is_refused_from_its_header():
    import io

    from PIL import Image

    from gltf_files import Builder
    from toonshade.mesh import limits
    png = io.BytesIO()
    Image.new("RGB", (8, 8), (255, 0, 0)).save(png, "PNG")
    raw = bytearray(png.getvalue())
    import zlib
    raw[16:24] = (100_000).to_bytes(4, "big") + (100_000).to_bytes(4, "big")     # the IHDR claims 1e10 pixels
    raw[29:33] = zlib.crc32(bytes(raw[12:29])).to_bytes(4, "big")
    b = Builder()
    b.bin += bytes(raw)
    b.doc["bufferViews"].append({"buffer": 0, "byteOffset": 0, "byteLength": len(raw)})
    pos = b.accessor(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]))
    b.doc.update({"images": [{"bufferView": 0, "mimeType": "image/png"}], "textures": [{"source": 0}],
                  "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
                  "meshes": [{"primitives": [{"attributes": {"POSITION": pos}, "material": 0}]}],
                  "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]})
    with pytest.raises(ModelError, match="big.glb: images\\[0\\]: texture 0 cannot be read: .*pixels"):
        load_animation(b.glb(), "big.glb")                 # (Pillow's own bomb guard, or ours: the header's size)
    assert 100_000 ** 2 > limits.MAX_TEXTURE_PIXELS


def test_framing_a_long_clip_poses_it_a_bounded_number_of_times(monkeypatch):
    from toonshade import motion
    slow = edited(morph_box(), lambda d: d["animations"].__setitem__(1, d["animations"][0]))
    anim = load_animation(slow, "box.glb")
    anim.rig.clips[0].channels[0].times = np.array([0.0, 600.0])      # ten minutes: 18,001 frames at 30 fps
    calls = []
    real = anim._posed
    monkeypatch.setattr(anim, "_posed", lambda pose: calls.append(1) or real(pose))
    lo, hi = anim.bounds(fps=30.0)
    assert len(calls) == motion.BOUNDS_POSES and hi[1] == pytest.approx(2.0)
    anim.bounds(fps=30.0)
    assert len(calls) == motion.BOUNDS_POSES                         # once per clip and rate


def test_a_camera_of_the_file_follows_its_node():
    from gltf_files import filmed_boxes
    anim = load_animation(filmed_boxes(), "filmed.glb")
    assert anim.cameras == ["dolly"]
    cam = anim.camera_at("dolly", 0.5)
    np.testing.assert_allclose(cam.position, (1.0, 0.5, 6.0), atol=1e-9)
    np.testing.assert_allclose(np.subtract(cam.target, cam.position), (0, 0, -1), atol=1e-9)
    assert cam.fov == pytest.approx(math.degrees(0.6)) and (cam.near, cam.far) == (0.5, 50.0)
    with pytest.raises(ClipError, match="no camera 'crane'.*'dolly'"):
        anim.camera_at("crane")
    from toonshade import Renderer
    with Renderer(96, 80) as r:
        frames = list(r.frames(anim, fps=4, camera="dolly", style="diffuse", transparent=True))
    xs = [np.flatnonzero((f[..., 3] > 0).any(axis=0)).mean() for f in frames]
    assert max(xs) - min(xs) < 3.0, xs              # the camera tracks the sliding box: it stays put on screen


@pytest.mark.parametrize("change, place", [
    (lambda d: d["cameras"][0]["perspective"].update(yfov=-1), "cameras[0].perspective.yfov"),
    (lambda d: d["cameras"][0]["perspective"].update(zfar=0.1), "cameras[0].perspective.zfar"),
    (lambda d: d["cameras"][0].update(type="fisheye"), "cameras[0]"),
    (lambda d: d["nodes"][3].update(camera=5), "nodes[3].camera"),
])
def test_bad_cameras_are_one_line(change, place):
    from gltf_files import filmed_boxes
    with pytest.raises(ModelError) as err:
        load_animation(edited(filmed_boxes(), change), "bad.glb")
    assert place in str(err.value) and "\n" not in str(err.value)


def test_animate_draws_through_the_files_camera(tmp_path):
    from click.testing import CliRunner

    from gltf_files import filmed_boxes
    from toonshade.cli import main
    model = tmp_path / "filmed.glb"
    model.write_bytes(filmed_boxes())
    res = CliRunner().invoke(main, ["animate", str(model), "-o", str(tmp_path / "f"), "--fps", "2", "--size",
                                    "64x64", "--camera", "dolly", "-q"])
    assert res.exit_code == 0, res.output
    res = CliRunner().invoke(main, ["animate", str(model), "-o", str(tmp_path / "g"), "--camera", "crane"])
    assert res.exit_code == 2 and "a camera of filmed.glb (it has: 'dolly')" in res.output
    res = CliRunner().invoke(main, ["info", str(model)])
    assert "cameras     dolly (animate --camera NAME" in res.output


def test_mutated_rigs_are_read_or_refused_in_one_line():
    """Values of the wrong type, range or size anywhere in a glTF's document: a clip, or a
    ModelError / ClipError; never another exception (the CLI's exit 70)."""
    import json
    import random
    import struct

    from gltf_files import filmed_boxes
    bases = [bent_cylinder(), bent_cylinder("CUBICSPLINE"), morph_box(), filmed_boxes()]
    odd = [None, -1, 0, 1, 3, 10 ** 12, -10 ** 12, 1.5, float("nan"), "x", [], {}, [1, 2], {"a": 1}, True,
           [0.0] * 16, 5126, "VEC4", "MAT4"]
    rng = random.Random(25)

    def places(o, at=()):
        items = o.items() if isinstance(o, dict) else enumerate(o[:12]) if isinstance(o, list) else ()
        for k, v in items:
            yield at + (k,)
            yield from places(v, at + (k,))

    for _ in range(400):
        base = rng.choice(bases)
        doc = json.loads(base[20:20 + struct.unpack_from("<I", base, 12)[0]])
        spots = list(places(doc))

        def change(d):
            for _ in range(rng.randint(1, 3)):
                *path, last = rng.choice(spots)
                o = d
                for k in path:
                    o = o[k] if isinstance(o, (dict, list)) and (k in o if isinstance(o, dict) else k < len(o)) else None
                if isinstance(o, dict) or (isinstance(o, list) and last < len(o)):
                    o[last] = rng.choice(odd)
        try:
            anim = load_animation(edited(base, change), "m.glb")
            if anim.clips:
                anim.mesh_at(0.4)
                anim.bounds()
        except (ModelError, ClipError) as exc:
            assert "\n" not in str(exc)


@pytest.mark.parametrize("weight", [0.5, 1.0])
def test_a_poses_feature_tables_are_the_ones_its_own_topology_gives(weight):
    """The rest's edge tables, re-positioned, where every face keeps its area (0.5); where a
    face loses it (1.0: a corner moved onto another), the pose's own."""
    import importlib
    from dataclasses import replace

    from gltf_files import Builder
    topo = importlib.import_module("toonshade.lines.topology")
    features = importlib.import_module("toonshade.lines.features")
    b = Builder()
    quad = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.0]])
    move = np.zeros((4, 3))
    move[3] = (0, -1, 0)                                    # corner 3 onto corner 0
    prim = {"attributes": {"POSITION": b.accessor(quad)}, "indices": b.accessor(np.array([[0], [1], [2], [0], [2], [3]]), 5123),
            "targets": [{"POSITION": b.accessor(move)}]}
    b.doc.update({"scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}], "meshes": [{"primitives": [prim], "weights": [0.0]}],
                  "animations": [{"samplers": [{"input": b.accessor(np.array([[0.0], [1.0]])),
                                                "output": b.accessor(np.array([[0.0], [1.0]]))}],
                                  "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}]}]})
    anim = load_animation(b.glb(), "quad.glb")
    pose = topo.topology(anim.mesh_at(weight), 60.0)
    assert pose.rest is not None and pose.solid.all() == (weight < 1.0)
    own = replace(pose, rest=None)
    for a, b_ in zip(features._face_table(pose), features._face_table(own)):
        np.testing.assert_array_equal(a, b_)
    for a, b_ in zip(features._flat(pose), features._flat(own)):
        np.testing.assert_array_equal(a, b_)


def test_render_draws_a_still_through_the_files_camera(tmp_path):
    """`toonshade render --camera NAME` of a glTF: the file's camera at its rest pose, the model
    as stored (no turning to face the default camera)."""
    from click.testing import CliRunner
    from PIL import Image

    from gltf_files import filmed_boxes
    from toonshade import Renderer, load
    from toonshade.cli import main
    model = tmp_path / "filmed.glb"
    model.write_bytes(filmed_boxes())
    out = tmp_path / "still.png"
    res = CliRunner().invoke(main, ["render", str(model), "-o", str(out), "--size", "96x80", "--camera", "dolly"])
    assert res.exit_code == 0, res.output
    anim = load_animation(model)
    cam = anim.camera_at("dolly", clip=False)
    np.testing.assert_allclose(cam.position, (0.0, 0.5, 6.0), atol=1e-9)      # the crane's, no clip played
    with Renderer(96, 80) as r:
        first = r.render(load(model, up="y"), camera=cam)
        second = r.render(load(model, up="y"), camera=cam)
    got = np.asarray(Image.open(out).convert("RGBA"))
    assert np.array_equal(got, first) or np.array_equal(got, second)
    res = CliRunner().invoke(main, ["render", str(model), "-o", str(out), "--camera", "nope"])
    assert res.exit_code == 2 and "(it has: 'dolly')" in res.output
