"""The first minutes, the way a new user meets the tool: every fixture and
every shipped example, every preset, through the CLI's defaults only.

Each picture must show the model, centred and filling most of the frame,
with exit status 0 and nothing on stderr. The presets that keep the thesis's
camera (``thesis``, ``thesis-original``) are not re-framed: they warn when
that camera cannot see the model. One contact sheet per preset goes to
``tests/_artifacts/defaults_<preset>.png`` for a person to look at
(``docs/defaults.png`` is the sheet of the default style).
"""
from __future__ import annotations

import os

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from toonshade import examples
from toonshade.camera import FIT_FILL
from toonshade.cli import main
from toonshade.image import load_png
from toonshade.render import DEFAULT_STYLE
from toonshade.styles import names, resolve_style

from conftest import ARTIFACTS, MODELS, ROOT

SIZE = (400, 300)                 # not square: the limiting side is the height for most models
FIXTURES = sorted(p for p in MODELS.rglob("*") if p.suffix.lower() in
                  {".json", ".js", ".obj", ".ply", ".stl", ".glb", ".gltf", ".off", ".3mf"}) if MODELS.exists() else []
MODELS_ALL = [("file", str(p)) for p in FIXTURES] + [("example", name) for name in examples.names()]
FRAMED = [n for n in names() if resolve_style(n).default_camera != "thesis"]
THESIS_CAMERA = [n for n in names() if resolve_style(n).default_camera == "thesis"]


def label(model) -> str:
    kind, value = model
    return value if kind == "example" else os.path.relpath(value, MODELS)


def render(tmp_path, model, *args) -> tuple[object, np.ndarray | None]:
    kind, value = model
    out = tmp_path / "out.png"
    source = ["--example", value] if kind == "example" else [value]
    result = CliRunner().invoke(main, ["render", *source, "-o", str(out), "--size", f"{SIZE[0]}x{SIZE[1]}",
                                       "--transparent", *args])
    return result, (load_png(out) if out.exists() else None)


def box_of(img: np.ndarray):
    ys, xs = np.nonzero(img[..., 3] > 0)
    return xs.min(), xs.max() + 1, ys.min(), ys.max() + 1


@pytest.fixture(scope="module")
def sheets():
    """preset -> [(label, image)], written as contact sheets at the end."""
    collected: dict[str, list] = {}
    yield collected
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    for preset, items in collected.items():
        sheet = contact_sheet(items)
        sheet.save(ARTIFACTS / f"defaults_{preset}.png")
        if preset == DEFAULT_STYLE and os.environ.get("TOONSHADE_UPDATE_GOLDEN"):
            sheet.save(ROOT / "docs" / "defaults.png")


