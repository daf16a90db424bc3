"""STEP (OpenCASCADE through cascadio) and COLLADA (pycollada), the `cad` extra: read with
the limits, the up axis from the file or CAD's habit, one line when the extra is missing."""
from __future__ import annotations

import builtins

import numpy as np
import pytest
from click.testing import CliRunner

import toonshade
from toonshade.cli import main
from toonshade.mesh.errors import ModelError
from toonshade.mesh.load import detect_format

from cad_files import collada, iges_box, step_box


def _without(monkeypatch, module: str) -> None:
    real = builtins.__import__

    def refuse(name, *args, **kwargs):
        if name == module or name.startswith(module + "."):
            raise ImportError(f"No module named {name!r}")
        return real(name, *args, **kwargs)
    monkeypatch.setattr(builtins, "__import__", refuse)


def test_step_box_tessellated_in_metres_and_stood_up():
    pytest.importorskip("cascadio", reason="the cad extra (cascadio) is not installed")
    mesh = toonshade.load(step_box(), format="step", up="y")
    assert mesh.source_format == "step" and mesh.triangle_count == 12
    lo, hi = mesh.bounds()
    np.testing.assert_allclose(hi - lo, [0.020, 0.010, 0.005], atol=1e-9)      # millimetres -> metres
    upright = toonshade.load(step_box())                                          # STEP states no axis: Z
    assert upright.up.axis == "z"
    lo, hi = upright.bounds()
    np.testing.assert_allclose(hi - lo, [0.020, 0.005, 0.010], atol=1e-9)


def test_step_renders_and_bad_step_is_one_line(tmp_path):
    pytest.importorskip("cascadio", reason="the cad extra (cascadio) is not installed")
    (tmp_path / "part.stp").write_bytes(step_box())
    out = tmp_path / "part.png"
    r = CliRunner().invoke(main, ["render", str(tmp_path / "part.stp"), "--style", "plotter", "-o", str(out),
                                  "--size", "200x200"])
    assert r.exit_code == 0, r.output
    from PIL import Image
    ink = np.asarray(Image.open(out).convert("L")) < 128
    ys, xs = np.nonzero(ink)
    assert ink.sum() > 300 and xs.max() - xs.min() > 120            # the box's outline and edges, framed
    (tmp_path / "bad.step").write_bytes(b"ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=NONSENSE();\nENDSEC;\n")
    r = CliRunner().invoke(main, ["info", str(tmp_path / "bad.step")])
    assert r.exit_code == 2 and r.output.count("\n") == 1 and "bad.step: STEP:" in r.output, r.output


@pytest.mark.parametrize("unit, scale", [((2, "MM"), 0.001), ((1, "INCH"), 0.0254), ((6, "M"), 1.0)])
def test_iges_box_in_metres_whatever_its_unit(unit, scale):
    """OpenCASCADE gives IGES in millimetres (STEP in metres): both come out in metres."""
    pytest.importorskip("cascadio", reason="the cad extra (cascadio) is not installed")
    mesh = toonshade.load(iges_box(unit=unit), format="iges", up="y")
    assert mesh.source_format == "iges" and mesh.triangle_count == 12
    lo, hi = mesh.bounds()
    np.testing.assert_allclose(hi - lo, np.array([20.0, 10.0, 5.0]) * scale, rtol=1e-6)


def test_iges_renders_by_extension_and_opencascade_prints_nothing(tmp_path, capfd):
    pytest.importorskip("cascadio", reason="the cad extra (cascadio) is not installed")
    (tmp_path / "part.igs").write_bytes(iges_box())
    assert detect_format(b"", tmp_path / "part.igs", "part.igs") == "iges"
    out = tmp_path / "part.png"
    capfd.readouterr()
    r = CliRunner().invoke(main, ["render", str(tmp_path / "part.igs"), "--style", "plotter", "-o", str(out),
                                  "--size", "200x200"])
    assert r.exit_code == 0, r.output
    assert capfd.readouterr().out == ""           # OpenCASCADE's "Total number of loaded entities" silenced
    from PIL import Image
    ink = np.asarray(Image.open(out).convert("L")) < 128
    ys, xs = np.nonzero(ink)
    assert ink.sum() > 300 and xs.max() - xs.min() > 120


def test_step_without_the_extra_says_how_to_get_it(monkeypatch):
    _without(monkeypatch, "cascadio")
    with pytest.raises(ModelError, match=r"^<bytes>: reading STEP needs cascadio \(OpenCASCADE\): "
                                         r"pip install 'toonshade\[cad\]'$"):
        toonshade.load(step_box(), format="step")


def test_collada_instances_colour_and_stated_up():
    pytest.importorskip("collada", reason="the cad extra (pycollada) is not installed")
    mesh = toonshade.load(collada("Z_UP"), format="dae")
    assert mesh.source_format == "dae" and mesh.triangle_count == 24                  # two instances
    assert mesh.up.axis == "z" and "states Z up" in mesh.up.why
    assert {m.color for m in mesh.materials} == {(1.0, 0.0, 0.0)}
    lo, hi = mesh.bounds()
    np.testing.assert_allclose(hi - lo, [4.0, 1.0, 1.0], atol=1e-9)
    assert toonshade.load(collada("Y_UP"), format="dae").up.axis == "y"


@pytest.mark.parametrize("data, message", [
    (collada(prolog='<?xml version="1.0"?><!DOCTYPE COLLADA [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;">]>'),
     r"COLLADA line 1, column \d+: a DOCTYPE \(model files need none"),
    (collada().replace(b"<asset>", b"<asset>" + b"<x>" * 300 + b"</x>" * 300), "XML nested deeper than 256 levels"),
    (collada()[:400], "not well-formed XML"),
])
def test_hostile_collada_is_refused_before_pycollada(data, message):
    pytest.importorskip("collada", reason="the cad extra (pycollada) is not installed")
    with pytest.raises(ModelError, match=message):
        toonshade.load(data, format="dae")


def test_collada_without_the_extra_says_how_to_get_it(monkeypatch):
    _without(monkeypatch, "collada")
    with pytest.raises(ModelError, match=r"reading COLLADA needs pycollada: pip install 'toonshade\[cad\]'"):
        toonshade.load(collada(), format="dae")


def test_formats_detected_by_content():
    assert detect_format(step_box(), None, "x") == "step"
    assert detect_format(collada(), None, "x") == "dae"


@pytest.mark.parametrize("fmt", ["step", "iges", "stl"])
def test_cad_formats_without_a_base_take_z(fmt):
    """A part with no flat base to rest on (a sphere) stands as CAD draws it: Z up."""
    import trimesh
    from toonshade.mesh.orient import default_up, face_areas
    ball = trimesh.creation.icosphere(3)
    axis, why = default_up(ball.vertices, face_areas(ball.vertices, ball.faces), fmt)
    assert axis == "z" and f"{fmt} files are usually Z up" in why
