"""The Style tab with NiceGUI's simulated user: every parameter of every style (nested groups too),
refused values, saving the whole style, what draws, and turntables that do not hold up the preview."""
from __future__ import annotations

import asyncio
import json

import pytest

from toonshade.studio.params import groups_of, params_of
from toonshade.studio.session import Session
from toonshade.styles import names, resolve_style

from .helpers import draw_with_shaders, session_of, until

pytestmark = pytest.mark.asyncio




def markers_of(p, group: str = "style") -> list[str]:
    base = f"param-{group}-{p.name}"
    if p.kind == "direction":
        return [base + "-azimuth", base + "-elevation"]
    if p.kind == "color" and p.optional:             # a switch; the picker shows once it is off
        return [base + "-own"] + ([base] if p.value is not None else [])
    if p.kind == "vector":
        return [f"{base}-{i}" for i in range(len(p.value))]
    return [base]


def one(user, marker: str):
    found = user.find(marker=marker).elements
    assert len(found) == 1, (marker, found)
    return next(iter(found))


async def open_with_style(user, studio, name: str) -> Session:
    await user.open("/")
    s = session_of(studio)
    await until(lambda: s.last_image is not None, what="the first frame")
    one(user, "top-style").set_value(name)                     # the one place a style is picked
    await until(lambda: s.uses_style and s.style_name == name, what=f"the {name} style")
    return s


async def test_every_parameter_of_every_style_has_a_control(user, studio_app):
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)
    for name in names():
        one(user, "top-style").set_value(name)
        await until(lambda: s.style_name == name, what=name)
        style = resolve_style(name)
        from dataclasses import fields, is_dataclass
        expected = set()
        for f in fields(style):                          # every field, nested ones too
            value = getattr(style, f.name)
            expected |= {f"{f.name}.{g.name}" for g in fields(value)} if is_dataclass(value) else {f.name}
        assert {p.name for p in params_of(s.style_obj)} == expected, name
        for p in params_of(s.style_obj):
            for marker in markers_of(p):
                one(user, marker)
        if any(g.name for g in groups_of(style)):
            for g in groups_of(style):
                one(user, f"group-{g.name or 'general'}")


async def test_editing_nested_cel_parameters_applies_live(user, studio_app):
    studio, _ = studio_app
    s = await open_with_style(user, studio, "cel")
    frames = s.stats.frames
    one(user, "param-style-lines.width").set_value(5.0)
    await until(lambda: s.style_obj.lines.width == pytest.approx(5.0), what="lines.width")
    assert s.frame_request().style.lines.width == pytest.approx(5.0)
    assert s.frame_request().shaders is None
    await until(lambda: s.stats.frames > frames, what="a frame with the new width")
    one(user, "param-style-tone.bands").set_value(3)
    await until(lambda: s.style_obj.tone.bands == 3, what="tone.bands")
    one(user, "param-style-tone.thresholds").set_value("-0.1, 0.4")
    await until(lambda: s.style_obj.tone.thresholds == (-0.1, 0.4), what="tone.thresholds")
    one(user, "param-style-tone.colors").set_value("#ff0000; #00ff00; #0000ff")
    await until(lambda: len(s.style_obj.tone.colors) == 3, what="tone.colors")
    assert s.style_obj.tone.colors[0] == (1.0, 0.0, 0.0)
    one(user, "param-style-tone.mode").set_value("gooch")
    await until(lambda: s.style_obj.tone.mode == "gooch", what="tone.mode")
    one(user, "param-style-tone.rim_lit_only").set_value(False)
    await until(lambda: s.style_obj.tone.rim_lit_only is False, what="tone.rim_lit_only")
    one(user, "param-style-lines.color").set_value("#336699")
    await until(lambda: s.style_obj.lines.color == pytest.approx((0.2, 0.4, 0.6)), what="lines.color")
    one(user, "param-style-hatching.layers").set_value(2)
    await until(lambda: s.style_obj.hatching.layers == 2, what="hatching.layers")
    one(user, "param-style-paper.grain").set_value(0.4)
    await until(lambda: s.style_obj.paper.grain == pytest.approx(0.4), what="paper.grain")
    one(user, "param-style-color-own").set_value(False)          # a base colour instead of the model's own
    await until(lambda: s.style_obj.color is not None, what="a base colour")
    one(user, "param-style-color-own").set_value(True)
    await until(lambda: s.style_obj.color is None, what="the model's own colours")
    one(user, "param-style-light-azimuth").set_value(90)
    await until(lambda: s.style_obj.light[0] > 0.5, what="the light to turn")
    assert type(s.style_obj).name == "cel", "edits keep the preset's class"
    assert s.unsaved and not s.status_text()
    frames = s.stats.frames
    await until(lambda: s.stats.frames > frames, what="frames after the edits")


