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
