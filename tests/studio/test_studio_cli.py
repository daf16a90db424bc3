"""`toonshade studio`: behind the `studio` extra (NiceGUI), and its command-line options."""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from toonshade.cli import main
from toonshade.studio.config import DEFAULT_MAX_TRIANGLES

SRC = Path(__file__).resolve().parents[2] / "src" / "toonshade"
BLOCK = "import sys; sys.modules['nicegui'] = None; sys.modules['fastapi'] = None; sys.modules['starlette'] = None; "


def python(code: str, *args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_")}
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120, env=env)


def test_without_nicegui_the_studio_says_in_one_line_how_to_get_it(tmp_path):
    res = python("import sys; sys.modules['nicegui'] = None; from toonshade.cli import main; main()",
                 "studio", "--no-browser", "--workspace", str(tmp_path / "ws"))
    assert res.returncode == 2, (res.returncode, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("toonshade: ") and "pip install 'toonshade[studio]'" in lines[0], lines[0]
    assert "Traceback" not in res.stderr and not (tmp_path / "ws").exists()
    # its --help still works, and names the extra
    res = python("import sys; sys.modules['nicegui'] = None; from toonshade.cli import main; main()", "studio", "--help")
    assert res.returncode == 0 and "toonshade[studio]" in res.stdout, res.stderr


def test_the_library_and_the_other_commands_work_without_the_studio_extra(tmp_path):
    out = tmp_path / "x.png"
    res = python(BLOCK + "import toonshade; r = toonshade.Renderer(32, 24); "
                 "img = r.render(toonshade.examples.load('torus_knot')); assert img.shape == (24, 32, 4); "
                 "from toonshade.cli import main; main()",
                 "render", "--example", "torus_knot", "--size", "32x24", "-o", str(out))
    assert res.returncode == 0, res.stderr
    assert out.exists()


def test_nothing_but_the_studio_imports_nicegui():
    """Importing the library and every command leaves NiceGUI, FastAPI and Starlette unimported;
    no source outside studio/ and cli/studio.py names them."""
    res = python("import sys, pkgutil, importlib, toonshade, toonshade.cli; "
                 "[importlib.import_module('toonshade.cli.' + m.name) for m in pkgutil.iter_modules(toonshade.cli.__path__)]; "
                 "import toonshade.studio, toonshade.studio.config; "
                 "print(sorted(n for n in sys.modules if n.split('.')[0] in ('nicegui', 'fastapi', 'starlette')))")
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "[]", res.stdout
    pattern = re.compile(r"^\s*(from|import)\s+(nicegui|fastapi|starlette)\b", re.M)
    offenders = []
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC).as_posix()
        if rel.startswith("studio/") or rel == "cli/studio.py":
            continue
        if pattern.search(path.read_text("utf-8")):
            offenders.append(rel)
    assert not offenders, offenders


@pytest.fixture
def captured(monkeypatch):
    import toonshade.studio
    seen = []
    monkeypatch.setattr(toonshade.studio, "run", lambda config: seen.append(config))
    return seen


def test_max_triangles_reaches_the_studio_config(captured, tmp_path):
    assert CliRunner().invoke(main, ["studio", "--no-browser", "--workspace", str(tmp_path)]).exit_code == 0
    assert captured[-1].max_triangles == DEFAULT_MAX_TRIANGLES
    result = CliRunner().invoke(main, ["studio", "--no-browser", "--workspace", str(tmp_path), "--max-triangles", "5000"])
    assert result.exit_code == 0, result.output
    assert captured[-1].max_triangles == 5000
    result = CliRunner().invoke(main, ["studio", "--max-triangles", "0"])
    assert result.exit_code == 2 and "--max-triangles" in result.output


def test_a_model_past_max_triangles_is_refused_in_one_line_before_the_server_starts(tmp_path):
    model = tmp_path / "tetra.obj"
    model.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    res = python("from toonshade.cli import main; main()", "studio", str(model), "--no-browser", "--port", str(port),
                 "--workspace", str(tmp_path / "ws"), "--max-triangles", "3")
    assert res.returncode == 2, (res.returncode, res.stdout, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "tetra.obj" in lines[0] and "3" in lines[0], res.stderr
