"""Render cost of toonshade's styles: `cel`, `ink`, `sketch`, `gooch`, `thesis`, `diffuse`.

Same run, same mesh and size as bench/render.py: the thesis monkey (24,200
triangles), 800x700, every frame read back to host memory, the model turning.
Within a round the styles take turns frame by frame (a change of machine
load hits every style alike); a round's figure is its median frame, and the
median round counts. Prints ms/frame and each style's ratio to
`diffuse` against the goals (cel <= 1.5x, every preset <= 2.5x).

    .venv/bin/python bench/styles.py [--frames 30] [--rounds 3] [--model PATH] [--camera fit|thesis]
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_MODEL = ROOT.parent / "shared" / "models" / "thesis" / "monkey.json"
W, H = 800, 700
YAW_STEP = math.degrees(1.0) / 30.0      # degrees a frame: the thesis's Animate at 30 frames/s
STYLES = ("cel", "ink", "sketch", "gooch", "thesis", "diffuse")
GOALS = {"cel": 1.5}
DEFAULT_GOAL = 2.5


def bench(model: Path, frames: int, rounds: int, camera: str | None) -> dict:
    import toonshade
    mesh = toonshade.load(model)
    times: dict[str, list[float]] = {s: [] for s in STYLES}
    with toonshade.Renderer(W, H) as r:
        device = r.device
        for s in STYLES:                                   # warm-up: compile, upload
            for k in range(3):
                r.render(mesh, style=s, yaw=k * YAW_STEP, camera=camera)
        for _ in range(rounds):
            per_frame: dict[str, list[float]] = {s: [] for s in STYLES}
            for k in range(frames):
                for s in STYLES:
                    t0 = time.perf_counter()
                    img = r.render(mesh, style=s, yaw=k * YAW_STEP, camera=camera)
                    per_frame[s].append((time.perf_counter() - t0) * 1000.0)
                    assert img.shape == (H, W, 4)
            for s in STYLES:
                times[s].append(statistics.median(per_frame[s]))
    return {"device": device, "triangles": mesh.triangle_count, "times": times}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", type=Path, default=DEFAULT_MODEL)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--camera", choices=("fit", "thesis"), default=None,
                    help="one camera for every style [default: each style's own, as bench/render.py]")
    args = ap.parse_args()
    if not args.model.exists():
        sys.exit(f"model {args.model} not found (pass --model)")
    res = bench(args.model, args.frames, args.rounds, args.camera)
    med = {s: statistics.median(t) for s, t in res["times"].items()}
    print(f"machine: {res['device']}, {os.cpu_count()} CPU cores")
    print(f"mesh: {args.model.name}, {res['triangles']:,} triangles; {W}x{H}, every frame read back, "
          f"{args.frames} frames x {args.rounds} rounds, model turning, camera: {args.camera or 'per style'}")
    base = med["diffuse"]
    for s in STYLES:
        rounds = ", ".join(f"{t:.1f}" for t in res["times"][s])
        line = f"  {s:8s} {med[s]:7.1f} ms/frame  {med[s] / base:5.2f}x diffuse   rounds: {rounds}"
        if s in ("cel", "ink", "sketch", "gooch"):
            goal = GOALS.get(s, DEFAULT_GOAL)
            line += f"   (goal <= {goal}x: {'met' if med[s] / base <= goal else 'NOT met'})"
        print(line)


if __name__ == "__main__":
    main()
