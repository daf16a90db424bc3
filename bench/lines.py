"""The mesh-space line engine (toonshade.lines): quality and cost.

Quality, at 512x512, strokes alone on white (black ink, ssaa 1, crease angle
60 as the `cel` preset), yaw 0 and 0.7: dark connected components under
20 px (litter; goal <= 5 per model) and the 5th-percentile luminance of the
line pixels (black is black: goal <= 0.10; also with the `ink` colour #101014).

Cost per frame, the model turning (median over frames, after warm-up):
features (CPU, before the depth is needed), reading the depth back, the
visibility test + chaining + stroke shaping (CPU), and the ribbons (GL),
on the thesis monkey (24,200 triangles) at 800x700 and on a generated
~1M-triangle bumpy sphere; `diffuse` rendered in the same run for scale.

    .venv/bin/python bench/lines.py [--frames 30] [--skip-quality] [--skip-big]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "models"
sys.path.insert(0, str(ROOT))
MODELS = {"monkey": SHARED / "thesis" / "monkey.json", "bunny": SHARED / "classic" / "bunny.ply",
          "duck": SHARED / "classic" / "Duck.glb", "spot": None, "fandisk": SHARED / "classic" / "fandisk.obj"}
INK = (0x10 / 255, 0x10 / 255, 0x14 / 255)


def load(name):
    import toonshade
    from toonshade import examples
    path = MODELS[name]
    if path is None:
        return examples.load(name)
    if not path.exists():
        return None
    return toonshade.load(path)


def quality(pv) -> None:
    from toonshade.image import save_png
    from toonshade.lines.measure import ink_p5, litter
    out = ROOT / "tests" / "_artifacts" / "lines"
    print("quality at 512x512 (strokes alone, crease_angle 60)")
    print(f"  {'model':8} {'yaw':>4} {'strokes':>7} {'litter':>6} {'p5 black':>8} {'p5 #101014':>10}")
    for name in MODELS:
        mesh = load(name)
        if mesh is None:
            print(f"  {name:8} (not in ../shared)")
            continue
        for yaw in (0.0, 0.7):
            s = pv.strokes(mesh, (512, 512), yaw, crease_angle=60.0)
            img = pv.render(mesh, (512, 512), yaw, strokes=s)
            ink = pv.render(mesh, (512, 512), yaw, strokes=s, color=INK)
            save_png(img, out / f"bench_{name}_yaw{yaw}.png")
            print(f"  {name:8} {yaw:4.1f} {len(s):7d} {litter(img):6d} {ink_p5(img):8.3f} {ink_p5(ink):10.3f}")


def cost(pv, mesh, label: str, size, frames: int) -> None:
    """Engine frames and `diffuse` frames alternate, so machine load hits both alike."""
    from toonshade import Renderer, lines
    from toonshade.gl.context import current
    from toonshade.lines.preview import fit_matrices
    ctx = pv.ctx
    t_feat, t_depth, t_finish, t_draw, t_diff, counts = [], [], [], [], [], []
    with Renderer(*size) as r:
        with current(ctx):
            tex = ctx.texture(size, 4)
            fbo = ctx.framebuffer(color_attachments=[tex])
        for k in range(frames + 3):
            yaw = k / 30.0
            t0 = time.perf_counter()
            r.render(mesh, style="diffuse", yaw=yaw)
            td = time.perf_counter() - t0
            with current(ctx):
                model, view, proj = fit_matrices(mesh, size, yaw, 0.0)
                t0 = time.perf_counter()
                frame = lines.prepare(mesh, model, view, proj, size, crease_angle=60.0)
                t1 = time.perf_counter()
                # the depth pass stands in for the toon geometry pass (which has the depth already)
                depth = pv.depth.render(mesh, frame.projector.mvp, size)
                t2 = time.perf_counter()
                strokes = frame.finish(depth)
                t3 = time.perf_counter()
                fbo.use()
                fbo.clear(1.0, 1.0, 1.0, 1.0)
                lines.draw_strokes(ctx, fbo, strokes, (0, 0, 0))
                fbo.read(components=1)                     # wait for the rasteriser
                t4 = time.perf_counter()
            if k >= 3:
                t_diff.append(td)
                t_feat.append(t1 - t0)
                t_depth.append(t2 - t1)
                t_finish.append(t3 - t2)
                t_draw.append(t4 - t3)
                counts.append((len(frame.segments), len(strokes), len(strokes.points)))
        with current(ctx):
            fbo.release()
            tex.release()
    ms = lambda xs: 1000.0 * statistics.median(xs)           # noqa: E731
    seg, st, pts = (int(statistics.median(c)) for c in zip(*counts))
    cpu = ms([a + b for a, b in zip(t_feat, t_finish)])
    print(f"{label}: {mesh.triangle_count:,} triangles at {size[0]}x{size[1]}, {frames} frames turning; "
          f"{seg} segments -> {st} strokes, {pts} points")
    print(f"  features {ms(t_feat):7.2f} ms   depth pass + read-back {ms(t_depth):7.2f} ms   "
          f"visibility+chain+strokes {ms(t_finish):7.2f} ms   ribbons + read-back (GL) {ms(t_draw):7.2f} ms")
    print(f"  engine CPU per frame {cpu:.2f} ms; diffuse frame (alternating) {ms(t_diff):.2f} ms "
          f"(engine CPU = {cpu / ms(t_diff):.2f}x diffuse)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--skip-quality", action="store_true")
    ap.add_argument("--skip-big", action="store_true")
    args = ap.parse_args()
    from toonshade.lines.preview import LinePreview
    pv = LinePreview()
    print(pv.ctx.info["GL_RENDERER"])
    if not args.skip_quality:
        quality(pv)
    monkey = load("monkey")
    if monkey is not None:
        cost(pv, monkey, "monkey", (800, 700), args.frames)
    if not args.skip_big:
        from tests.lines.meshes import big_sphere
        t0 = time.perf_counter()
        big = big_sphere(1_000_000)
        from toonshade import lines
        lines.topology(big, 60.0)
        print(f"1M mesh: topology (once per mesh) {time.perf_counter() - t0:.2f} s incl. generation")
        cost(pv, big, "bumpy sphere", (800, 700), max(5, args.frames // 3))
    pv.release()


if __name__ == "__main__":
    main()
