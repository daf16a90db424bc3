"""The engine on real models at 512x512: strokes alone on white, written to
tests/_artifacts/lines/ to look at; litter and black ink measured."""
from __future__ import annotations

import pytest

from toonshade.image import save_png
from toonshade.lines.measure import ink_p5, litter

from conftest import shared_path

MODELS = {"monkey": ("thesis", "monkey.json"), "bunny": ("classic", "bunny.ply"), "duck": ("classic", "Duck.glb"),
          "fandisk": ("classic", "fandisk.obj"), "spot": None}


def _load(name):
    import toonshade
    if MODELS[name] is None:
        from toonshade import examples
        return examples.load(name)
    return toonshade.load(shared_path("models", *MODELS[name]))


@pytest.mark.parametrize("name", list(MODELS))
@pytest.mark.parametrize("yaw", [0.0, 40.0])
def test_model_strokes_clean_and_black(preview, artifacts, name, yaw):
    mesh = _load(name)
    strokes = preview.strokes(mesh, (512, 512), yaw, crease_angle=60.0)
    img = preview.render(mesh, (512, 512), yaw, strokes=strokes)
    save_png(img, artifacts / "lines" / f"{name}_yaw{yaw}.png")
    assert len(strokes) >= 1 and strokes.stroke_visible.all()
    n = litter(img)
    print(f"{name} yaw {yaw}: {len(strokes)} strokes, litter {n}, ink p5 {ink_p5(img):.3f}")
    assert n <= 5
    assert ink_p5(img) <= 0.10
    # every stroke lies inside the image and is at least min_length long
    assert (strokes.points >= -2).all() and (strokes.points <= 514).all()
    assert (strokes.lengths() >= 8.0 - 1e-9).all()
