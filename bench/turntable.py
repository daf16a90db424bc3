"""Turntable throughput: frames/s of a 120-frame 512x512 turntable of the
thesis monkey to GIF and to MP4, the time spent rendering vs encoding, with
encoding in the rendering thread and in a background thread; and PyVista's
``orbit_on_path`` + ``open_gif`` (and ``open_movie``) on the same mesh, same
run, same size and frame count.

    .venv/bin/python bench/turntable.py [--frames 120] [--size 512] [--no-pyvista]

Goal (issue 4): encoding costs less than rendering.
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MONKEY = ROOT.parent / "shared" / "models" / "thesis" / "monkey.json"


def toonshade_render_only(renderer, mesh, n: int) -> dict:
    start = time.perf_counter()
    for _ in renderer.frames(mesh, count=n, turns=1):
        pass
    wall = time.perf_counter() - start
    return {"wall": wall, "fps": n / wall}


def toonshade_run(renderer, mesh, target: Path, n: int, background: bool) -> dict:
    from toonshade.export import open_writer

    render_s = 0.0
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    with open_writer(target, fps=30, background=background) as writer:
        frames = renderer.frames(mesh, count=n, turns=1)
        while True:
            t = time.perf_counter()
            frame = next(frames, None)
            render_s += time.perf_counter() - t
            if frame is None:
                break
            writer.write(frame)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    child_cpu = (after.ru_utime - children.ru_utime) + (after.ru_stime - children.ru_stime)
    return {"wall": wall, "render": render_s, "encode": writer.encode_seconds, "child_cpu": child_cpu,
            "fps": n / wall, "bytes": target.stat().st_size}


def pyvista_run(mesh, target: Path, n: int, size: int, kind: str) -> dict:
    import pyvista as pv

    pv.OFF_SCREEN = True
    faces = np.hstack([np.full((len(mesh.indices), 1), 3, np.int64), mesh.indices.astype(np.int64)])
    poly = pv.PolyData(mesh.positions.astype(np.float64), faces.ravel())
    plain = kind.endswith(", no MSAA")               # like toonshade's default ssaa=1
    kind = kind.removesuffix(", no MSAA")
    if plain:
        pv.global_theme.multi_samples = 1               # each case runs in its own process
        pv.global_theme.anti_aliasing = None
    plotter = pv.Plotter(off_screen=True, window_size=(size, size))
    plotter.add_mesh(poly, color="tan", smooth_shading=True)
    plotter.set_background("white")
    viewup = (0.0, 1.0, 0.0)
    path = plotter.generate_orbital_path(factor=2.0, n_points=n, viewup=viewup)
    if kind == "render only":
        plotter.show(auto_close=False)
    elif kind == "gif":
        plotter.open_gif(str(target), fps=30)
    else:
        plotter.open_movie(str(target), framerate=30)
    start = time.perf_counter()
    plotter.orbit_on_path(path, focus=poly.center, write_frames=kind != "render only", viewup=viewup,
                          step=0.0)
    plotter.close()
    wall = time.perf_counter() - start
    out = {"wall": wall, "fps": n / wall}
    if kind != "render only":
        out["bytes"] = target.stat().st_size
    return out


def pyvista_subprocess(model: Path, target: Path, n: int, size: int, kind: str) -> dict:
    """pyvista_run in a fresh interpreter: VTK's EGL context must not share a
    process with toonshade's (it leaves toonshade's renders garbage)."""
    command = [sys.executable, __file__, "--model", str(model), "--frames", str(n), "--size", str(size),
               "--pyvista-case", kind, "--pyvista-target", str(target)]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"PyVista {kind} failed: {done.stderr.strip().splitlines()[-1:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def row(name: str, r: dict) -> str:
    parts = [f"{name:<34}", f"{r['fps']:7.1f} frames/s", f"{r['wall']:6.2f} s"]
    if "render" in r:
        parts.append(f"render {r['render']:5.2f} s ({100 * r['render'] / r['wall']:3.0f}%)")
        parts.append(f"encode {r['encode']:5.2f} s ({100 * r['encode'] / r['wall']:3.0f}%)")
    if r.get("child_cpu"):
        parts.append(f"ffmpeg CPU {r['child_cpu']:5.2f} s")
    if "bytes" in r:
        parts.append(f"{r['bytes'] / 1024:7.0f} KiB")
    return "  ".join(parts)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=120)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--model", type=Path, default=MONKEY)
    parser.add_argument("--repeat", type=int, default=3, help="runs of each case; the fastest is kept")
    parser.add_argument("--no-pyvista", action="store_true")
    parser.add_argument("--pyvista-case", help=argparse.SUPPRESS)
    parser.add_argument("--pyvista-target", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if not args.model.exists():
        print(f"model {args.model} not found (../shared is absent?)")
        return 1

    import toonshade

    mesh = toonshade.load(args.model)
    if args.pyvista_case:                           # worker: one PyVista case, result as JSON
        print(json.dumps(pyvista_run(mesh, args.pyvista_target, args.frames, args.size, args.pyvista_case)))
        return 0
    n, size = args.frames, args.size
    renderer = toonshade.Renderer(width=size, height=size)
    renderer.render(mesh, yaw=0.0)                  # compile shaders, upload the mesh
    print(f"{args.model.name}: {len(mesh.indices)} triangles, {n} frames at {size}x{size}, 30 fps, "
          f"turns=1, style default")
    results: dict[str, dict] = {}

    def keep_best(name: str, result: dict) -> None:
        if name not in results or result["wall"] < results[name]["wall"]:
            results[name] = result

    runs = [("toonshade render only", lambda tmp: toonshade_render_only(renderer, mesh, n))]
    for ext in ("gif", "mp4"):
        for background in (False, True):
            runs.append((f"toonshade {ext} ({'background thread' if background else 'same thread'})",
                         lambda tmp, ext=ext, bg=background:
                         toonshade_run(renderer, mesh, tmp / f"t{bg}.{ext}", n, bg)))
    if not args.no_pyvista:
        try:
            import pyvista  # noqa: F401
        except ImportError as exc:
            print(f"PyVista not run: {exc} (pip install -e .[bench])")
        else:
            for kind in ("render only", "gif", "mp4", "gif, no MSAA"):
                runs.append((f"pyvista {kind}",
                             lambda tmp, kind=kind:
                             pyvista_subprocess(args.model, tmp / f"p.{kind[:3]}", n, size, kind)))
    with tempfile.TemporaryDirectory() as tmp:
        for attempt in range(args.repeat):           # interleaved, best of --repeat: the machine is shared
            for name, run in runs:
                keep_best(name, run(Path(tmp)))
            print(f"  pass {attempt + 1}/{args.repeat} done", flush=True)
    for name, _ in runs:
        print(row(name, results[name]))
    print()
    for ext in ("gif", "mp4"):
        same = results[f"toonshade {ext} (same thread)"]
        back = results[f"toonshade {ext} (background thread)"]
        cost = same["encode"] + same["child_cpu"]         # for MP4, include ffmpeg's own CPU time
        verdict = "met" if cost < same["render"] else "NOT met"
        print(f"{ext}: encoding/rendering = {cost / same['render']:.2f} (goal < 1: {verdict}); "
              f"background thread speed-up x{back['fps'] / same['fps']:.2f}")
        if f"pyvista {ext}" in results:
            best = max(same["fps"], back["fps"])
            print(f"{ext}: toonshade / pyvista frames/s = {best / results[f'pyvista {ext}']['fps']:.2f}")
    if "pyvista gif, no MSAA" in results:
        best = max(results["toonshade gif (same thread)"]["fps"], results["toonshade gif (background thread)"]["fps"])
        print(f"gif: toonshade / pyvista without its default 8x MSAA = "
              f"{best / results['pyvista gif, no MSAA']['fps']:.2f}")
    if "pyvista render only" in results:
        ratio = results["toonshade render only"]["fps"] / results["pyvista render only"]["fps"]
        print(f"render only: toonshade (toon passes) / pyvista (one shaded pass) frames/s = {ratio:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
