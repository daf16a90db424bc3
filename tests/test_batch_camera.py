"""Cameras as data: `render --save-camera` / `--camera FILE` reproduce the image bit for bit;
the record's OpenGL matrices and OpenCV K project the model to the same pixels; --view."""
import json

import numpy as np
import pytest
from click.testing import CliRunner

import toonshade
from toonshade.camera_json import ViewCamera, camera_from_record, camera_record, read_cameras
from toonshade.cli import main


def run(*args):
    return CliRunner().invoke(main, ["render", *map(str, args)])


@pytest.mark.parametrize("extra", [
    ["--yaw", "30", "--pitch", "10", "--ssaa", "2"],               # fit camera, turned model
    ["--view", "120,25"],                                          # a view by numbers
    ["--view", "-40,10,6.5"],                                      # ... at a distance
    ["--style", "thesis", "--yaw", "20"],                          # the thesis camera (model about its origin)
])
def test_saved_camera_reproduces_the_image(tmp_path, extra):
    a, b, cam = tmp_path / "a.png", tmp_path / "b.png", tmp_path / "cam.json"
    res = run("--example", "spot", "--size", "160x120", *extra, "-o", a, "--save-camera", cam)
    assert res.exit_code == 0, res.output
    style = extra[1:2] if extra[0] == "--style" else ["cel"]
    ssaa = extra[extra.index("--ssaa"):][:2] if "--ssaa" in extra else []          # a render option, not the camera's
    res = run("--example", "spot", "--style", style[0], *ssaa, "--camera", cam, "-o", b)   # size, turn: the file's
    assert res.exit_code == 0, res.output
    assert a.read_bytes() == b.read_bytes()
    record = json.loads(cam.read_text())
    assert record["width"] == 160 and record["height"] == 120
    assert set(record["conventions"]) >= {"opengl", "opencv"}


def test_record_projects_like_gl_and_opencv():
    mesh = toonshade.examples.load("spot")
    with toonshade.Renderer(96, 64) as r:
        cam, model, _ = r.scene_camera(mesh, "cel", yaw=40, pitch=12)
        img = r.render(mesh, "cel", yaw=40, pitch=12)
    rec = camera_record(cam, 96, 64, model, yaw=40, pitch=12)
    assert rec["turn"] == {"yaw": 40.0, "pitch": 12.0, "roll": 0.0}               # degrees, as render() takes them
    p = np.c_[mesh.positions[::97], np.ones(len(mesh.positions[::97]))]
    clip = p @ (np.array(rec["opengl"]["projection"]) @ np.array(rec["opengl"]["view"]) @ np.array(rec["model"])).T
    ndc = clip[:, :3] / clip[:, 3:]
    gl_px = np.c_[(ndc[:, 0] + 1) / 2 * 96, (1 - ndc[:, 1]) / 2 * 64]            # continuous, centres at +0.5
    cv = p @ np.array(rec["opencv"]["object_to_camera"]).T
    assert (cv[:, 2] > 0).all()                                                   # OpenCV: +z in front
    uv = cv[:, :3] @ np.array(rec["opencv"]["K"]).T
    uv = uv[:, :2] / uv[:, 2:]
    np.testing.assert_allclose(uv, gl_px - 0.5, atol=1e-6)
    # the view-axis depth is the OpenCV z, and points project onto the model
    cols, rows = np.clip(gl_px.astype(int), 0, [95, 63]).T
    assert (img[rows, cols, :3] != 255).any(axis=1).mean() > 0.9
    np.testing.assert_allclose(np.array(rec["opencv"]["R"]) @ np.array(rec["eye"]) + rec["opencv"]["t"], 0,
                               atol=1e-9)


def test_view_camera_azimuth_and_distance():
    mesh = toonshade.examples.load("spot")
    front = ViewCamera(0, 0)(mesh, 1.0, np.eye(4))
    side = ViewCamera(90, 0, 5.0)(mesh, 1.0, np.eye(4))
    d = np.subtract(side.position, side.target)
    assert np.linalg.norm(d) == pytest.approx(5.0)
    assert d[0] == pytest.approx(5.0) and abs(d[2]) < 1e-9                      # azimuth 90: from +x
    f = np.subtract(front.position, front.target)
    assert f[2] > 0 and abs(f[0]) < 1e-9


def test_bad_camera_files_name_the_file_and_place(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"eye": [1, 2]}')
    res = run("--example", "spot", "--camera", bad, "-o", tmp_path / "x.png")
    assert res.exit_code == 2 and "bad.json: 'eye' must be 3" in res.output
    many = tmp_path / "cams.json"
    many.write_text(json.dumps([{"eye": [0, 0, 3]}, {"eye": [0, 0, 3], "near": 5, "far": 1}]))
    with pytest.raises(toonshade.ToonshadeError, match=r"cams.json: \[1\]: need 0 < near < far"):
        read_cameras(many)
    res = run("--example", "spot", "--view", "10,95", "-o", tmp_path / "x.png")
    assert res.exit_code == 2 and "--view" in res.output and "elevation" in res.output
    assert not (tmp_path / "x.png").exists()
    with pytest.raises(toonshade.ToonshadeError, match="'framing'"):
        camera_from_record({"eye": [0, 0, 1], "framing": "weird"})
