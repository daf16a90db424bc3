"""Animated frames against static ones (issue 25: an animated frame <= 1.3x a static frame).

A generated tube on two joints (tests/gltf_files.py: bent_cylinder) at about
2k and 200k triangles, and the Khronos sample models where ../shared or
TOONSHADE_GLTF_SAMPLES holds them, rendered at 800x700 frame by frame, one
after the other in one run: the same posed mesh drawn again (static: its GPU
buffers and line topology kept) and the clip's next pose (animated: posing in
numpy, a new upload, the lines' features on the new positions with the rest
pose's welding and edges). Prints medians, the ratio, and the split of an
animated frame (posing, line topology) with the full topology for comparison.

Then flicker: the clip in the `ink` and `cel` presets over 48 frames, each
frame's line pixels (dark), and the share of line pixel-frames that blink
(:func:`blinks`: a line there for one frame only, or gone for one frame,
beyond what 2 pixels of motion a frame explain); beside it the same for a
turntable of the rest pose over as many frames (a model that moves without
deforming). Last, the coverage against three.js r187 (GLTFLoader + AnimationMixer)
at 13 times of each of tests/test_motion_peer.py's clips.

    .venv/bin/python bench/motion.py [--frames 20] [--style cel]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def cases():
    from gltf_files import bent_cylinder
    yield "tube 2k", bent_cylinder(rings=41, segments=24)
    yield "tube 20k", bent_cylinder(rings=101, segments=100)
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


def _grown(mask, r: int):
    """``mask`` dilated by a (2r+1)-square."""
    out = mask.copy()
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            if dy or dx:
                out |= np.roll(np.roll(mask, dy, axis=0), dx, axis=1)
    return out


def blinks(masks, reach: int = 2) -> float:
    """The share of line pixel-frames that blink: a line pixel with no line within ``reach``
    pixels in the frames before and after (it appears for one frame), or a line pixel of
    the frame before whose place has a line again in the frame after but none within
    ``reach`` in between (it vanishes for one frame). A line that moves fewer than
    ``reach`` pixels a frame does neither: motion is not counted as flicker."""
    grown = [_grown(m, reach) for m in masks]
    blink = total = 0
    for k in range(1, len(masks) - 1):
        on = masks[k]
        total += int(on.sum())
        blink += int((on & ~grown[k - 1] & ~grown[k + 1]).sum())
        blink += int((masks[k - 1] & grown[k + 1] & ~grown[k]).sum())
    return blink / max(total, 1)


def _pixels(points, cam, size):
    """Screen pixels of model-space points under ``cam``."""
    m = np.asarray(cam.projection(size[0] / size[1]), float) @ np.asarray(cam.view, float)
    h = np.c_[points, np.ones(len(points))] @ m.T
    return (h[:, :2] / h[:, 3:4] * 0.5 + 0.5) * np.asarray(size, float)


def flicker(label: str, data: bytes, frames: int = 96) -> None:
    """:func:`blinks` of the clip's line pixels, its reach the most a vertex moves on screen
    in a frame (motion is no flicker), beside a turntable of the rest pose."""
    from toonshade import Renderer
    from toonshade.motion import clip_camera, load_animation
    anim = load_animation(data, label)
    c = anim.clip()
    times = c.start + (c.duration - c.start) * np.arange(frames) / frames
    size = (400, 350)
    cam = clip_camera(anim, None, frames / max(c.duration - c.start, 1e-6), size[0] / size[1])
    with Renderer(*size) as r:
        drawn = r.scene_camera(anim.rest, "ink", camera=cam)[0]
        screen = [_pixels(anim.mesh_at(t).positions, drawn, size) for t in times]
        move = max(float(np.sqrt(((b - a) ** 2).sum(axis=1)).max()) for a, b in zip(screen, screen[1:]))
        reach = max(2, int(np.ceil(move)) + 1)
        out = []
        for style in ("ink", "cel"):
            moving = [r.render(anim.mesh_at(t), style=style, camera=cam)[..., :3].min(axis=2) < 80 for t in times]
            turning = [f[..., :3].min(axis=2) < 80 for f in r.frames(anim.rest, style=style, count=frames)]
            out.append(f"{style} {100 * blinks(moving, reach):.2f} % (turntable of the rest pose "
                       f"{100 * blinks(turning, reach):.2f} %)")
    print(f"  flicker, {frames} frames at {size[0]}x{size[1]}, vertices move up to {move:.1f} px a frame "
          f"(reach {reach} px): " + "; ".join(out))


def peer() -> None:
    """Coverage IoU against three.js r187 (tests/test_motion_peer.py's cases), the worst
    sampled time of each; skipped with the reason where Chromium or three.js is missing."""
    sys.path.insert(0, str(ROOT / "tests"))
    from r73_reference import R73Unavailable
    try:
        from clip_reference import ClipReference
        ref = ClipReference()
    except R73Unavailable as exc:
        print(f"three.js r187 peer skipped: {exc}")
        return
    import test_motion_peer as cases
    from clip_reference import coverage_ious
    from toonshade import Renderer
    from toonshade.motion import load_animation
    with ref, Renderer(*cases.SIZE) as r:
        for case, (make, clip) in cases.CASES.items():
            data = make()
            c = load_animation(data, "case.glb").clip(clip)
            ious = coverage_ious(ref, r, data, c.name, np.linspace(c.start, c.duration, 13))
            print(f"  three.js r{ref.revision} coverage IoU, {case}: worst {min(ious):.4f}, median "
                  f"{statistics.median(ious):.4f} over {len(ious)} times")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--style", default="cel")
    args = ap.parse_args()
    for label, data in cases():
        measure(label, data, args.style, args.frames)
        if "200k" not in label:
            flicker(label, data)
    skin = ROOT / "tests" / "data" / "gltf" / "SimpleSkin.gltf"
    measure("SimpleSkin (Khronos)", skin.read_bytes(), args.style, args.frames)
    flicker("SimpleSkin (Khronos)", skin.read_bytes())
    peer()


if __name__ == "__main__":
    main()