def contact_sheet(items, columns: int = 6, thumb: tuple[int, int] = (200, 150)) -> Image.Image:
    rows = (len(items) + columns - 1) // columns
    sheet = Image.new("RGB", (columns * thumb[0], rows * thumb[1]), "white")
    for k, (_, img) in enumerate(items):
        tile = Image.fromarray(img).convert("RGBA")
        tile.thumbnail(thumb)
        canvas = Image.new("RGBA", thumb, (255, 255, 255, 255))
        canvas.alpha_composite(tile, ((thumb[0] - tile.width) // 2, (thumb[1] - tile.height) // 2))
        sheet.paste(canvas.convert("RGB"), ((k % columns) * thumb[0], (k // columns) * thumb[1]))
    return sheet


@pytest.mark.skipif(not FIXTURES, reason="../shared/models is absent on this machine")
@pytest.mark.parametrize("preset", FRAMED)
def test_every_model_is_centred_and_fills_the_frame(tmp_path, sheets, preset):
    problems = []
    for model in MODELS_ALL:
        args = [] if preset == DEFAULT_STYLE else ["--style", preset]     # the default itself, unnamed
        result, img = render(tmp_path, model, *args)
        name = label(model)
        if result.exit_code != 0 or result.stderr:
            problems.append(f"{name}: exit {result.exit_code}: {result.output.strip()}")
            continue
        sheets.setdefault(preset, []).append((name, img))
        if not (img[..., 3] > 0).any():
            problems.append(f"{name}: empty picture")
            continue
        x0, x1, y0, y1 = box_of(img)
        w, h = SIZE
        centre = ((x0 + x1) / 2 - w / 2) / w, ((y0 + y1) / 2 - h / 2) / h
        fill = max((x1 - x0) / w, (y1 - y0) / h)
        if max(abs(centre[0]), abs(centre[1])) > 0.05:
            problems.append(f"{name}: off centre by {centre[0]:+.1%}, {centre[1]:+.1%}")
        if not 0.70 <= fill <= 0.95:
            problems.append(f"{name}: fills {fill:.0%} of the limiting side")
    assert not problems, f"{preset}: " + "; ".join(problems)


def test_the_fit_camera_fills_what_it_says(tmp_path):
    """The share is the one README states, 85 %, and FIT_FILL holds (lines add a pixel or two)."""
    assert FIT_FILL == 0.85
    result, img = render(tmp_path, ("example", "teapot"), "--style", "diffuse")
    assert result.exit_code == 0, result.output
    x0, x1, y0, y1 = box_of(img)
    assert max((x1 - x0) / SIZE[0], (y1 - y0) / SIZE[1]) == pytest.approx(0.85, abs=0.01)


@pytest.mark.skipif(not FIXTURES, reason="../shared/models is absent on this machine")
@pytest.mark.parametrize("preset", THESIS_CAMERA)
def test_the_thesis_camera_says_when_it_cannot_frame_the_model(tmp_path, preset):
    teapot = next(p for p in FIXTURES if p.name == "teapot.stl")
    result, img = render(tmp_path, ("file", str(teapot)), "--style", preset)
    assert result.exit_code == 0 and img is not None
    assert result.stderr.startswith("toonshade: warning: teapot:") and "--camera fit" in result.stderr
    bunny = next(p for p in FIXTURES if p.name == "bunny.ply")              # tiny at the thesis's camera
    result, _ = render(tmp_path, ("file", str(bunny)), "--style", preset)
    assert result.exit_code == 0 and "under 1% of the image" in result.stderr
    duck = next(p for p in FIXTURES if p.name == "Duck.glb")                 # too big for it
    result, _ = render(tmp_path, ("file", str(duck)), "--style", preset)
    assert result.exit_code == 0 and "cut off" in result.stderr
    monkey = next(p for p in FIXTURES if p.name == "monkey.json")
    result, _ = render(tmp_path, ("file", str(monkey)), "--style", preset)
    assert result.exit_code == 0 and result.stderr == ""         # the thesis's own model: no word


@pytest.mark.skipif(not FIXTURES, reason="../shared/models is absent on this machine")
def test_a_z_up_stl_stands_upright(tmp_path):
    """Blender's STL exporter keeps Z up and says so in the header: upright by
    default, as with --up z; read as Y up it lies on its side."""
    teapot = next(p for p in FIXTURES if p.name == "teapot.stl")
    _, default = render(tmp_path, ("file", str(teapot)), "--style", "diffuse")
    _, upright = render(tmp_path, ("file", str(teapot)), "--style", "diffuse", "--up", "z")
    _, lying = render(tmp_path, ("file", str(teapot)), "--style", "diffuse", "--up", "y", "--pitch", "90")
    assert np.array_equal(default, upright)
    x0, x1, y0, y1 = box_of(upright)
    assert (x1 - x0) > 1.4 * (y1 - y0)              # a teapot seen from the front: wider than tall
    top = upright[y0:(y0 + y1) // 2, x0:x1, 3] > 0
    bottom = upright[(y0 + y1) // 2:y1, x0:x1, 3] > 0
    assert bottom.sum() > top.sum()                 # the body below, the lid's knob on top: right way up
    a0, a1, b0, b1 = box_of(lying)
    assert not np.array_equal(lying, upright)
