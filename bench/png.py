"""The PNG writer (`toonshade.image.png_bytes`, which every front-end uses) against
Pillow's, on real frames: each preset on the shared spot cow at 512x512.

Printed per style: milliseconds to encode and kilobytes for Pillow at its default
(level 6, a filter chosen per row) and for toonshade's writer at its default level
(`PNG_LEVEL`, the "auto" filter) and at levels 6 and 9; the speed-up of the default
over Pillow; and that every file decodes to the same pixels. Times are the best of
`--repeat` runs, the writers taking turns.

    .venv/bin/python bench/png.py [--size 512] [--repeat 7] [--model PATH]
"""
from __future__ import annotations

import argparse
import io
import statistics
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_MODEL = ROOT.parent / "shared" / "models" / "classic" / "spot.obj"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--model", type=Path, default=DEFAULT_MODEL)
    a = ap.parse_args()
    import toonshade
    from PIL import Image
    from toonshade.image import _ISAL, PNG_LEVEL, png_bytes
    from toonshade.styles import STYLES
    if a.model.exists():
        mesh = toonshade.load(a.model)
    else:
        print(f"({a.model} is absent: the shipped example spot instead)")
        from toonshade import examples
        mesh = examples.load("spot")

    def pillow(img):
        buf = io.BytesIO()
        Image.fromarray(img).save(buf, "PNG")
        return buf.getvalue()

    writers = {"Pillow": pillow, f"ours {PNG_LEVEL}": lambda img: png_bytes(img),
               "ours 6": lambda img: png_bytes(img, 6), "ours 9": lambda img: png_bytes(img, 9)}
    print(f"{a.size}x{a.size} RGBA, deflate at level 1 through {'ISA-L' if _ISAL is not None else 'zlib'}; "
          f"ms / kB per writer, best of {a.repeat}")
    print(f"{'style':<16}" + "".join(f"{w:>16}" for w in writers) + f"{'speed-up':>10}")
    ratios = []
    with toonshade.Renderer(a.size, a.size) as r:
        for style in STYLES:
            img = r.render(mesh, style=style, yaw=34, pitch=11)
            times = {w: [] for w in writers}
            sizes = {}
            for _ in range(a.repeat):
                for w, f in writers.items():
                    t = time.perf_counter()
                    data = f(img)
                    times[w].append(time.perf_counter() - t)
                    sizes[w] = len(data)
            for w, f in writers.items():                      # the same pixels from every writer
                back = np.asarray(Image.open(io.BytesIO(f(img))).convert("RGBA"))
                assert np.array_equal(back, img), (style, w)
            best = {w: min(v) * 1000 for w, v in times.items()}
            ratio = best["Pillow"] / best[f"ours {PNG_LEVEL}"]
            ratios.append(ratio)
            print(f"{style:<16}" + "".join(f"{best[w]:8.1f} {sizes[w] / 1000:6.0f}k" for w in writers)
                  + f"{ratio:9.1f}x", flush=True)
    print(f"median speed-up of the default writer over Pillow: {statistics.median(ratios):.1f}x "
          f"(same pixels in every file)")


if __name__ == "__main__":
    main()
