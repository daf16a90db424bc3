"""The mesh-space line engine (toonshade.lines): quality and cost.

Quality, at 512x512, each of monkey, bunny, duck, spot and fandisk in the
`ink` and `cel` presets (tests/lines/quality.py, as tests/lines/test_quality.py):
dark connected components under 20 px in the preset's image (litter; goal
<= 5), the 5th-percentile luminance of its lines drawn black (goal <= 0.10),
and completeness against three.js r187's OutlineEffect from the same camera
(goal >= 0.95; skipped when the browser reference is not installed).

Cost: `cel` with mesh strokes (lines.method = "mesh", the default), `cel`
with G-buffer lines (lines.method = "image") and `diffuse`, rendered in turn
frame by frame in one run while the model turns (like bench/styles.py), at
800x700 on the thesis monkey (24,200 triangles) and on a generated
~1M-triangle bumpy sphere; medians and ratios to `diffuse` (goals: cel
<= 1.6x on the monkey, <= 2.0x on 1M). Then the engine's own split per frame,
one step after another (nothing overlapped, unlike the toon pipeline, which
finds the features while llvmpipe draws): features and their visibility
samples (lines.prepare), a depth pass of the engine's own standing in for the
geometry pass, visibility + chaining + shaping (LineFrame.finish), ribbons.

    .venv/bin/python bench/lines.py [--frames 30] [--skip-quality] [--skip-big]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path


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


def quality() -> None:
    import toonshade
    sys.path[:0] = [str(ROOT / "tests"), str(ROOT / "tests" / "lines")]
    import quality as q
    ref = None
    try:
        from outline_reference import OutlineReference
        ref = OutlineReference()
    except Exception as exc:                                  # no browser / npm three187
        print(f"  (no OutlineEffect reference: {exc})")
    out = ROOT / "tests" / "_artifacts" / "lines"
    print("quality at 512x512 (goals: litter <= 5, p5 <= 0.10, completeness >= 0.95)")
    print(f"  {'model':8} {'preset':6} {'litter':>6} {'p5 black':>8} {'complete':>8}")
    with toonshade.Renderer(q.SIZE, q.SIZE) as r:
        for name in q.MODELS:
            mesh = q.load(name)
            if mesh is None:
                print(f"  {name:8} (not in ../shared)")
                continue
            for preset in ("ink", "cel"):
                m = q.measure(r, mesh, preset, ref, out, name)
                c = f"{m['completeness']:8.3f}" if "completeness" in m else "       -"
                print(f"  {name:8} {preset:6} {m['litter']:6d} {m['p5']:8.3f} {c}")
    if ref is not None:
        ref.close()


def styles_cost(mesh, label: str, size, frames: int) -> dict:
    """cel (mesh strokes), cel (image lines) and diffuse in turn, frame by frame."""
    from toonshade import Renderer
    from toonshade.styles import apply_overrides, resolve_style
    styles = {"diffuse": resolve_style("diffuse"), "cel mesh": resolve_style("cel"),
              "cel image": apply_overrides(resolve_style("cel"), ["lines.method=image"])}
    times = {k: [] for k in styles}
    with Renderer(*size) as r:
        for k in range(frames + 3):
            for name, st in styles.items():
                t0 = time.perf_counter()
                r.render(mesh, style=st, yaw=k * 2.0)
                if k >= 3:
                    times[name].append(time.perf_counter() - t0)
    ms = {k: 1000.0 * statistics.median(v) for k, v in times.items()}
    d = ms["diffuse"]
    print(f"{label}: {mesh.triangle_count:,} triangles at {size[0]}x{size[1]}, {frames} frames each, in turn")
    for k, v in ms.items():
        print(f"  {k:10} {v:7.2f} ms  {v / d:5.2f}x diffuse")
    return ms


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
            yaw = k * 2.0
            t0 = time.perf_counter()
            r.render(mesh, style="diffuse", yaw=yaw)
            td = time.perf_counter() - t0
            with current(ctx):
                model, view, proj = fit_matrices(mesh, size, yaw, 0.0)
                t0 = time.perf_counter()
                frame = lines.prepare(mesh, model, view, proj, size, crease_angle=60.0)  # cel's
                t1 = time.perf_counter()
                # the depth pass stands in for the toon geometry pass (which has the depth already)
                depth = pv.depth.render(mesh, frame.projector.mvp, size)
                t2 = time.perf_counter()
                strokes = frame.finish(depth)
                t3 = time.perf_counter()
                fbo.use()
                fbo.clear(1.0, 1.0, 1.0, 1.0)
                lines.draw_strokes(ctx, fbo, strokes, (0, 0, 0), opaque=True)   # in place, as the toon styles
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
    print(f"  features + samples {ms(t_feat):7.2f} ms   depth pass + read-back {ms(t_depth):7.2f} ms   "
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
    import os
    print(pv.ctx.info["GL_RENDERER"], f"({os.cpu_count()} CPUs)")
    if not args.skip_quality:
        quality()
    monkey = load("monkey")
    if monkey is not None:
        styles_cost(monkey, "monkey", (800, 700), args.frames)
        cost(pv, monkey, "monkey engine", (800, 700), args.frames)
    if not args.skip_big:
        from tests.lines.meshes import big_sphere
        big = big_sphere(1_000_000)
        from toonshade import lines
        t0 = time.perf_counter()
        lines.topology(big, 60.0)
        print(f"1M mesh: topology (once per mesh) {time.perf_counter() - t0:.2f} s")
        styles_cost(big, "bumpy sphere", (800, 700), max(5, args.frames // 3))
        cost(pv, big, "bumpy sphere engine", (800, 700), max(5, args.frames // 3))
    pv.release()


if __name__ == "__main__":
    main()
