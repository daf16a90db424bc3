"""Animated frames against static ones (issue 25: an animated frame <= 1.3x a static frame).

A generated tube on two joints (tests/gltf_files.py: bent_cylinder) at about
2k and 200k triangles, and the Khronos sample models where ../shared or
TOONSHADE_GLTF_SAMPLES holds them, rendered at 800x700 frame by frame, one
after the other in one run: the same posed mesh drawn again (static: its GPU
buffers and line topology kept) and the clip's next pose (animated: posing in
numpy, a new upload, the lines' features on the new positions with the rest
pose's welding and edges). Prints medians, the ratio, and the split of an
animated frame (posing, line topology) with the full topology for comparison.

    .venv/bin/python bench/motion.py [--frames 20] [--style cel]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def cases():
    from gltf_files import bent_cylinder
    yield "tube 2k", bent_cylinder(rings=41, segments=24)
    yield "tube 200k", bent_cylinder(rings=501, segments=200)


def measure(label: str, data: bytes, style: str, frames: int) -> None:
    import importlib

    from toonshade import Renderer
    from toonshade.motion import clip_camera, load_animation
    topo = importlib.import_module("toonshade.lines.topology")
    anim = load_animation(data, label)
    times = anim.times(fps=frames / max(anim.clip().duration, 1e-6))
    size = (800, 700)
    cam = clip_camera(anim, None, 30.0, size[0] / size[1])
    t_static, t_anim, t_pose, t_topo, t_full = [], [], [], [], []
    with Renderer(*size) as r:
        still = anim.mesh_at(times[len(times) // 2])
        for k in range(len(times) + 2):
            t = float(times[k % len(times)])
            t0 = time.perf_counter()
            r.render(still, style=style, camera=cam)
            t1 = time.perf_counter()
            mesh = anim.mesh_at(t)
            t2 = time.perf_counter()
            r.render(mesh, style=style, camera=cam)
            t3 = time.perf_counter()
            posed = anim.mesh_at(t)
            t4 = time.perf_counter()
            topo.topology(posed, 60.0)
            t5 = time.perf_counter()
            topo.topology(replace(posed, rest=None), 60.0)
            t6 = time.perf_counter()
            if k >= 2:
                t_static.append(t1 - t0)
                t_anim.append(t3 - t1)
                t_pose.append(t2 - t1)
                t_topo.append(t5 - t4)
                t_full.append(t6 - t5)
    ms = lambda xs: 1000.0 * statistics.median(xs)           # noqa: E731
    print(f"{label}: {anim.rest.triangle_count:,} triangles, {style}, {size[0]}x{size[1]}, {len(t_anim)} frames")
    print(f"  static frame {ms(t_static):8.2f} ms   animated frame {ms(t_anim):8.2f} ms   "
          f"ratio {ms(t_anim) / ms(t_static):5.2f}x (goal <= 1.3x)")
    print(f"  of an animated frame: posing {ms(t_pose):7.2f} ms, line topology on the rest's edges "
          f"{ms(t_topo):7.2f} ms (made anew: {ms(t_full):7.2f} ms)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--style", default="cel")
    args = ap.parse_args()
    for label, data in cases():
        measure(label, data, args.style, args.frames)


if __name__ == "__main__":
    main()
