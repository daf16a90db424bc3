"""A contact sheet of every shared fixture and generated coarse mesh in `ink` and
`plotter` (two views each), for looking at the line engine's output.

    .venv/bin/python bench/lines_sheet.py OUT.png [--size 256]

(docs/lines-before-after.png: this script run on the code before and after the
issue "Lines that never break", one above the other.)"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "bench")]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out", type=Path)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--label", default="")
    a = ap.parse_args()
    import outline
    import toonshade
    from PIL import Image, ImageDraw
    from toonshade.styles import apply_overrides, resolve_style
    plotter = apply_overrides(resolve_style("plotter"), ["background=#ffffff"])
    tiles, names = [], []
    with toonshade.Renderer(a.size, a.size) as r:
        for name, make in outline.models([]).items():
            if name.startswith("example-") or name == "Suzanne":
                continue
            mesh = make()
            row = [r.render(mesh, style, yaw=yaw, pitch=pitch)[..., :3]
                   for style in ("ink", plotter) for yaw, pitch in ((0.0, 0.0), (126.05, 25.78))]
            tiles.append(np.concatenate(row, axis=1))
            names.append(name)
    cols = 2
    rows = (len(tiles) + cols - 1) // cols
    h, w = tiles[0].shape[:2]
    sheet = Image.new("RGB", (cols * w, rows * h + 24), "white")
    draw = ImageDraw.Draw(sheet)
    draw.text((6, 6), a.label or "ink (2 views) | plotter (2 views)", fill=(0, 0, 0))
    for i, (t, name) in enumerate(zip(tiles, names)):
        x, y = (i % cols) * w, (i // cols) * h + 24
        sheet.paste(Image.fromarray(t), (x, y))
        draw.text((x + 4, y + 2), name, fill=(200, 0, 0))
    a.out.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(a.out)


if __name__ == "__main__":
    main()