async def test_a_refused_value_names_the_key_and_keeps_the_last_good_style(user, studio_app):
    studio, _ = studio_app
    s = await open_with_style(user, studio, "cel")
    good = s.style_obj
    field = one(user, "param-style-tone.thresholds")
    field.set_value("0.5, 0.1")                              # cel has 2 bands: one threshold
    await until(lambda: s.param_error is not None, what="the refusal")
    assert "tone.thresholds" in s.param_error
    await user.should_see("style parameter tone.thresholds")
    assert s.style_obj is good
    assert field.props.get("error") and "tone.thresholds" in field.props["error-message"]
    field.set_value("0.5, x")
    await until(lambda: "'x' is not a number" in (s.param_error or ""), what="the parse error")
    one(user, "param-style-tone.light_edge").set_value(-0.5)   # below tone.shadow_edge
    await until(lambda: "tone.light_edge" in (s.param_error or ""), what="the cross-field error")
    assert s.style_obj is good
    frames = s.stats.frames
    s.request()
    await until(lambda: s.stats.frames > frames, what="frames with the last good style")
    field.set_value("0.2")
    await until(lambda: s.param_error is None, what="the error to clear")
    assert s.style_obj.tone.thresholds == (0.2,)
    assert not field.props.get("error")
    await user.should_not_see("style parameter")
    one(user, "param-style-tone.mode").set_value("ramp")          # needs a ramp image: the render says so
    await until(lambda: "tone.ramp" in (s.notice or ""), what="the render error")
    await user.should_see("needs tone.ramp")
    one(user, "param-style-tone.mode").set_value("bands")
    await until(lambda: s.notice is None, what="the render error to clear")
    assert not s.status_text()


async def test_the_whole_nested_style_is_saved_and_restored(user, studio_app):
    studio, new_user = studio_app
    s = await open_with_style(user, studio, "cel")
    one(user, "param-style-lines.width").set_value(6.5)
    one(user, "param-style-tone.thresholds").set_value("0.3")
    one(user, "param-style-hatching.layers").set_value(1)
    await until(lambda: s.style_obj.hatching.layers == 1, what="the edits")
    user.find(marker="save").click()
    await user.should_see("Success")
    saved = json.loads((studio.store.root / "workspace.json").read_text())
    assert saved["style"] == "cel"
    style = saved["params"]["style"]
    assert style["lines"]["width"] == 6.5 and style["tone"]["thresholds"] == [0.3]
    assert style["hatching"]["layers"] == 1 and "grain" in style["paper"] and "color" in style["lines"]
    other = new_user()
    await other.open("/")
    restored = [x for x in studio.sessions if x is not s][0]
    assert restored.style_name == "cel" and restored.style_obj.lines.width == 6.5
    assert restored.style_obj.tone.thresholds == (0.3,) and restored.style_obj.hatching.layers == 1
    assert not restored.unsaved
    assert one(other, "param-style-lines.width").value == 6.5
    assert one(other, "param-style-tone.thresholds").value == "0.3"


