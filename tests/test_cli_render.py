"""`toonshade render`: output, options, and one-line errors with exit 2."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from toonshade.cli import main
from toonshade.image import load_png

from conftest import shared_path


def run(*args, cwd=None):
    runner = CliRunner()
    if cwd is None:
        return runner.invoke(main, ["render", *map(str, args)])
    old = os.getcwd()
    os.chdir(cwd)
    try:
        return runner.invoke(main, ["render", *map(str, args)])
    finally:
        os.chdir(old)


def test_render_writes_png_and_prints_its_path(tmp_path):
    model = shared_path("models", "thesis", "monkey.json")
    out = tmp_path / "m.png"
    res = run(model, "-o", out, "--size", "120x100", "--yaw", "30", "--ssaa", "2", "--transparent")
    assert res.exit_code == 0, res.output
    assert res.output.strip() == str(out)
    img = load_png(out)
    assert img.shape == (100, 120, 4) and img[0, 0, 3] == 0 and img[50, 60, 3] == 255


def test_default_output_is_model_stem_in_cwd(tmp_path):
    model = shared_path("models", "classic", "teapot.stl")
    res = run(model, "--size", "40x30", "--style", "diffuse", cwd=tmp_path)
    assert res.exit_code == 0, res.output
    assert (tmp_path / "teapot.png").exists()


def test_options_reach_the_renderer(tmp_path):
    model = shared_path("models", "classic", "bunny.ply")
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert run(model, "-o", a, "--size", "64x64", "--style", "diffuse", "--background", "#102030").exit_code == 0
    assert load_png(a)[0, 0].tolist() == [0x10, 0x20, 0x30, 255]
    res = run(model, "-o", b, "--size", "64x64", "--style", "diffuse", "--color", "#ff0000",
              "--light", "0,1,2.5", "--camera", "fit", "--pitch", "10")
    assert res.exit_code == 0, res.output
    img = load_png(b)
    model_px = img[(img[..., :3] != [0xEE, 0xEE, 0xFA]).any(axis=2)]
    assert (model_px[:, 1] <= 5).all() and model_px[:, 0].max() > 200


def test_set_overrides_a_style_parameter(tmp_path):
    model = shared_path("models", "thesis", "monkey.json")
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert run(model, "-o", a, "--size", "100x90", "--style", "thesis").exit_code == 0
    assert run(model, "-o", b, "--size", "100x90", "--style", "thesis", "--set", "threshold=0.5",
               "--set", "edge_color=#ff0000").exit_code == 0
    black = lambda img: (img[..., :3] == 0).all(axis=2).sum()
    assert black(load_png(b)) < black(load_png(a)) / 2
    res = run(model, "-o", b, "--set", "thickness=3")
    assert res.exit_code == 2 and "no parameter 'thickness'" in res.output


def test_user_shaders(tmp_path):
    from toonshade.protocol import default_shaders
    vs, fs = default_shaders()
    (tmp_path / "v.glsl").write_text(vs)
    (tmp_path / "f.glsl").write_text(fs)
    model = shared_path("models", "thesis", "monkey.json")
    res = run(model, "-o", tmp_path / "u.png", "--size", "100x90",
              "--vertex-shader", tmp_path / "v.glsl", "--fragment-shader", tmp_path / "f.glsl")
    assert res.exit_code == 0, res.output
    assert run(model, "-o", tmp_path / "t.png", "--size", "100x90", "--style", "thesis").exit_code == 0
    assert np.array_equal(load_png(tmp_path / "u.png"), load_png(tmp_path / "t.png"))


def test_shader_error_is_one_line_exit_2(tmp_path):
    from toonshade.protocol import default_shaders
    vs, fs = default_shaders()
    lines = fs.splitlines()
    n = next(i for i, l in enumerate(lines) if "vec3 n = normalize(vNormal);" in l)
    lines[n] = lines[n].replace("vNormal", "vNormall")
    (tmp_path / "v.glsl").write_text(vs)
    (tmp_path / "f.glsl").write_text("\n".join(lines) + "\n")
    model = shared_path("models", "thesis", "monkey.json")
    res = run(model, "--vertex-shader", tmp_path / "v.glsl", "--fragment-shader", tmp_path / "f.glsl",
              "-o", tmp_path / "x.png")
    assert res.exit_code == 2
    assert res.output.strip() == f"toonshade: {tmp_path / 'f.glsl'}: fragment shader, line {n + 1}: 'vNormall' undeclared"
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("args,expected", [
    (["{bad}"], "bad.json"),
    (["{bad}", "--size", "0x10"], "size"),
    (["{bad}", "--style", "nope"], None),
    (["{model}", "--size", "99999x10"], "exceeds this GL driver's limit"),
    (["{model}", "--ssaa", "7"], "ssaa"),
    (["{model}", "--color", "green"], "colour"),
    (["--example", "spot", "{model}"], "one of the two"),
])
def test_bad_input_exits_2_with_one_clear_line(tmp_path, args, expected):
    bad = tmp_path / "bad.json"
    bad.write_text('{"vertices": [0, 0, 0], "faces": [0, 0, 0, 5')
    model = shared_path("models", "classic", "teapot.stl")
    args = [a.format(bad=bad, model=model) for a in args]
    res = run(*args, "-o", tmp_path / "o.png")
    assert res.exit_code == 2
    assert "Traceback" not in res.output
    if expected:
        assert expected in res.output
    if args[0] == str(bad) and len(args) == 1:
        assert len(res.output.strip().splitlines()) == 1


def test_real_process_unknown_style_is_one_line(tmp_path):
    model = shared_path("models", "classic", "teapot.stl")
    script = Path(sys.executable).with_name("toonshade")
    if not script.exists():
        pytest.skip(f"the toonshade script is not installed next to {sys.executable}")
    proc = subprocess.run([str(script), "render", str(model), "--style", "nope", "-o", str(tmp_path / "o.png")],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["toonshade: unknown style 'nope' (presets: "
                                                + ", ".join(__import__("toonshade.styles").styles.names()) + ")"]


def test_no_opengl_is_one_actionable_line(tmp_path, monkeypatch):
    monkeypatch.setenv("TOONSHADE_GL", "x11")
    monkeypatch.delenv("DISPLAY", raising=False)
    model = shared_path("models", "classic", "teapot.stl")
    res = run(model, "-o", tmp_path / "o.png")
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and "no OpenGL" in lines[0] and "apt-get install" in lines[0]
    assert not (tmp_path / "o.png").exists()


def test_one_unit_for_angles_degrees_in_cli_api_and_camera_file(tmp_path):
    """--yaw/--pitch, Renderer.render(yaw=, pitch=) and a camera file's turn
    are all degrees: the three give the same picture."""
    import json

    import toonshade
    model = shared_path("models", "classic", "teapot.stl")
    out, cam = tmp_path / "t.png", tmp_path / "t.json"
    res = run(model, "-o", out, "--size", "96x80", "--style", "diffuse", "--yaw", "40", "--pitch", "25",
              "--save-camera", cam)
    assert res.exit_code == 0, res.output
    turn = json.loads(cam.read_text())["turn"]
    assert (turn["yaw"], turn["pitch"]) == (40.0, 25.0)
    with toonshade.Renderer(96, 80) as r:
        api = r.render(toonshade.load(model), style="diffuse", yaw=40, pitch=25)
        other = r.render(toonshade.load(model), style="diffuse", yaw=40.0 * 3.141592653589793 / 180, pitch=25)
    assert np.array_equal(load_png(out), api)
    assert not np.array_equal(api, other)                 # a value in radians would turn it by under a degree
    again = tmp_path / "again.png"
    assert run(model, "-o", again, "--style", "diffuse", "--camera", cam).exit_code == 0
    assert np.array_equal(load_png(again), api)
