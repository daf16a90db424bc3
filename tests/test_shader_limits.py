"""A user's shader is measured after the preprocessor before a driver sees it
(toonshade.gl.preprocess): amplifying macros and #include are one line naming
the file and the line; every shader the project ships passes."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import pytest
from click.testing import CliRunner

from toonshade.cli import main
from toonshade.gl.errors import ShaderError
from toonshade.gl.preprocess import check_user_source
from toonshade.mesh.limits import MAX_SHADER_TOKENS

HEAD = "precision mediump float;\n"
BODY = "void main() { float x = 0.0; X gl_FragColor = vec4(x); }\n"


def nested(levels: int, fan: int = 10) -> str:
    lines = ["#define L0 x = x + 1.0;"]
    lines += [f"#define L{k} " + " ".join([f"L{k - 1}"] * fan) for k in range(1, levels + 1)]
    return HEAD + "\n".join(lines) + "\n" + BODY.replace("X", f"L{levels}")


def test_nested_defines_refused_at_their_use():
    source = nested(7)                                     # 10^7 statements from ~250 bytes
    assert len(source) < 400
    with pytest.raises(ShaderError, match=r"^fragment shader, line 10: the preprocessor would expand the shader "
                                          rf"past {MAX_SHADER_TOKENS:,} tokens"):
        check_user_source(source, "fragment")


def test_the_count_is_the_expansion():
    """L3 is 1,000 statements of 6 tokens: under a limit of 6,100 tokens, over one of 5,900."""
    check_user_source(nested(3), "fragment", limit=6100)
    with pytest.raises(ShaderError, match="past 5,900 tokens"):
        check_user_source(nested(3), "fragment", limit=5900)


def test_function_like_macros_count_their_arguments():
    source = HEAD + "#define TWICE(a) a a\n" + "".join(
        f"#define F{k}(a) TWICE(F{k - 1}(a))\n" for k in range(1, 30)).replace("F0(a)", "(a)") + \
        BODY.replace("X", "F29(x = x + 1.0;)")
    with pytest.raises(ShaderError, match="line 32: the preprocessor would expand"):
        check_user_source(source, "fragment")


def test_self_reference_and_comments_do_not_count():
    source = HEAD + "#define x x\n/* " + "#define A x\n" * 5 + "*/\n// #define B A A\n" + BODY.replace("X", "x;")
    check_user_source(source, "fragment", limit=40)


@pytest.mark.parametrize("name", sorted(p.name for p in (resources.files("toonshade") / "shaders").iterdir()
                                        if p.name.endswith((".vert", ".frag"))))
def test_shipped_shaders_pass(name):
    text = (resources.files("toonshade") / "shaders" / name).read_text("utf-8")
    check_user_source(text, "vertex" if name.endswith(".vert") else "fragment", limit=5000)


@pytest.mark.parametrize("body, message", [
    (nested(7), r"line 10: the preprocessor would expand the shader past"),
    (HEAD + '#include "x.glsl"\n' + BODY.replace("X", ""), r"line 2: #include is not available in GLSL ES 1.00"),
    (HEAD + "void main() { gl_FragColor = vec4(1.0) oops; }\n", r"line 2: .*"),
])
def test_cli_names_the_file_and_line(tmp_path, body, message):
    frag = tmp_path / "mine.frag"
    frag.write_text(body)
    vert = Path(str(resources.files("toonshade") / "shaders" / "thesis.vert"))
    result = CliRunner().invoke(main, ["render", "--example", "spot", "--size", "32x32", "--vertex-shader", str(vert),
                                       "--fragment-shader", str(frag), "-o", str(tmp_path / "out.png")])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"toonshade: {frag}: fragment shader, "), lines
    assert __import__("re").search(message, lines[0]), lines[0]
    assert not (tmp_path / "out.png").exists()
