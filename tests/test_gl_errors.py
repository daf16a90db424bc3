"""ShaderError: driver logs (Mesa, NVIDIA, ANGLE), real compile errors, GL unavailable."""
import pytest

from toonshade import GLUnavailableError, ShaderError
from toonshade.gl.errors import parse_log, split_moderngl_error

MESA = "0:12(5): error: `vNormall' undeclared\n0:12(4): error: cannot construct `vec4' from a non-numeric data type\n"
NVIDIA = ('0(12) : error C1008: undefined variable "vNormall"\n'
          '0(14) : warning C7533: global variable gl_FragColor is deprecated\n')
ANGLE = "ERROR: 0:12: 'vNormall' : undeclared identifier\nERROR: 1 compilation errors.  No code generated.\n"


def test_mesa_log():
    e = ShaderError.from_log("fragment", MESA, prefix_lines=0)
    assert (e.stage, e.line, e.column) == ("fragment", 12, 5)
    assert str(e) == "fragment shader, line 12: 'vNormall' undeclared"


def test_nvidia_log():
    e = ShaderError.from_log("vertex", NVIDIA, prefix_lines=2)
    assert (e.stage, e.line, e.column) == ("vertex", 10, None)
    assert e.message == 'undefined variable "vNormall"'
    entries = parse_log(NVIDIA)
    assert [x.kind for x in entries] == ["error", "warning"] and entries[1].line == 14


def test_angle_log():
    e = ShaderError.from_log("fragment", ANGLE, prefix_lines=0)
    assert (e.line, e.message) == (12, "'vNormall': undeclared identifier")


def test_mesa_preprocessor_error():
    e = ShaderError.from_log("vertex", "0:21(1): preprocessor error: #version must appear on the first line\n",
                             prefix_lines=20)
    assert (e.line, e.column, e.message) == (1, 1, "#version must appear on the first line")


def test_error_in_preamble_has_no_line():
    e = ShaderError.from_log("fragment", MESA, prefix_lines=20)
    assert e.line is None and str(e) == "fragment shader: 'vNormall' undeclared"


def test_split_moderngl_error():
    text = "GLSL Compiler failed\n\nfragment_shader\n===============\n0:4(9): error: `x' undeclared\n\n"
    assert split_moderngl_error(text) == ("fragment", "0:4(9): error: `x' undeclared")


VS = "varying vec3 vNormal;\nvoid main() {\n    vNormal = normal;\n    gl_Position = vec4(position, 1.0);\n}\n"


def test_real_compile_error_lines_are_the_users(renderer):
    fs = "\n".join(["varying vec3 vNormal;", "uniform int pass;", "", "void main() {",
                    "    gl_FragColor = vec4(vNormall, 1.0);", "}"])
    with pytest.raises(ShaderError) as info:
        renderer.compile(VS, fs)
    e = info.value
    assert e.stage == "fragment" and e.line == 5
    assert str(e).startswith("fragment shader, line 5: 'vNormall'")


def test_real_vertex_error(renderer):
    vs = "void main() {\n    gl_Position = vec4(positon, 1.0);\n}\n"
    with pytest.raises(ShaderError) as info:
        renderer.compile(vs, "void main() { gl_FragColor = vec4(1.0); }")
    assert (info.value.stage, info.value.line) == ("vertex", 2)
    assert "positon" in info.value.message


def test_link_error(renderer):
    vs = "varying vec3 v;\nvoid main() { v = position; gl_Position = vec4(position, 1.0); }"
    fs = "varying vec2 v;\nvoid main() { gl_FragColor = vec4(v, 0.0, 1.0); }"
    with pytest.raises(ShaderError) as info:
        renderer.compile(vs, fs)
    assert info.value.stage == "link" and "v" in info.value.message


def test_gl_unavailable_bogus_backend(monkeypatch):
    from toonshade.gl.context import create_context
    monkeypatch.setenv("TOONSHADE_GL", "bogus")
    with pytest.raises(GLUnavailableError, match="TOONSHADE_GL='bogus'.*egl"):
        create_context()


def test_gl_unavailable_names_what_was_tried_and_what_to_install(monkeypatch):
    from toonshade import Renderer
    monkeypatch.setenv("TOONSHADE_GL", "x11")
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(GLUnavailableError) as info:
        Renderer(64, 64)
    text = str(info.value)
    assert "tried x11" in text and "libegl1" in text and "TOONSHADE_GL" in text


@pytest.mark.parametrize("stage", ["vertex", "fragment"])
@pytest.mark.parametrize("line", [1, 7, 40])
def test_error_line_is_the_users_wherever_it_is(renderer, stage, line):
    good_vs = "void main() { gl_Position = vec4(position, 1.0); }"
    good_fs = "void main() { gl_FragColor = vec4(1.0); }"
    body = "\n" * (line - 1) + ("void main() { gl_Position = vec4(nope, 1.0); }" if stage == "vertex"
                                else "void main() { gl_FragColor = vec4(nope, 1.0); }")
    vs, fs = (body, good_fs) if stage == "vertex" else (good_vs, body)
    with pytest.raises(ShaderError) as info:
        renderer.compile(vs, fs)
    assert (info.value.stage, info.value.line) == (stage, line)
    assert str(info.value).startswith(f"{stage} shader, line {line}: 'nope'")
