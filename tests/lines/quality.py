"""Line quality on real models, shared by tests/lines/test_quality.py and
bench/lines.py: litter, black ink and completeness against three.js r187's
OutlineEffect, each on a toon preset's own lines at 512x512."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import toonshade
from toonshade.lines.measure import ink_p5, litter
from toonshade.styles import apply_overrides, resolve_style

SHARED = Path(__file__).resolve().parents[3] / "shared" / "models"
MODELS = {"monkey": ("thesis", "monkey.json"), "bunny": ("classic", "bunny.ply"), "duck": ("classic", "Duck.glb"),
          "spot": ("classic", "spot.obj"), "fandisk": ("classic", "fandisk.obj")}
SIZE = 512


def load(name: str):
    path = SHARED.joinpath(*MODELS[name])
    if path.exists():
        return toonshade.load(path)
    if name == "spot":
        from toonshade import examples
        return examples.load("spot")
    return None


def lines_only(preset: str, *settings: str):
    """The preset's lines, black, on a flat white model on white (no tone, paper, hatching)."""
    return apply_overrides(resolve_style(preset), ["tone.mode=flat", "color=#ffffff", "background=#ffffff",
                                                   "paper.grain=0", "hatching.layers=0", "lines.color=#000000",
                                                   "lines.opacity=1", *settings])


def measure(renderer, mesh, preset: str, reference=None, artifacts: Path | None = None, name: str = "") -> dict:
    """litter of the preset's own image, ink p5 of its lines in black, and
    (with ``reference``) completeness against OutlineEffect from the same camera."""
    out = {}
    img = renderer.render(mesh, style=preset, size=(SIZE, SIZE))
    out["litter"] = litter(img)
    black = renderer.render(mesh, style=lines_only(preset), size=(SIZE, SIZE))
    out["p5"] = ink_p5(black)
    out["litter_lines"] = litter(black)
    if reference is not None:
        from outline_reference import completeness, line_mask
        s = renderer.strokes(mesh, style=preset, size=(SIZE, SIZE))
        model, view, projection = s.matrices
        peer = reference.render(mesh, model, view, projection, SIZE, SIZE)
        pm, om = line_mask(peer), line_mask(black)
        out["completeness"] = completeness(pm, om, radius=2)
        if artifacts is not None:
            from scipy.ndimage import binary_dilation
            near = binary_dilation(om, structure=np.ones((5, 5), bool))
            vis = np.full((SIZE, SIZE, 3), 255, np.uint8)
            vis[om] = (150, 150, 150)                     # ours: grey
            vis[pm & near] = (0, 0, 0)                    # the peer's, found: black
            vis[pm & ~near] = (255, 0, 0)                 # the peer's, missed: red
            toonshade.save_png(np.concatenate([peer[..., :3], black[..., :3], vis], axis=1),
                               artifacts / f"outline_{name}_{preset}.png")
    if artifacts is not None:
        toonshade.save_png(img, artifacts / f"preset_{name}_{preset}.png")
    return out


#: the outline checks (tests/lines/test_outline.py, bench/outline.py): shared fixtures and views (yaw, pitch)
OUTLINE_FIXTURES = ["thesis/monkey.json", "classic/bunny.ply", "classic/Duck.glb", "classic/spot.obj",
                    "classic/fandisk.obj", "classic/suzanne.ply", "classic/teapot.stl", "classic/BoxTextured.glb",
                    "threejs/LeePerrySmith.js", "threejs/Suzanne.js", "threejs/WaltHeadLo.js"]
#: in degrees, as render() takes them (the views were first chosen as (2.2, 0.45) and (0.8, -1.1) radians)
OUTLINE_VIEWS = {"front": (0.0, 0.0), "side-above": (math.degrees(2.2), math.degrees(0.45)),
                 "below": (math.degrees(0.8), math.degrees(-1.1))}


def closure(renderer, mesh, yaw: float, pitch: float) -> tuple[dict, np.ndarray, np.ndarray]:
    """The outline closure of ``plotter``'s lines against the coverage of
    ``diffuse`` (transparent) through the same camera
    (:func:`toonshade.lines.measure.outline_closure`), with the line image
    and the coverage (alpha)."""
    from toonshade.lines.measure import luminance, outline_closure
    cover = renderer.render(mesh, "diffuse", yaw=yaw, pitch=pitch, transparent=True)[..., 3]
    img = renderer.render(mesh, apply_overrides(resolve_style("plotter"), ["background=#ffffff"]), yaw=yaw,
                          pitch=pitch)
    return outline_closure(cover, luminance(img) < 0.5), img, cover
