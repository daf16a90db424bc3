"""A style answers for itself: a style file based on any preset, under another name, draws the
same PNG and writes the same SVG as the preset (no caller tests a style's name), and every
front-end loads a model with the normals the style asks for."""
import pytest
from click.testing import CliRunner

from toonshade.cli import main
from toonshade.styles import STYLES


@pytest.mark.parametrize("preset", sorted(STYLES))
def test_a_renamed_preset_draws_and_writes_the_same_bytes(tmp_path, preset):
    renamed = tmp_path / f"mine-{preset}.toml"
    renamed.write_text(f'name = "mine-{preset}"\ndescription = "a copy"\nbase = "{preset}"\n')
    run = CliRunner().invoke
    out = {}
    for style, tag in ((preset, "preset"), (str(renamed), "renamed")):
        for suffix in ("png", "svg"):
            path = tmp_path / f"{tag}.{suffix}"
            res = run(main, ["render", "--example", "spot", "--size", "120x100", "--style", style, "-o", str(path)])
            assert res.exit_code == 0, res.output
            out[tag, suffix] = path.read_bytes()
            if suffix == "svg":
                out[tag, "report"] = res.output.replace(str(path), "")
    assert out["preset", "png"] == out["renamed", "png"]
    assert out["preset", "svg"] == out["renamed", "svg"]
    assert out["preset", "report"] == out["renamed", "report"]       # the pen-travel line, where the style asks


def test_plotter_svg_is_centre_lines_in_pen_order_by_its_own_parameters(tmp_path):
    """The plotter preset's SVG behaviour is its [svg] table: turned off in a file based on it,
    the strokes stay in drawing order and no pen travel is printed."""
    off = tmp_path / "soft.toml"
    off.write_text('name = "soft"\nbase = "plotter"\n[svg]\ncenterlines = false\noptimize = false\n')
    run = CliRunner().invoke
    res = {}
    for style in ("plotter", str(off)):
        path = tmp_path / "x.svg"
        r = run(main, ["render", "--example", "spot", "--size", "120x100", "--style", style, "-o", str(path)])
        assert r.exit_code == 0, r.output
        res[style] = (path.read_text(), r.output)
    plot, soft = res["plotter"], res[str(off)]
    assert "travel" in plot[1] and "travel" not in soft[1]
    assert plot[0] != soft[0]                                     # merged and reordered, or not


def test_the_notebook_loads_with_the_styles_normals():
    """show(path, style="thesis") loads the file's own normals, as the CLI does (r73's), and the
    other styles auto normals: the same vertex counts as `toonshade.load` with normals_for."""
    from conftest import shared_path
    from toonshade import load
    from toonshade.mesh.load import normals_for
    from toonshade.notebook.core import as_mesh, make_style
    path = shared_path("models", "classic", "bunny.ply")
    for style in ("thesis", "cel"):
        obj = make_style(style)
        want = load(path, normals=normals_for(None, obj))
        got = as_mesh(str(path), obj)
        assert got.vertex_count == want.vertex_count, style
    assert as_mesh(str(path), make_style("thesis")).vertex_count != as_mesh(str(path), make_style("cel")).vertex_count
