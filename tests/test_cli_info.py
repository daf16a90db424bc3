"""`toonshade info`."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

import toonshade
from toonshade.cli import main
from conftest import shared_path


def run(*args):
    return CliRunner().invoke(main, ["info", *map(str, args)])


def test_info_example_text():
    result = run("--example", "spot")
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert "format      obj" in out
    assert "triangles   5,856" in out
    assert "attributes  position, normal, uv" in out
    assert "uv layers   1" in out
    assert "texture 1024x1024" in out
    assert "bounds      min (" in out


def test_info_json_parses_and_matches_load():
    path = shared_path("models", "classic", "Duck.glb")
    result = run(path, "--json")
    assert result.exit_code == 0, result.output
    facts = json.loads(result.stdout)
    mesh = toonshade.load(path)
    assert facts["format"] == "glb" and facts["file"] == str(path)
    assert facts["triangles"] == mesh.triangle_count and facts["vertices"] == mesh.vertex_count
    assert facts["attributes"] == ["position", "normal", "uv"] and facts["uv_layers"] == 1
    assert facts["materials"][0]["texture"] == [512, 512]
    assert facts["materials"][0]["triangles"] == mesh.triangle_count
    lo, hi = mesh.bounds()
    assert facts["bounds"]["min"] == pytest.approx(lo.tolist(), abs=1e-5)
    assert facts["bounds"]["max"] == pytest.approx(hi.tolist(), abs=1e-5)


def test_info_multi_material_counts(tmp_path):
    (tmp_path / "m.mtl").write_text("newmtl a\nKd 1 0 0\nnewmtl b\nKd 0 1 0\n")
    (tmp_path / "m.obj").write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                    "usemtl a\nf 1 2 3\nf 2 4 3\nusemtl b\nf 1 2 4\n")
    facts = json.loads(run(tmp_path / "m.obj", "--json").stdout)
    assert [(m["name"], m["color"], m["triangles"]) for m in facts["materials"]] == \
        [("a", [1, 0, 0], 2), ("b", [0, 1, 0], 1)]
    assert "material_id" in facts["attributes"]


def test_info_bad_model_exits_2_with_one_line(tmp_path):
    data = shared_path("models", "classic", "teapot.stl").read_bytes()
    (tmp_path / "t.stl").write_bytes(data[:1000])
    result = run(tmp_path / "t.stl")
    assert result.exit_code == 2
    assert result.stderr.strip().splitlines() == [
        "toonshade: t.stl: triangle 18 (byte 984): truncated binary STL: the header says 894 triangles "
        "(44,784 bytes), the file has 1,000 bytes"]
    assert result.stdout == ""


@pytest.mark.parametrize("args, message", [
    (["nowhere.obj"], "toonshade: nowhere.obj: no such file"),
    (["--example", "cow"], "toonshade: no example model named 'cow' (known: spot, teapot, torus_knot)"),
])
def test_info_errors(args, message):
    result = run(*args)
    assert result.exit_code == 2
    assert result.stderr.strip() == message


def test_info_needs_exactly_one_model(tmp_path):
    assert run().exit_code == 2
    result = run(tmp_path / "x.obj", "--example", "spot")
    assert result.exit_code == 2 and "either MODEL or --example" in result.stderr


def test_info_list_examples():
    result = run("--list-examples", "--json")
    assert sorted(json.loads(result.stdout)) == ["spot", "teapot", "torus_knot"]


def test_info_reports_warnings(tmp_path):
    (tmp_path / "a.obj").write_text("mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n")
    result = run(tmp_path / "a.obj")
    assert result.exit_code == 0
    assert "toonshade: warning: a.obj: material library 'gone.mtl' not found" in result.stderr


def test_console_script_garbage_is_one_line_no_traceback(tmp_path):
    script = Path(sys.executable).with_name("toonshade")
    if not script.exists():
        pytest.skip(f"console script {script} not installed (pip install -e .)")
    (tmp_path / "junk.glb").write_bytes(b"\x00" * 100)
    proc = subprocess.run([str(script), "info", str(tmp_path / "junk.glb")], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "toonshade: junk.glb: GLB header: missing the 'glTF' magic"
    assert "Traceback" not in proc.stderr


def test_normals_and_up_options_reach_the_loader():
    import json as _json
    from click.testing import CliRunner
    from toonshade.cli import main
    bunny = shared_path("models", "classic", "bunny.ply")
    teapot = shared_path("models", "classic", "teapot.stl")

    def info(*args):
        res = CliRunner().invoke(main, ["info", "--json", *map(str, args)])
        assert res.exit_code == 0, res.output
        return _json.loads(res.stdout)

    assert info(bunny, "--normals", "file")["vertices"] == 3 * 16301          # faceted, as stored
    assert info(bunny)["vertices"] < 16301 * 3 // 2                           # auto: smooth where none
    assert info(bunny, "--crease-angle", "0", "--normals", "auto")["vertices"] > 2.9 * 16301   # all sharp
    y, z = info(teapot, "--up", "y")["bounds"]["size"], info(teapot, "--up", "z")["bounds"]["size"]
    assert info(teapot)["bounds"]["size"] == z                                # Blender's STL: Z up
    assert z[1] == pytest.approx(y[2]) and z[2] == pytest.approx(y[1])
    res = CliRunner().invoke(main, ["info", str(teapot), "--up", "w"])
    assert res.exit_code == 2 and "--up" in res.output


def test_info_json_is_valid_json_whatever_a_reader_left_in_a_colour():
    import json
    import math
    import toonshade
    from toonshade.cli.info import describe
    from toonshade.mesh.mesh import Material
    mesh = toonshade.load(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", format="obj")
    mesh.materials = [Material(name="odd", color=(math.nan, 0.5, 1.0))]
    facts = json.loads(json.dumps(describe(mesh, "x"), allow_nan=False))
    assert facts["materials"][0]["color"] == [None, 0.5, 1.0]
