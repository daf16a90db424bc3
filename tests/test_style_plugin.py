"""A style that lives in another package, added the way the how-to of
``toonshade/styles/base.py`` says: a Style dataclass with typed fields, its
own pipeline and ``.glsl`` file, registered through the ``toonshade.styles``
entry point. The package is written to a temporary folder with its
``dist-info`` (what ``pip install`` leaves) and used from a fresh process."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

PLUGIN = '''
"""A toonshade style from outside toonshade: flat colour, with its own shader."""
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

from toonshade.gl.program import set_uniform
from toonshade.styles import Pipeline, Style
from toonshade.styles.fields import Color, Range, param


class PosterPipeline(Pipeline):
    def draw(self, scene, target, style):
        self.clear(scene)
        ctx = self.ctx
        ctx.enable(ctx.DEPTH_TEST)
        library = self.gpu.library
        folder = str(Path(__file__).parent / "glsl")
        if folder not in library.dirs:
            library.dirs.append(folder)
        prog = self.gpu.program("mesh.vert.glsl", "poster.frag.glsl")
        scene.set_matrices(prog)
        set_uniform(prog, "uInk", (*style.ink, 1.0))
        set_uniform(prog, "uLevels", float(style.levels))
        scene.mesh.draw(prog)


@dataclass
class Poster(Style):
    name: ClassVar[str] = "poster"
    description: ClassVar[str] = "a test plug-in: the model in one colour, N.L in a few levels"
    pipeline: ClassVar[type] = PosterPipeline

    ink: tuple = param((0.0, 0.5, 1.0), "the colour", Color())
    levels: int = param(1, "how many levels of light", Range(1, 8))


def broken():
    raise RuntimeError("this plug-in is broken on purpose")
'''

SHADER = '''
#include "common.glsl"
in vec3 vNormal;
uniform vec4 uInk;
uniform float uLevels;
out vec4 fragColor;
void main() {
    fragColor = uInk;
}
'''


def _write_plugin(root) -> None:
    package = root / "poster_style"
    (package / "glsl").mkdir(parents=True)
    (package / "__init__.py").write_text(textwrap.dedent(PLUGIN))
    (package / "glsl" / "poster.frag.glsl").write_text(SHADER)
    info = root / "poster_style-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: poster-style\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        "[toonshade.styles]\nposter = poster_style:Poster\nbroken = poster_style:broken\n")


SCRIPT = '''
import json, warnings
import numpy as np
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    import toonshade
    from toonshade import styles
from toonshade import examples
style = styles.resolve_style("poster")
with toonshade.Renderer(64, 64) as r:
    img = r.render(examples.load("teapot"), style="poster", background="#000000")
    custom = r.render(examples.load("teapot"), style=styles.apply_overrides(style, ["ink=#ff0000"]),
                      background="#000000")
inside = img[..., :3].max(axis=2) > 0
print(json.dumps({"names": styles.names(), "colours": sorted({tuple(map(int, c)) for c in img[inside][:, :3]}),
                  "custom": sorted({tuple(map(int, c)) for c in custom[custom[..., :3].max(axis=2) > 0][:, :3]}),
                  "share": float(inside.mean()), "warnings": [str(w.message) for w in caught]}))
'''


def test_a_style_from_another_package_registers_through_its_entry_point(tmp_path):
    _write_plugin(tmp_path)
    env = dict(os.environ, PYTHONPATH=str(tmp_path) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    found = json.loads(out.stdout.strip().splitlines()[-1])
    assert "poster" in found["names"] and "cel" in found["names"]
    assert found["colours"] == [[0, 128, 255]]                 # its own shader drew, in its own default colour
    assert found["custom"] == [[255, 0, 0]]                    # its typed field took --set-like overrides
    assert 0.2 < found["share"] < 0.9
    assert any("broken" in w and "not loaded" in w for w in found["warnings"])   # a broken one only warns
    toonshade_cli = os.path.join(os.path.dirname(sys.executable), "toonshade")
    cli = subprocess.run([toonshade_cli, "styles"], capture_output=True, text=True, env=env, timeout=120)
    assert "poster" in cli.stdout
