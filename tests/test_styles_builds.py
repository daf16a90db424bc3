"""The two builds of toonshade's own styles draw the same pixels (issue 12).

A toon style's tone, line and base-colour parameters are either uniforms
(the uniform build: a parameter set's first frame, a studio slider) or
compiled-in constants (the constants build: what turntables and benchmarks
draw once a set repeats). Both come from one table per pass
(toon_pipeline.TONE / LINES, base.MATERIAL). Every preset, and a sweep of
parameter values, is drawn in both builds here and must match bit for bit;
a constant with a wrong value must make the comparison fail.
"""
from __future__ import annotations

import numpy as np
import pytest

from toonshade import Renderer, examples
from toonshade.mesh.mesh import Material, Mesh
from toonshade.styles import STYLES, apply_overrides, resolve_style
from toonshade.styles.toon import Toon
from toonshade.styles.toon_pipeline import TONE, ToonPipeline

from test_styles_lines import cube_mesh, sphere_mesh

TOON_PRESETS = [name for name, style in STYLES.items() if isinstance(style, Toon)]

SWEEP = [
    ("cel", ["tone.specular=0.3", "tone.specular_color=#ff40c0"]),
    ("cel", ["tone.specular=0.9", "tone.specular_size=0.6", "tone.shininess=7", "tone.specular_color=#40ff80"]),
    ("cel", ["tone.rim=0.2", "tone.rim_color=#2040ff"]),
    ("cel", ["tone.rim=0.7", "tone.rim_width=0.6", "tone.rim_lit_only=false", "tone.rim_color=#ff2020"]),
    ("cel", ["tone.feather=2", "tone.specular=0.5", "tone.rim=0.4"]),
    *[("cel", [f"tone.bands={n}"]) for n in (3, 4, 6, 8)],
    ("cel", ["tone.bands=3", "tone.thresholds=-0.3,0.5", "tone.factors=0.2,0.6,1.0",
             "tone.colors=#334455;#88aacc;#ffffff"]),
    ("cel", ["tone.shadow_color=#6050a0", "tone.shadow=0.3"]),
    *[("cel", [f"lines.width={w}"]) for w in (0.5, 1, 1.5, 3.5, 6, 12)],
    ("cel", ["lines.width=3", "lines.scale_with_image=true"]),
    ("cel", ["lines.color=#204080", "lines.opacity=0.6", "lines.depth_threshold=0.01", "lines.crease_angle=20"]),
    ("cel", ["lines.wobble=1.5", "lines.wobble_scale=12", "lines.pressure=0.7", "lines.pencil=0.5"]),
    ("cel", ["lines.silhouettes=false"]), ("cel", ["lines.creases=false", "lines.materials=false"]),
    ("gooch", ["tone.warm=#c08020", "tone.cool=#1030a0", "tone.warm_mix=0.3", "tone.cool_mix=0.6"]),
    ("cel", ["tone.mode=flat"]), ("cel", ["tone.mode=none"]),
    ("sketch", ["hatching.layers=3", "hatching.space=object", "paper.grain=0.5"]),
    ("cel", ["color=#c04030"]), ("cel", ["light=1,-1,0.5"]),
]


