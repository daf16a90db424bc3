"""SVG line art (toonshade.export.svg): what an SVG costs over its PNG.

The thesis monkey at 800x700 in `ink` (filled outlines: pressure) and
`plotter` (centre lines, merged and ordered), and a generated ~1M-triangle
bumpy sphere in `ink`: median over rounds, warm (the mesh's topology and GPU
buffers cached, as in a turntable or a second render), PNG and SVG alternating.

  PNG: Renderer.render + save_png
  SVG: Renderer.strokes + svg_text + the atomic write

Goals (issue "Vector line art"): SVG - PNG under 50 ms on the monkey; the
1M-triangle SVG under 2 s.

    .venv/bin/python bench/svg.py [--rounds 7] [--skip-big]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))
MONKEY = ROOT.parent / "shared" / "models" / "thesis" / "monkey.json"


def measure(r, mesh, style_name, size, rounds, out):
    import toonshade
    from toonshade.export.svg import save_svg, style_svg_options
    from toonshade.styles import resolve_style
    style = resolve_style(style_name)
    opts = style_svg_options(style)
    png, svg, parts = [], [], []
    for k in range(rounds + 1):
        t0 = time.perf_counter()
        img = r.render(mesh, style=style, size=size)
        toonshade.save_png(img, out / "x.png")
        t1 = time.perf_counter()
        strokes = r.strokes(mesh, style=style, size=size, hidden=opts.get("hidden", "off") != "off")
        t2 = time.perf_counter()
        _, report = save_svg(strokes, out / "x.svg", report=True, **opts)
        t3 = time.perf_counter()
        if k:                                            # the first round warms the caches
            png.append(t1 - t0)
            svg.append(t3 - t1)
            parts.append((t2 - t1, t3 - t2))
    p, s = statistics.median(png) * 1e3, statistics.median(svg) * 1e3
    st, wr = (statistics.median(x) * 1e3 for x in zip(*parts))
    size_kb = (out / "x.svg").stat().st_size / 1024
    print(f"  {style_name:8} PNG {p:7.1f} ms   SVG {s:7.1f} ms (strokes {st:6.1f} + writing {wr:6.1f})   "
          f"SVG - PNG {s - p:+7.1f} ms   {report.paths} paths, {size_kb:.0f} KB")
    return p, s


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--skip-big", action="store_true")
    args = ap.parse_args()
    import toonshade
    with toonshade.Renderer(800, 700) as r, tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        print(f"{r.device}")
        if MONKEY.exists():
            mesh = toonshade.load(MONKEY)
            print(f"monkey ({len(mesh.indices):,} triangles), 800x700")
            for style in ("ink", "plotter"):
                measure(r, mesh, style, (800, 700), args.rounds, out)
        else:
            print(f"monkey: {MONKEY} not present")
        if not args.skip_big:
            from lines.meshes import big_sphere
            big = big_sphere(1_000_000)
            print(f"bumpy sphere ({len(big.indices):,} triangles), 800x700")
            t0 = time.perf_counter()
            r.strokes(big, style="ink", size=(800, 700))
            print(f"  first strokes (topology built): {time.perf_counter() - t0:.2f} s")
            measure(r, big, "ink", (800, 700), max(3, args.rounds // 2), out)


if __name__ == "__main__":
    main()
