"""Are only visible lines drawn? (issue "Lines that never break", item 3)

For the models of bench/outline.py (the outline checks' shared fixtures, the
shipped examples, the generated coarse meshes), in three views at 512x512 (the fit camera): the line engine's drawn
pieces (the plotter's line parameters, the engine's own depth pass) sampled
every pixel, against exact ray casting of the mesh's own line-carrying edges
(polygonal contour, creases, boundaries, borders): drawn length farther
than 2 px from every edge point that no surface hides by more than half a
pixel footprint (tests/lines/raycast.hidden_drawn, as tests/lines/test_hidden.py).
Prints the drawn-but-unseen pixels per model and view, their total and the
worst, and the seconds the ray casting took.

    .venv/bin/python bench/hidden.py [--size 512] [MODEL ...]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests" / "lines")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("models", nargs="*", help="model names (as bench/outline.py names them) to keep")
    args = ap.parse_args()
    import quality
    import raycast
    from outline import models                      # the same models as the outline closure
    from toonshade.lines.preview import LinePreview, fit_matrices
    todo = models(args.models)
    size = (args.size, args.size)
    preview = LinePreview()
    total, worst, t0 = 0.0, (0.0, ""), time.perf_counter()
    print(f"{'model':18s} " + "  ".join(f"{v:>11s}" for v in quality.OUTLINE_VIEWS))
    for name, make in todo.items():
        mesh = make()
        cells = []
        for view, (yaw, pitch) in quality.OUTLINE_VIEWS.items():
            model, v, proj = fit_matrices(mesh, size, yaw, pitch)
            px, _ = raycast.hidden_drawn(preview, mesh, model, v, proj, size)
            total += px
            worst = max(worst, (px, f"{name}, {view}"))
            cells.append(f"{px:8.0f} px")
        print(f"{name:18s} " + "  ".join(cells), flush=True)
    print(f"drawn but unseen: {total:.0f} px in all; worst {worst[0]:.0f} px ({worst[1]}); "
          f"{time.perf_counter() - t0:.1f} s")
    preview.release()


if __name__ == "__main__":
    main()