def two_materials() -> Mesh:
    """A cube whose faces alternate between two materials (material-id lines, LINE_IDS)."""
    cube = cube_mesh(np.array([[0.8, 0.0, 0.6], [0.36, 0.8, -0.48], [-0.48, 0.6, 0.64]]))
    ids = (np.arange(len(cube.indices)) // 2 % 2).astype(np.int32)
    return Mesh(positions=cube.positions, indices=cube.indices, normals=cube.normals, material_ids=ids,
                materials=[Material("a", (0.9, 0.5, 0.2)), Material("b", (0.3, 0.6, 0.9))])


@pytest.fixture(scope="module")
def r():
    renderer = Renderer(64, 64)
    yield renderer
    renderer.close()


@pytest.fixture(scope="module")
def meshes():
    return {"sphere": sphere_mesh(32, 16), "two_materials": two_materials(),
            "spot": examples.load("spot")}                       # a textured model


def both_builds(r, mesh, style, monkeypatch, **kw) -> tuple[np.ndarray, np.ndarray]:
    with monkeypatch.context() as m:
        m.setattr(ToonPipeline, "constants", "uniforms")
        uniforms = r.render(mesh, style=style, yaw=34, pitch=17, **kw)
        m.setattr(ToonPipeline, "constants", "constants")
        constants = r.render(mesh, style=style, yaw=34, pitch=17, **kw)
    return uniforms, constants


def assert_same(a: np.ndarray, b: np.ndarray, what: str) -> None:
    differ = int(np.any(a != b, axis=-1).sum())
    assert differ == 0, f"{what}: {differ} pixels differ between the uniform and the constants build"


@pytest.mark.parametrize("name", TOON_PRESETS)
def test_every_preset_draws_the_same_in_both_builds(r, meshes, name, monkeypatch):
    for mesh_name, mesh in meshes.items():
        for kw in ({}, {"ssaa": 2}):
            a, b = both_builds(r, mesh, name, monkeypatch, **kw)
            assert a[..., 3].any(), f"{name} on {mesh_name} drew nothing"
            assert_same(a, b, f"{name} on {mesh_name} {kw}")


@pytest.mark.parametrize("preset, settings", SWEEP, ids=[" ".join(s) for _, s in SWEEP])
def test_a_sweep_of_parameters_draws_the_same_in_both_builds(r, meshes, preset, settings, monkeypatch):
    style = apply_overrides(resolve_style(preset), settings)
    changed = False
    for mesh_name in ("sphere", "two_materials"):
        a, b = both_builds(r, meshes[mesh_name], style, monkeypatch)
        assert_same(a, b, f"{preset} {settings} on {mesh_name}")
        changed |= bool(np.any(a != both_builds(r, meshes[mesh_name], preset, monkeypatch)[0]))
    assert changed, f"{settings} changes nothing in the picture: the comparison would test nothing"


def test_auto_draws_a_repeated_set_with_the_constants_build(meshes):
    """The default: a new set's first frame is the uniform build, the next the constants build."""
    # the G-buffer lines: two programs per build (geometry, line pass); mesh strokes' ribbons are not built so
    style = apply_overrides(resolve_style("cel"), ["tone.rim=0.4321", "tone.specular=0.5", "lines.method=image"])
    with Renderer(64, 64) as r:
        first = r.render(meshes["sphere"], style=style, yaw=34, pitch=17)
        uniform_programs = r.gpu.program_count
        second = r.render(meshes["sphere"], style=style, yaw=34, pitch=17)
        assert r.gpu.program_count == uniform_programs + 2, "the repeated set compiled its two constants programs"
        third = r.render(meshes["sphere"], style=style, yaw=57, pitch=17)
        assert r.gpu.program_count == uniform_programs + 2, "and keeps drawing with them as the model turns"
    assert_same(first, second, "auto")
    assert np.any(third != second)


def test_a_wrong_constant_is_seen(r, meshes, monkeypatch):
    """The comparison has teeth: the specular strength compiled in as 0 changes the picture."""
    style = apply_overrides(resolve_style("cel"), ["tone.specular=0.9", "tone.specular_size=0.5",
                                                   "tone.specular_color=#ff00ff"])
    param = next(p for p in TONE.params if p.name == "uSpecular")
    original = TONE.glsl

    def glsl(values=None):
        return original(values if values is None else {**values, "uSpecular": 0.0})

    monkeypatch.setattr(TONE, "glsl", glsl)
    a, b = both_builds(r, meshes["sphere"], style, monkeypatch)
    assert param.value(type("F", (), {"style": style})) == 0.9
    assert np.any(a != b), "a constant of 0 for tone.specular went unnoticed"
