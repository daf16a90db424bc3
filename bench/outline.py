"""Is the outline against the background always drawn? (issue "Lines that never break")

For every shared fixture, every shipped example and generated coarse meshes
(an icosahedron, a bumpy subdivided one, a 12-sided cylinder), in three
views at 512x512: the coverage mask from `diffuse` with a transparent
background, the lines from `plotter` through the same camera; an outline
pixel (a covered pixel with a 4-neighbour uncovered) counts as drawn when
ink lies within 2 px (toonshade.lines.measure.outline_closure). Prints the
share drawn and the largest gap per model and view, and the worst.
Goal: >= 99.5 % drawn and no gap over 3 px in every view.

    .venv/bin/python bench/outline.py [--size 512] [--out DIR] [--method mesh|image] [MODEL ...]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "models"
sys.path[:0] = [str(ROOT / "tests" / "lines")]

VIEWS = {"front": (0.0, 0.0), "side-above": (2.2, 0.45), "below": (0.8, -1.1)}
FIXTURES = ["thesis/monkey.json", "classic/bunny.ply", "classic/Duck.glb", "classic/spot.obj",
            "classic/fandisk.obj", "classic/suzanne.ply", "classic/teapot.stl", "classic/BoxTextured.glb",
            "threejs/LeePerrySmith.js", "threejs/Suzanne.js", "threejs/WaltHeadLo.js"]


def models(names):
    import meshes
    import toonshade
    from toonshade import examples
    out = {}
    for rel in FIXTURES:
        path = SHARED / rel
        if path.exists():
            out[path.stem] = lambda path=path: toonshade.load(path)
        else:
            print(f"  (skipped {rel}: ../shared is absent)")
    for name in ("spot", "teapot", "torus_knot"):
        out[f"example-{name}"] = lambda name=name: examples.load(name)
    out["icosahedron"] = lambda: _smooth(meshes.icosahedron())
    out["ico-bumpy"] = lambda: _smooth(meshes.icosahedron(subdivide=1, bumps=0.12))
    out["cylinder12"] = lambda: _smooth(meshes.cylinder(12))
    if names:
        out = {k: v for k, v in out.items() if k in names}
    return out


def _smooth(mesh):
    """Normals as `load(normals="auto")` gives a file without them."""
    from toonshade.mesh.load import AUTO_CREASE_ANGLE
    from toonshade.mesh.normals import with_smooth_normals
    return with_smooth_normals(mesh, AUTO_CREASE_ANGLE)


def closure(renderer, mesh, yaw, pitch, method):
    from toonshade.lines.measure import luminance, outline_closure
    from toonshade.styles import apply_overrides, resolve_style
    cover = renderer.render(mesh, "diffuse", yaw=yaw, pitch=pitch, transparent=True)[..., 3]
    style = apply_overrides(resolve_style("plotter"), ["background=#ffffff", f"lines.method={method}"])
    t = time.perf_counter()
    img = renderer.render(mesh, style, yaw=yaw, pitch=pitch)
    dt = time.perf_counter() - t
    ink = luminance(img) < 0.5
    return outline_closure(cover, ink), img, cover, dt


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--method", default="mesh")
    a = ap.parse_args()
    import toonshade
    from PIL import Image
    worst = []
    with toonshade.Renderer(a.size, a.size) as r:
        print(f"{'model':<16} " + "  ".join(f"{v:>18}" for v in VIEWS))
        for name, make in models(a.names).items():
            mesh = make()
            cells = []
            for view, (yaw, pitch) in VIEWS.items():
                c, img, cover, dt = closure(r, mesh, yaw, pitch, a.method)
                cells.append(f"{100 * c['drawn']:6.2f}% gap {c['gap']:4d}")
                worst.append((c["drawn"], c["gap"], name, view))
                if a.out:
                    a.out.mkdir(parents=True, exist_ok=True)
                    rgb = img[..., :3].copy()
                    from toonshade.lines.measure import luminance as lum
                    miss = _missing(cover, lum(img) < 0.5)
                    rgb[miss] = (255, 0, 0)
                    Image.fromarray(rgb).save(a.out / f"{name}-{view}.png")
            print(f"{name:<16} " + "  ".join(f"{c:>18}" for c in cells), flush=True)
    worst.sort()
    bad = [w for w in worst if w[0] < 0.995 or w[1] > 3]
    print(f"worst: {100 * worst[0][0]:.2f}% ({worst[0][2]}, {worst[0][3]}); largest gap "
          f"{max(w[1] for w in worst)} px; views under the goal: {len(bad)} of {len(worst)}")


def _missing(cover, ink):
    from scipy import ndimage
    c = cover > 0
    pad = np.pad(c, 1)
    inner = pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:]
    near = ndimage.maximum_filter(ink, size=5, mode="constant")
    return ndimage.maximum_filter(c & ~inner & ~near, size=3)


if __name__ == "__main__":
    main()
