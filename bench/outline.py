"""Is the outline against the background always drawn? (issue "Lines that never break")

For every shared fixture, every shipped example and generated coarse meshes
(tests/lines/meshes.COARSE: icosahedron, bumpy icosahedron, 12-sided
cylinder, octagonal prism), in three
views at 512x512: the coverage mask from `diffuse` with a transparent
background, the lines from `plotter` through the same camera; an outline
pixel (a covered pixel with a 4-neighbour uncovered) counts as drawn when
ink lies within 2 px (tests/lines/quality.closure, as the tests). Prints the
share drawn and the largest gap per model and view, and the worst.
Goal: >= 99.5 % drawn and no gap over 3 px in every view.

    .venv/bin/python bench/outline.py [--size 512] [--out DIR] [MODEL ...] [--files FILE ...]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests" / "lines")]


def models(names):
    """name -> a function loading it: the outline checks' fixtures, the shipped examples, the coarse meshes."""
    import meshes
    import quality
    import toonshade
    from toonshade import examples
    out = {}
    for rel in quality.OUTLINE_FIXTURES:
        path = quality.SHARED / rel
        if path.exists():
            out[path.stem] = lambda path=path: toonshade.load(path)
        else:
            print(f"  (skipped {rel}: ../shared is absent)")
    for name in ("spot", "teapot", "torus_knot"):
        out[f"example-{name}"] = lambda name=name: examples.load(name)
    for name in meshes.COARSE:
        out[name] = lambda name=name: meshes.coarse(name)
    if names:
        out = {k: v for k, v in out.items() if k in names}
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--files", nargs="*", type=Path, default=[],
                    help="more model files to measure (real meshes: parts from PyPI wheels)")
    a = ap.parse_args()
    import quality
    import toonshade
    from PIL import Image
    from scipy import ndimage
    from toonshade.lines.measure import luminance, outline_missing
    worst = []
    with toonshade.Renderer(a.size, a.size) as r:
        print(f"{'model':<16} " + "  ".join(f"{v:>18}" for v in quality.OUTLINE_VIEWS))
        todo = models(a.names)
        todo.update({f.stem: (lambda f=f: toonshade.load(f)) for f in a.files})
        for name, make in todo.items():
            mesh = make()
            cells = []
            for view, (yaw, pitch) in quality.OUTLINE_VIEWS.items():
                c, img, cover = quality.closure(r, mesh, yaw, pitch)
                cells.append(f"{100 * c['drawn']:6.2f}% gap {c['gap']:4d}")
                worst.append((c["drawn"], c["gap"], name, view))
                if a.out:
                    a.out.mkdir(parents=True, exist_ok=True)
                    rgb = img[..., :3].copy()
                    miss = outline_missing(cover, luminance(img) < 0.5)[1]
                    rgb[ndimage.maximum_filter(miss, size=3)] = (255, 0, 0)
                    Image.fromarray(rgb).save(a.out / f"{name}-{view}.png")
            print(f"{name:<16} " + "  ".join(f"{c:>18}" for c in cells), flush=True)
    worst.sort()
    bad = [w for w in worst if w[0] < 0.995 or w[1] > 3]
    print(f"worst: {100 * worst[0][0]:.2f}% ({worst[0][2]}, {worst[0][3]}); largest gap "
          f"{max(w[1] for w in worst)} px; views under the goal: {len(bad)} of {len(worst)}")


if __name__ == "__main__":
    main()
