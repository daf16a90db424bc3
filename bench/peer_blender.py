"""toonshade's lines against Blender's Freestyle (issue "Lines that never break", item 6).

The shared models in two views at 512x512, the same camera for both (toonshade's
fit camera: its view matrix, field of view, near and far, handed to a Blender
camera), the same crease angle (Freestyle's angle between faces is 180 degrees less
toonshade's angle between normals). toonshade draws `plotter` (black centre lines,
hidden lines removed); Freestyle draws silhouette, border, crease and external
contour, visible only, 2 px (bench/blender_freestyle.py, inside `bpy`). Printed per
model and view: recall (Freestyle's line pixels with toonshade ink within 2 px),
precision (toonshade's line pixels with Freestyle ink within 2 px), specks (dark
components under 20 px in toonshade's image), and warm seconds per image for both
(toonshade: render + PNG write of each of `plotter`, `ink` and `cel`, taking turns,
the Renderer and mesh kept; Blender: one bpy process kept, its render + PNG write)
and their ratios against the goal of 10x, then the medians.

Blender: PyPI `bpy==5.2.3`, which needs Python 3.13. The bench makes `.bench/bpy`
(a venv of the first Python 3.13 it finds: $BPY_PYTHON, `python3.13` on PATH, or
pyenv's) and installs bpy there once; where there is none it says why and stops.

    .venv/bin/python bench/peer_blender.py [--size 512] [--out DIR] [MODEL ...]
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "models"
sys.path.insert(0, str(ROOT / "tests"))
MODELS = {"monkey": "thesis/monkey.json", "bunny": "classic/bunny.ply", "duck": "classic/Duck.glb",
          "spot": "classic/spot.obj", "fandisk": "classic/fandisk.obj", "suzanne": "classic/suzanne.ply",
          "teapot": "classic/teapot.stl"}
VIEWS = {"front": (0.0, 0.0), "side-above": (126.05, 25.78)}          # (yaw, pitch), degrees
BPY = "bpy==5.2.3"
STILLS = ("plotter", "ink", "cel")      # the warm stills timed against Freestyle
GOAL = 10.0                             # a warm still at >= 10x Freestyle, per model


def blender_python() -> tuple[str | None, str]:
    """The Python of a venv with bpy, made here if need be; or None and why not."""
    venv = ROOT / ".bench" / "bpy"
    py = venv / "bin" / "python"
    if py.exists() and subprocess.run([str(py), "-c", "import bpy"], capture_output=True).returncode == 0:
        return str(py), ""
    found = [os.environ.get("BPY_PYTHON"), shutil.which("python3.13"),
             *sorted(glob.glob(os.path.expanduser("~/.pyenv/versions/3.13*/bin/python3.13")))]
    base = next((p for p in found if p and Path(p).exists()), None)
    if base is None:
        return None, "no Python 3.13 on this machine (set BPY_PYTHON), which PyPI's bpy 5.2 needs"
    print(f"  setting up {BPY} in {venv} with {base} (once)", flush=True)
    if subprocess.run([base, "-m", "venv", str(venv)]).returncode != 0:
        return None, f"{base} -m venv failed"
    if subprocess.run([str(py), "-m", "pip", "install", "-q", BPY]).returncode != 0:
        return None, f"pip could not install {BPY}"
    return str(py), ""


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("names", nargs="*")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-cold", dest="no_cold", action="store_true", help="skip the cold commands")
    a = ap.parse_args()
    py, why = blender_python()
    if py is None:
        print(f"skipped: {why}")
        return
    import toonshade
    from outline_reference import completeness
    from PIL import Image
    from toonshade.lines import topology
    from toonshade.lines.measure import litter, luminance
    from toonshade.styles import apply_overrides, resolve_style
    style = apply_overrides(resolve_style("plotter"), ["background=#ffffff"])
    crease = float(style.lines.crease_angle)
    names = a.names or list(MODELS)
    tmp = Path(tempfile.mkdtemp(prefix="peer_blender_"))
    job, ours, ours_s, labels = {}, [], [], []
    with toonshade.Renderer(a.size, a.size) as r:
        for name in names:
            path = SHARED / MODELS[name]
            if not path.exists():
                print(f"  (skipped {name}: ../shared is absent)")
                continue
            mesh = toonshade.load(path)
            for view, (yaw, pitch) in VIEWS.items():
                i = len(labels)
                strokes = r.strokes(mesh, style, yaw=yaw, pitch=pitch)
                model, view_m, proj = strokes.matrices
                topo = topology(mesh, crease)
                faces = topo.corners[(topo.corners[:, 0] != topo.corners[:, 1]) & (topo.corners[:, 1] != topo.corners[:, 2])
                                     & (topo.corners[:, 0] != topo.corners[:, 2])]
                world = topo.positions @ np.asarray(model)[:3, :3].T + np.asarray(model)[:3, 3]
                a22, a23 = proj[2, 2], proj[2, 3]
                job.update({f"{i}_positions": world, f"{i}_faces": faces, f"{i}_view": np.asarray(view_m),
                            f"{i}_fovy": 2 * np.arctan(1 / proj[1, 1]), f"{i}_near": a23 / (a22 - 1),
                            f"{i}_far": a23 / (a22 + 1), f"{i}_crease": 180.0 - crease,
                            f"{i}_shift": np.array([proj[0, 2] / 2, proj[1, 2] / 2])})
                warm = {}
                for st in STILLS:                                  # taking turns, best of the repeats
                    st_obj = style if st == "plotter" else resolve_style(st)
                    r.render(mesh, st_obj, yaw=yaw, pitch=pitch)
                    warm[st] = (st_obj, [])
                for _ in range(a.repeat):
                    for st, (st_obj, times) in warm.items():
                        t = time.perf_counter()
                        img = r.render(mesh, st_obj, yaw=yaw, pitch=pitch)
                        toonshade.save_png(img, tmp / f"ours{i}_{st}.png")
                        times.append(time.perf_counter() - t)
                        if st == "plotter":
                            ours_img = img
                ours.append(ours_img)
                ours_s.append({st: min(times) for st, (_, times) in warm.items()})
                labels.append((name, view))
    job["count"], job["size"] = len(labels), a.size
    np.savez(tmp / "job.npz", **job)
    t = time.perf_counter()
    proc = subprocess.run([py, str(ROOT / "bench" / "blender_freestyle.py"), str(tmp / "job.npz"), str(tmp)],
                          capture_output=True, text=True)
    cold = time.perf_counter() - t
    if proc.returncode != 0:
        print(f"skipped: Blender failed: {proc.stderr.strip().splitlines()[-1:] or proc.returncode}")
        return
    theirs_s = {}
    for line in proc.stdout.splitlines():
        if line.startswith("{"):
            rec = json.loads(line)
            theirs_s[rec["job"]] = rec["seconds"]
    print(f"{'model':<9} {'view':<11} {'recall':>7} {'precision':>9} {'specks':>6} {'Freestyle s':>11} "
          + " ".join(f"{st + ' s':>10} {'ratio':>6}" for st in STILLS))
    rows = []
    for i, (name, view) in enumerate(labels):
        fs = np.asarray(Image.open(tmp / f"{i}.png"))
        theirs = fs[..., 3] > 127
        mine = luminance(ours[i]) < 0.5
        rec, prec = completeness(theirs, mine), completeness(mine, theirs)
        specks = litter(ours[i])
        ratios = [theirs_s[i] / ours_s[i][st] for st in STILLS]
        rows.append((rec, prec, specks, theirs_s[i], *[ours_s[i][st] for st in STILLS], *ratios))
        print(f"{name:<9} {view:<11} {rec:7.3f} {prec:9.3f} {specks:6d} {theirs_s[i]:11.3f} "
              + " ".join(f"{ours_s[i][st]:10.3f} {q:5.1f}x" for st, q in zip(STILLS, ratios)), flush=True)
        if a.out:
            a.out.mkdir(parents=True, exist_ok=True)
            rgb = np.full(mine.shape + (3,), 255, np.uint8)
            rgb[theirs] = (255, 80, 80)
            rgb[mine] = (0, 0, 0)
            rgb[mine & theirs] = (120, 0, 120)
            Image.fromarray(rgb).save(a.out / f"{name}-{view}.png")
    med = [statistics.median(c) for c in zip(*rows)]
    k = len(STILLS)
    print(f"{'median':<21} {med[0]:7.3f} {med[1]:9.3f} {med[2]:6.0f} {med[3]:11.3f} "
          + " ".join(f"{med[4 + j]:10.3f} {med[4 + k + j]:5.1f}x" for j in range(k)))
    print(f"worst recall {min(r[0] for r in rows):.3f}, worst precision {min(r[1] for r in rows):.3f}; "
          f"Blender's process for all {len(rows)} images {cold:.1f} s")
    if not a.no_cold:
        cold_commands(py, job, labels, tmp, a.size)
    for j, st in enumerate(STILLS):
        worst = min(r[4 + k + j] for r in rows)
        print(f"warm {st} still (render + PNG write) against Freestyle: worst {worst:.1f}x, median "
              f"{med[4 + k + j]:.1f}x (goal >= {GOAL:g}x per model: {'met' if worst >= GOAL else 'NOT met'})")


def import_profile(cmd: list[str], top: int = 8) -> list[tuple[str, float]]:
    """The modules that take longest to import in ``cmd`` (``-X importtime``,
    cumulative seconds), top-level packages only, longest first."""
    proc = subprocess.run([sys.executable, "-X", "importtime", *cmd], capture_output=True, text=True)
    out = {}
    for line in proc.stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            _, cum, name = (p.strip() for p in line[len("import time:"):].split("|"))
            if cum.isdigit() and not name.startswith(" ") and "." not in name:
                out[name] = max(out.get(name, 0.0), int(cum) / 1e6)
    return sorted(out.items(), key=lambda kv: -kv[1])[:top]


def cold_commands(py: str, job: dict, labels: list, tmp: Path, size: int, repeat: int = 3) -> None:
    """A cold `toonshade render MODEL --style ink` (a new process: imports,
    GL context, load, render, PNG) against a cold Blender process drawing
    the same model's Freestyle lines (bpy imported, the scene built, one
    render, PNG), per model in the front view, best of ``repeat``; then the
    import profile of the command."""
    exe = str(Path(sys.executable).with_name("toonshade"))
    print(f"\ncold commands (front view, {size}x{size}, best of {repeat}): `toonshade render MODEL --style ink` "
          f"against a new Blender process")
    print(f"{'model':<9} {'toonshade s':>11} {'Blender s':>10} {'ratio':>6}")
    ratios = []
    for i, (name, view) in enumerate(labels):
        if view != "front":
            continue
        one = {key.split("_", 1)[1]: value for key, value in job.items() if key.startswith(f"{i}_")}
        np.savez(tmp / f"cold{i}.npz", **{f"0_{key}": value for key, value in one.items()}, count=1, size=size)
        ours, theirs = [], []
        for _ in range(repeat):
            t = time.perf_counter()
            subprocess.run([exe, "render", str(SHARED / MODELS[name]), "--style", "ink", "--size", f"{size}x{size}",
                            "-o", str(tmp / f"cold{i}.png")], check=True, capture_output=True)
            ours.append(time.perf_counter() - t)
            t = time.perf_counter()
            subprocess.run([py, str(ROOT / "bench" / "blender_freestyle.py"), str(tmp / f"cold{i}.npz"),
                            str(tmp / f"cold{i}")], check=True, capture_output=True)
            theirs.append(time.perf_counter() - t)
        ratio = min(theirs) / min(ours)
        ratios.append(ratio)
        print(f"{name:<9} {min(ours):11.2f} {min(theirs):10.2f} {ratio:5.1f}x", flush=True)
    if ratios:
        print(f"cold command against a cold Blender process: worst {min(ratios):.1f}x, median "
              f"{statistics.median(ratios):.1f}x (goal >= 3x: {'met' if min(ratios) >= 3 else 'NOT met'})")
    prof = import_profile(["-c", "import toonshade.cli.render, toonshade.render, toonshade.mesh.load"])
    print("import profile of the command (cumulative s): " + ", ".join(f"{n} {sec:.3f}" for n, sec in prof))


if __name__ == "__main__":
    main()
