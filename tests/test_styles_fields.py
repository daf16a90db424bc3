"""Typed style parameters (issue 12): each field's descriptor drives
validation, --set, TOML, the studio's controls, and the one colour parser."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import pytest

from toonshade.studio.params import ParamError, from_hex, params_of, with_value
from toonshade.styles import STYLES, StyleError, apply_overrides, base, resolve_style
from toonshade.styles.fields import (Choice, Color, Flag, Numbers, Range, ServerPath, kind_of, param, parse_color,
                                     parse_hex)
from toonshade.styles.toml import dump, loads


def typed_fields(style):
    """(key, field, value) of every parameter, nested tables walked."""
    for f in dataclasses.fields(style):
        value = getattr(style, f.name)
        if dataclasses.is_dataclass(value):
            for g in dataclasses.fields(value):
                yield f"{f.name}.{g.name}", g, getattr(value, g.name)
        else:
            yield f.name, f, value


@pytest.mark.parametrize("name", list(STYLES))
def test_every_parameter_of_every_preset_is_typed(name):
    style = resolve_style(name)
    for key, f, value in typed_fields(style):
        kind = kind_of(f)
        assert kind is not None, f"{name}: {key} has no descriptor"
        assert kind.check(value, key) == value, f"{name}: {key}'s own value does not pass its check"
        if isinstance(kind, Range):
            lo, hi = kind.slider_range
            assert (kind.lo is None or lo >= kind.lo) and (kind.hi is None or hi <= kind.hi), key


@pytest.mark.parametrize("name", list(STYLES))
def test_set_takes_back_every_value_as_toml_writes_it(name):
    """--set key=<the value as the TOML dump writes it> gives the same style."""
    style = resolve_style(name)
    settings = []
    for key, f, value in typed_fields(style):
        text = kind_of(f).to_toml(value).strip('"').strip("[]")
        if isinstance(kind_of(f), Color) and text.startswith("#") is False and value is not None:
            text = ",".join(repr(c) for c in value)
        settings.append(f"{key}={text}")
    assert apply_overrides(resolve_style(name), settings) == style
    assert loads(dump(style)) == style


def test_slider_and_valid_ranges_are_both_stated():
    cel = resolve_style("cel")
    width = next(p for p in params_of(cel) if p.name == "lines.width")
    assert (width.min, width.max, width.lo, width.hi) == (0.0, 12.0, 0.0, 64.0)
    assert with_value(cel, "lines.width", 40).lines.width == 40.0, "valid beyond the slider"
    with pytest.raises(ParamError, match=r"lines\.width = 100: must be in 0\.0\.\.64\.0"):   # as --set and files
        with_value(cel, "lines.width", 100)
    assert apply_overrides(cel, ["lines.width=40"]).lines.width == 40.0
    with pytest.raises(StyleError, match=r"lines\.width = '65': must be in 0\.0\.\.64\.0"):
        apply_overrides(cel, ["lines.width=65"])
    with pytest.raises(ValueError, match="beyond the valid range"):
        Range(0.0, 1.0, slider=(0.0, 2.0))


def test_a_server_path_is_declared_not_guessed():
    @dataclass
    class Mine:
        caption: str = field(default="", metadata={"doc": "text under the image, from a file"})
        texture: str = param("", "an image on the server", ServerPath())

    kinds = {p.name: p.kind for p in params_of(Mine())}
    assert kinds == {"caption": "text", "texture": "path"}
    assert with_value(Mine(), "caption", "any image file").caption == "any image file"
    with pytest.raises(ParamError, match="texture: files on the server"):
        with_value(Mine(), "texture", "/etc/passwd")
    cel = resolve_style("cel")
    assert kind_of(next(f for f in dataclasses.fields(cel.tone) if f.name == "ramp")) == ServerPath("image")
    with pytest.raises(ParamError, match=r"tone\.ramp"):
        with_value(cel, "tone.ramp", "/etc/passwd")


def test_one_hex_colour_parser():
    assert from_hex is parse_hex and base.parse_color is parse_color
    assert parse_hex("#009980") == pytest.approx((0.0, 0.6, 0.5), abs=1 / 255)
    assert parse_hex("#fff") == (1.0, 1.0, 1.0) == parse_color("fff")
    for bad in ("#12345", "#1234567", "nonsense", ""):
        assert parse_hex(bad) is None
    with pytest.raises(StyleError, match="not a colour"):
        parse_color("#12345", "x")


def test_choices_flags_and_lists_parse_with_their_descriptor():
    thesis = apply_overrides(resolve_style("thesis"), ["depth_bits=16", "original_normals=yes", "bands=-0.5,0,0.9"])
    assert thesis.depth_bits == 16 and thesis.original_normals is True and thesis.bands == (-0.5, 0.0, 0.9)
    with pytest.raises(StyleError, match=r"depth_bits = '12': must be one of 8, 16, 24"):
        apply_overrides(resolve_style("thesis"), ["depth_bits=12"])
    with pytest.raises(StyleError, match=r"bands = \[0\.5, 0\.0, 0\.9\]: expected 3 increasing numbers"):
        apply_overrides(resolve_style("thesis"), ["bands=0.5,0,0.9"])
    with pytest.raises(StyleError, match=r"expected true/false"):
        apply_overrides(resolve_style("cel"), ["lines.creases=maybe"])
    assert Choice(8, 16, 24).check(16, "k") == 16 and Flag().check("true", "k") is True
    assert Numbers(3, 0.0, 1.0).check("0.5 0.3 0.1", "k") == (0.5, 0.3, 0.1)
    depth = next(p for p in params_of(resolve_style("thesis")) if p.name == "depth_bits")
    assert depth.kind == "choice" and depth.choices == (8, 16, 24)
