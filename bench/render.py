"""Render cost: toonshade `thesis` vs `diffuse` vs pyrender's OffscreenRenderer.

Same run, same mesh (the thesis monkey, 24,200 triangles), 800x700, every
frame read back to host memory, the model turning. pyrender runs in a
subprocess (its PyOpenGL EGL platform and moderngl do not share a process
well). toonshade's styles take turns frame by frame and the median frame
counts, so a noisy shared machine biases no style; pyrender runs before and
after them and its median round counts. Prints ms/frame and the ratios
against the goals (thesis <= 2.0x diffuse, thesis <= 0.33x pyrender).

    .venv/bin/python bench/render.py [--frames 40] [--rounds 3] [--model PATH]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_MODEL = ROOT.parent / "shared" / "models" / "thesis" / "monkey.json"
W, H = 800, 700
YAW_STEP = math.degrees(1.0) / 30.0   # degrees a frame: the thesis's Animate, 1 rad/s at 30 frames/s


def bench_toonshade(model: Path, frames: int, rounds: int) -> dict:
    """ms/frame per round for each case; within a round the cases take turns
    frame by frame, so a change of machine load hits every case alike."""
    import toonshade
    from toonshade.protocol import default_shaders
    mesh = toonshade.load(model)
    vs, fs = default_shaders()
    cases = {"thesis": {"style": "thesis"}, "diffuse": {"style": "diffuse"},
             "protocol": {"vertex_shader": vs, "fragment_shader": fs}}
    times: dict[str, list[float]] = {c: [] for c in cases}
    with toonshade.Renderer(W, H) as r:
        device = r.device
        for kwargs in cases.values():                      # warm-up: compile, upload
            for k in range(3):
                r.render(mesh, yaw=k * YAW_STEP, **kwargs)
        for _ in range(rounds):
            per_frame: dict[str, list[float]] = {c: [] for c in cases}
            for k in range(frames):
                for c, kwargs in cases.items():
                    t0 = time.perf_counter()
                    img = r.render(mesh, yaw=k * YAW_STEP, **kwargs)
                    per_frame[c].append((time.perf_counter() - t0) * 1000.0)
                    assert img.shape == (H, W, 4)
            for c in cases:
                times[c].append(statistics.median(per_frame[c]))
    return {"device": device, "triangles": mesh.triangle_count, **times}


def pyrender_worker(model: str, frames: int, rounds: int) -> None:
    """Runs in the subprocess: prints a JSON list of ms/frame per round."""
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    import numpy as np
    import pyrender
    import trimesh

    import toonshade
    from toonshade.camera import THESIS_CAMERA, rotation_y
    mesh = toonshade.load(model)
    tm = trimesh.Trimesh(vertices=mesh.positions, faces=mesh.indices, vertex_normals=mesh.normals, process=False)
    material = pyrender.MetallicRoughnessMaterial(baseColorFactor=(0.0, 0.6, 0.5, 1.0))
    scene = pyrender.Scene(bg_color=(0.933, 0.933, 0.98, 1.0), ambient_light=(0.1, 0.1, 0.1))
    node = scene.add(pyrender.Mesh.from_trimesh(tm, material=material, smooth=True))
    cam_pose = np.linalg.inv(THESIS_CAMERA.view)
    scene.add(pyrender.PerspectiveCamera(yfov=np.radians(45.0), znear=1.0, zfar=10000.0, aspectRatio=W / H),
              pose=cam_pose)
    scene.add(pyrender.DirectionalLight(intensity=3.0), pose=cam_pose)
    r = pyrender.OffscreenRenderer(W, H)
    for k in range(3):
        scene.set_pose(node, rotation_y(math.radians(k * YAW_STEP)))
        r.render(scene)
    out = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for k in range(frames):
            scene.set_pose(node, rotation_y(math.radians(k * YAW_STEP)))
            color, depth = r.render(scene)
        out.append((time.perf_counter() - t0) / frames * 1000.0)
        assert color.shape[:2] == (H, W)
    r.delete()
    print(json.dumps(out))


def bench_pyrender(model: Path, frames: int, rounds: int) -> list[float] | str:
    try:
        import pyrender  # noqa: F401
    except ImportError:
        return "pyrender is not installed (pip install -e '.[bench]')"
    env = dict(os.environ, PYOPENGL_PLATFORM="egl")
    proc = subprocess.run([sys.executable, __file__, "--pyrender-worker", str(model),
                           "--frames", str(frames), "--rounds", str(rounds)],
                          capture_output=True, text=True, env=env)
    if proc.returncode != 0:
        return "pyrender failed: " + (proc.stderr.strip().splitlines() or ["?"])[-1]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", type=Path, default=DEFAULT_MODEL)
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--pyrender-worker", metavar="MODEL", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.pyrender_worker:
        pyrender_worker(args.pyrender_worker, args.frames, args.rounds)
        return
    if not args.model.exists():
        sys.exit(f"model {args.model} not found (pass --model)")

    # pyrender first and last, toonshade between, so drift in machine load shows
    py_a = bench_pyrender(args.model, args.frames, max(1, args.rounds // 2 + 1))
    ts = bench_toonshade(args.model, args.frames, args.rounds)
    py_b = bench_pyrender(args.model, args.frames, max(1, args.rounds // 2))

    thesis = statistics.median(ts["thesis"])
    diffuse = statistics.median(ts["diffuse"])
    print(f"machine: {ts['device']}, {os.cpu_count()} CPU cores")
    print(f"mesh: {args.model.name}, {ts['triangles']:,} triangles; {W}x{H}, every frame read back, "
          f"{args.frames} frames x {args.rounds} rounds, model turning")
    print(f"  thesis    {thesis:7.1f} ms/frame   rounds: {', '.join(f'{t:.1f}' for t in ts['thesis'])}")
    print(f"  diffuse   {diffuse:7.1f} ms/frame   rounds: {', '.join(f'{t:.1f}' for t in ts['diffuse'])}")
    protocol = statistics.median(ts["protocol"])
    print(f"  protocol  {protocol:7.1f} ms/frame   rounds: {', '.join(f'{t:.1f}' for t in ts['protocol'])}"
          f"   (shaders/thesis.vert+frag through the three-pass user protocol: {protocol / diffuse:.2f}x diffuse)")
    ok_d = thesis / diffuse <= 2.0
    print(f"  thesis / diffuse  = {thesis / diffuse:.2f}x  (goal <= 2.0x: {'met' if ok_d else 'NOT met'})")
    if isinstance(py_a, str) or isinstance(py_b, str):
        print(f"  pyrender: {py_a if isinstance(py_a, str) else py_b}")
        return
    py = statistics.median(py_a + py_b)
    print(f"  pyrender  {py:7.1f} ms/frame   rounds: {', '.join(f'{t:.1f}' for t in py_a + py_b)}")
    ok_p = thesis / py <= 0.33
    print(f"  thesis / pyrender = {thesis / py:.2f}x  (goal <= 0.33x: {'met' if ok_p else 'NOT met'})")
    best_t, best_d, best_p = min(ts["thesis"]), min(ts["diffuse"]), min(py_a + py_b)
    print(f"  best rounds (least disturbed by other load): thesis {best_t:.1f}, diffuse {best_d:.1f}, "
          f"pyrender {best_p:.1f} ms/frame: thesis / diffuse {best_t / best_d:.2f}x, "
          f"thesis / pyrender {best_t / best_p:.2f}x")


if __name__ == "__main__":
    main()