async def test_what_draws_is_plain_built_in_style_or_user_shaders(user, studio_app):
    studio, _ = studio_app
    s = await draw_with_shaders(user, studio)
    await user.should_see("user shaders")
    await user.should_not_see(marker="shader-unused-fragment")
    await user.should_see("Pick a built-in style in the top bar's Style")
    one(user, "top-style").set_value("cel")
    await until(lambda: s.style_name == "cel", what="cel")
    await user.should_see("built-in style: cel")
    # one picker for one choice: the Style tab names what draws, it picks nothing
    for marker in ("style-picker", "draw-mode"):
        await user.should_not_see(marker=marker)
    for stage in ("vertex", "fragment"):
        banner = one(user, f"shader-unused-{stage}")
        assert banner.visible
    await user.should_see("Not used: the built-in style 'cel' draws the preview")
    await user.should_see("The Vertex and Fragment shader tabs are not used while it draws")
    one(user, "top-style").set_value("ink")
    await until(lambda: s.style_name == "ink", what="ink")
    await user.should_see("built-in style: ink")
    await user.should_see("Drawing with the built-in style 'ink'")
    user.find(marker="use-shaders-fragment").click()                  # back to the editors' shaders
    await until(lambda: not s.uses_style, what="the user shaders")
    assert s.frame_request().shaders is not None
    await user.should_see("user shaders")
    await user.should_not_see(marker="shader-unused-vertex")
    await user.should_see("Pick a built-in style in the top bar's Style")
    assert one(user, "top-style").value == "editor"


async def test_a_turntable_export_does_not_hold_up_the_preview(user, studio_app):
    studio, _ = studio_app
    s = await open_with_style(user, studio, "cel")
    s.resize(480, 360)
    await asyncio.sleep(0.3)
    seen: list[tuple[int, int]] = []
    await user.should_not_see(marker="export-progress")
    downloads = len(user.download.http_responses)
    user.find(marker="export-gif").click()
    await until(lambda: s.export_progress is not None and s.export_progress[1] > 0, timeout=60,
                what="the export to start drawing")
    await user.should_see(marker="export-progress")
    await user.should_see("GIF ")
    frames = s.stats.frames
    for k in range(3):                           # edits during the export still get their frames
        one(user, "param-style-lines.width").set_value(3.0 + k)
        await until(lambda: s.stats.frames > frames, timeout=10, what="a preview frame during the export")
        frames = s.stats.frames
        if s.export_progress is not None:
            seen.append(s.export_progress[1:])
    assert seen and seen[0][0] < seen[0][1], "the preview only drew after the export"
    await until(lambda: len(user.download.http_responses) > downloads, timeout=120, what="the GIF")
    gif = user.download.http_responses[-1]
    assert gif.content[:6] in (b"GIF89a", b"GIF87a")
    await until(lambda: s.export_progress is None, what="the progress to go")
    await user.should_not_see(marker="export-progress")
    assert studio.worker.pid != studio.export_worker.pid


@pytest.mark.parametrize("preset", names())
async def test_the_studio_checks_values_with_the_styles_own_descriptors(preset):
    """Every typed control of every preset: its value passes as it is; a number past the
    descriptor's range and a wrong kind are refused with the descriptor's own words, the same
    `--set` and style files get (no second rule, no clamping of its own)."""
    from toonshade.studio.params import ParamError, convert
    from toonshade.styles import StyleError
    from toonshade.styles.fields import Range
    style = resolve_style(preset)
    typed = [p for p in params_of(style) if p.descriptor is not None]
    assert typed, preset
    for p in typed:
        if p.kind != "path":
            assert convert(p, p.value) == p.descriptor.check(p.value, p.name), p.name
        if isinstance(p.descriptor, Range) and p.descriptor.hi is not None:
            beyond = p.descriptor.hi + 1
            with pytest.raises(StyleError) as theirs:
                p.descriptor.check(beyond, p.name)
            with pytest.raises(ParamError) as ours:
                convert(p, beyond)
            assert str(ours.value) == str(theirs.value), p.name
