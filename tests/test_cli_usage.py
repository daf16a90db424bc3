"""Usage errors of every sub-command are one line and exit code 2."""
import pytest
from click.testing import CliRunner

from toonshade.cli import main


@pytest.mark.parametrize("args", [
    ["render", "--size", "abc", "model.obj"],
    ["turntable", "--frames", "abc", "model.obj", "-o", "x.gif"],
    ["no-such-command"],
    ["info", "--no-such-option"],
])
def test_usage_error_is_one_line(args):
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1, result.output
    assert "--help" in lines[0]
    assert "Traceback" not in result.output


def test_help_and_version_exit_zero():
    runner = CliRunner()
    assert runner.invoke(main, ["--help"]).exit_code == 0
    result = runner.invoke(main, ["--version"])
    assert result.exit_code == 0 and "toonshade" in result.output


def test_help_shows_the_real_defaults():
    from click.testing import CliRunner
    from toonshade.cli import main
    text = CliRunner().invoke(main, ["render", "--help"]).output
    assert "[default: cel]" in text                       # the default style, by name
    assert "#eeeefa" not in text                          # no colour of one style given as everyone's
    assert "the style's" in text


def test_the_help_example_of_set_works_with_the_default_style():
    import re
    from toonshade.render import DEFAULT_STYLE
    from toonshade.styles import apply_overrides, resolve_style
    text = " ".join(CliRunner().invoke(main, ["render", "--help"]).output.split())
    example = re.search(r"e\.g\. --set (\S+=\S+?) \(", text).group(1)
    apply_overrides(resolve_style(DEFAULT_STYLE), [example])          # raises where the example is wrong


@pytest.mark.parametrize("typo,want", [("lines.widht", "'lines.width'"), ("tone.treshold", "'tone.thresholds'"),
                                       ("coloor", "'color'")])
def test_a_mistyped_key_suggests_the_nearest(typo, want):
    result = CliRunner().invoke(main, ["render", "--example", "spot", "-o", "x.png", "--set", f"{typo}=3"])
    assert result.exit_code == 2
    line = result.output.strip()
    assert "\n" not in line and f"did you mean {want}" in line and "toonshade styles --show cel" in line


def test_turntable_help_shows_its_default_length():
    from toonshade.animation import frame_count
    text = " ".join(CliRunner().invoke(main, ["turntable", "--help"]).output.split())
    assert f"[default: one turn at 57.3 degrees/s: {frame_count(fps=30)} at 30 fps]" in text
    assert "--speed DEG/S" in text                            # one unit for angles: degrees
