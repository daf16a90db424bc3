"""Styles as data (issue 6): TOML files, presets, --set overrides, clear
errors naming the key, `toonshade styles`, `toonshade render --style x.toml`."""
from __future__ import annotations

import dataclasses

import pytest
from click.testing import CliRunner

from toonshade.cli import main
from toonshade.styles import STYLES, StyleError, Toon, apply_overrides, resolve_style
from toonshade.styles.toml import dump, load, loads

PRESETS = ("thesis", "diffuse", "cel", "ink", "sketch", "gooch")


def test_every_preset_is_registered_with_a_description():
    for name in PRESETS:
        assert name in STYLES
        assert STYLES[name].description
        assert STYLES[name].name == name


@pytest.mark.parametrize("name", PRESETS)
def test_dump_loads_back_to_the_same_style(name):
    style = resolve_style(name)
    text = dump(style)
    again = loads(text, f"{name}.toml")
    assert type(again) is type(style)
    assert again == style
    assert loads(dump(style, comments=False)) == style


def test_style_file_with_base_and_overrides(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('base = "cel"\nbackground = "#102030"\n[lines]\nwidth = 3.5\n[tone]\nbands = 4\n')
    style = resolve_style(str(path))
    assert isinstance(style, Toon)
    assert style.name == "mine"
    assert style.lines.width == 3.5 and style.tone.bands == 4
    assert style.background == pytest.approx((0x10 / 255, 0x20 / 255, 0x30 / 255))
    cel = resolve_style("cel")
    assert style.tone.rim == cel.tone.rim and style.lines.color == cel.lines.color   # the rest from the base


def test_style_file_relative_ramp(tmp_path):
    (tmp_path / "ramps").mkdir()
    path = tmp_path / "r.toml"
    path.write_text('[tone]\nmode = "ramp"\nramp = "ramps/g.png"\n')
    assert load(path).tone.ramp == str(tmp_path / "ramps" / "g.png")


@pytest.mark.parametrize("text, key", [
    ("[lines]\nwidht = 2\n", "lines.widht"),
    ("[lines]\nwidth = -1\n", "lines.width"),
    ("[lines]\nwidth = \"wide\"\n", "lines.width"),
    ("[tone]\nbands = 9\n", "tone.bands"),
    ("[tone]\nbands = 2.5\n", "tone.bands"),
    ("[tone]\nmode = \"stripes\"\n", "tone.mode"),
    ("[tone]\nbands = 3\nthresholds = [0.5]\n", "tone.thresholds"),
    ("[tone]\nthresholds = [0.5, 0.1]\n", "tone.thresholds"),
    ("[tone]\nbands = 2\ncolors = [\"#ff0000\"]\n", "tone.colors"),
    ("[tone]\nshadow_color = \"blue-ish\"\n", "tone.shadow_color"),
    ("[hatching]\nlevels = [0.5]\n", "hatching.levels"),
    ("[hatching]\nspace = \"world\"\n", "hatching.space"),
    ("[paper]\ngrain = 2\n", "paper.grain"),
    ("lines = 3\n", "lines"),
    ("[colour]\nx = 1\n", "colour"),
    ("seed = -1\n", "seed"),
    ("base = \"nope\"\n", "base"),
    ("[lines\n", "TOML"),
])
def test_bad_style_data_names_the_key(text, key):
    with pytest.raises(StyleError) as info:
        loads(text, "bad.toml")
    message = str(info.value)
    assert key in message and "bad.toml" in message, message


def test_set_overrides_on_presets():
    style = apply_overrides(resolve_style("cel"), ["lines.width=3", "tone.bands=3", "tone.colors=#ff0000;#00ff00;#0000ff",
                                                   "tone.thresholds=-0.2,0.3", "lines.scale_with_image=true",
                                                   "hatching.levels=0.5,0.3,0.1", "seed=4", "tone.mode=gooch"])
    assert style.lines.width == 3.0 and style.tone.bands == 3
    assert style.tone.colors == ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    assert style.tone.thresholds == (-0.2, 0.3)
    assert style.lines.scale_with_image is True and style.seed == 4 and style.tone.mode == "gooch"
    assert style.hatching.levels == (0.5, 0.3, 0.1)
    assert type(style) is type(resolve_style("cel")) and style.name == "cel"


@pytest.mark.parametrize("setting, key", [("lines.widht=3", "lines.widht"), ("tone.bands=x", "tone.bands"),
                                          ("tone.bands=12", "tone.bands"), ("tone.mode=x", "tone.mode"),
                                          ("lines.color=#12", "lines.color"), ("nope.width=1", "nope")])
def test_bad_set_names_the_key(setting, key):
    with pytest.raises(StyleError, match=key.replace(".", r"\.")):
        apply_overrides(resolve_style("cel"), [setting])


def test_presets_are_not_shared_between_resolves():
    a = resolve_style("cel")
    a.lines.width = 9.0
    assert resolve_style("cel").lines.width != 9.0


def test_fields_are_documented():
    style = resolve_style("cel")
    for group in (style, style.lines, style.tone, style.hatching, style.paper):
        for f in dataclasses.fields(group):
            if f.name in ("color", "background", "light"):
                continue
            assert f.metadata.get("doc"), f"{type(group).__name__}.{f.name} has no doc"


def test_cli_styles_lists_presets():
    result = CliRunner().invoke(main, ["styles"])
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    for name in PRESETS:
        assert any(line.split()[0] == name and len(line.split()) > 2 for line in lines), name


def test_cli_styles_show_prints_loadable_toml(tmp_path):
    result = CliRunner().invoke(main, ["styles", "--show", "cel", "--set", "lines.width=3"])
    assert result.exit_code == 0, result.output
    assert "[lines]" in result.output and "[tone]" in result.output and "# " in result.output
    style = loads(result.output)
    assert style.lines.width == 3.0 and style.name == "cel"


def test_cli_styles_unknown_name():
    result = CliRunner().invoke(main, ["styles", "--show", "nope"])
    assert result.exit_code == 2
    assert "nope" in result.output


def test_cli_render_with_style_file_and_set(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('base = "ink"\n[lines]\nwidth = 3\n')
    out = tmp_path / "o.png"
    result = CliRunner().invoke(main, ["render", "--example", "torus_knot", "--style", str(path), "--set",
                                       "tone.bands=3", "--set", "tone.mode=bands", "--size", "96x96", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert out.exists()
    bad = CliRunner().invoke(main, ["render", "--example", "torus_knot", "--style", "cel", "--set", "lines.widht=3",
                                    "--size", "96x96", "-o", str(out)])
    assert bad.exit_code == 2 and "lines.widht" in bad.output


@pytest.mark.parametrize("name", PRESETS)
def test_presets_pickle(name):
    import pickle
    style = apply_overrides(resolve_style(name), ["background=#102030"])
    again = pickle.loads(pickle.dumps(style))
    assert type(again) is type(style) and again == style and again.name == style.name
