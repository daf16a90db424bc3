"""Benchmark: loading a ~1,000,000-triangle three.js format-3 model.

Builds (in a temporary folder, or --dir) a displaced grid of quads with
vertex normals (face type 33, like the thesis's io_three export of
monkey.json) and times, in one run on the same machine:

* ``toonshade.load`` (file read and JSON parse included);
* three.js r73 ``JSONLoader`` under Node (file read excluded, ``JSON.parse``
  + ``JSONLoader.parse`` included; ``BufferGeometry.fromGeometry``, which r73
  does before the first draw, reported separately);
* trimesh loading the same mesh as OBJ;
* smooth normals split at 40 degrees for the same triangles given without
  normals (what ``load(normals="auto")`` does for such a file; goal < 1 s);
* and, for the face-stream decoder's general path, toonshade.load of the
  same mesh with 30% of the quads, at random, written as two triangle
  records (type 32): the record types change ~200,000 times, so record
  starts come from pointer doubling rather than runs of one type.

    .venv/bin/python bench/load.py [--quads 500000] [--repeat 3]

Prints the best of ``--repeat`` runs and the ratio toonshade / r73 (goal <= 1.0).
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
THREE = ROOT / "tests" / "js" / "node_modules" / "three" / "three.js"

NODE_TIMER = r"""
const fs = require('fs');
const THREE = require(process.argv[1]);
const file = process.argv[2], repeat = +process.argv[3];
let best = [Infinity, Infinity, Infinity];
let triangles = 0;
for (let r = 0; r < repeat; r++) {
  const text = fs.readFileSync(file, 'utf8');
  const t0 = process.hrtime.bigint();
  const json = JSON.parse(text);
  const t1 = process.hrtime.bigint();
  const geometry = new THREE.JSONLoader().parse(json, '').geometry;
  const t2 = process.hrtime.bigint();
  const buffer = new THREE.BufferGeometry().fromGeometry(geometry);
  const t3 = process.hrtime.bigint();
  triangles = geometry.faces.length;
  const s = [Number(t1 - t0) / 1e9, Number(t2 - t0) / 1e9, Number(t3 - t2) / 1e9];
  if (s[1] < best[1]) best = s;
  if (global.gc) global.gc();
}
console.log(JSON.stringify({json_parse: best[0], jsonloader: best[1], from_geometry: best[2], triangles}));
"""


def build_grid(quads: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(vertices (V,3), normals (V,3), quads (Q,4)) of a displaced square grid."""
    side = int(round(np.sqrt(quads)))
    n = side + 1
    u, v = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
    h = 0.1 * np.sin(6 * u) * np.cos(5 * v)
    vertices = np.stack([u, h, v], axis=-1).reshape(-1, 3)
    dhdu = 0.6 * np.cos(6 * u) * np.cos(5 * v)
    dhdv = -0.5 * np.sin(6 * u) * np.sin(5 * v)
    normals = np.stack([-dhdu, np.ones_like(u), -dhdv], axis=-1).reshape(-1, 3)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    i, j = np.meshgrid(np.arange(side), np.arange(side), indexing="ij")
    a = (i * n + j).reshape(-1)
    quads_idx = np.stack([a, a + n, a + n + 1, a + 1], axis=1)   # counter-clockwise seen from +y
    return vertices, normals, quads_idx


def _numbers(values: np.ndarray, fmt: str) -> str:
    return ",".join(fmt % x for x in values.reshape(-1))


def quad_records(quads: np.ndarray) -> np.ndarray:
    """Type 33 records: quad + vertex normals (normal index = vertex index)."""
    return np.concatenate([np.full((len(quads), 1), 33), quads, quads], axis=1).reshape(-1)


def mixed_records(quads: np.ndarray, share: float = 0.3, seed: int = 0) -> tuple[np.ndarray, int]:
    """As quad_records, but a random ``share`` of the quads as two type-32
    triangle records (a,b,d), (b,c,d): the same triangles in the same order.
    Returns the stream and how many times the record type changes in it."""
    split = np.random.default_rng(seed).random(len(quads)) < share
    length = np.where(split, 14, 9)
    start = np.concatenate([[0], np.cumsum(length)[:-1]])
    out = np.empty(int(length.sum()), dtype=np.int64)
    q = quads[~split]
    out[start[~split, None] + np.arange(9)] = np.concatenate([np.full((len(q), 1), 33), q, q], axis=1)
    q = quads[split]
    a, b, c, d = q.T
    t1, t2 = np.stack([a, b, d], 1), np.stack([b, c, d], 1)
    rec = np.concatenate([np.full((len(q), 1), 32), t1, t1, np.full((len(q), 1), 32), t2, t2], axis=1)
    out[start[split, None] + np.arange(14)] = rec
    return out, int((np.diff(split.astype(np.int8)) != 0).sum())


def write_threejs(path: Path, vertices, normals, faces: np.ndarray) -> None:
    doc = (
        '{\n"metadata": {"version": 3, "type": "Geometry", "generator": "toonshade bench"},\n'
        f'"name": "grid",\n"scale": 1.0,\n'
        f'"vertices": [{_numbers(vertices, "%.6g")}],\n'
        f'"normals": [{_numbers(normals, "%.6g")}],\n'
        f'"faces": [{",".join(map(str, faces.tolist()))}]\n}}\n'
    )
    path.write_text(doc)


def write_obj(path: Path, vertices, normals, quads) -> None:
    lines = ["v %.6g %.6g %.6g" % tuple(v) for v in vertices]
    lines += ["vn %.6g %.6g %.6g" % tuple(n) for n in normals]
    q = quads + 1
    lines += [f"f {a}//{a} {b}//{b} {c}//{c} {d}//{d}" for a, b, c, d in q.tolist()]
    path.write_text("\n".join(lines) + "\n")


def best_of(repeat: int, fn) -> tuple[float, object]:
    best, result = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t)
    return best, result


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quads", type=int, default=500_000, help="quads in the model (2 triangles each)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--dir", type=Path, help="keep the generated files here")
    ap.add_argument("--skip-obj", action="store_true", help="skip the trimesh OBJ figure")
    args = ap.parse_args()

    import toonshade

    work = args.dir or Path(tempfile.mkdtemp(prefix="toonshade-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    js_path, obj_path = work / "grid.json", work / "grid.obj"
    vertices, normals, quads = build_grid(args.quads)
    t = time.perf_counter()
    write_threejs(js_path, vertices, normals, quad_records(quads))
    if not args.skip_obj:
        write_obj(obj_path, vertices, normals, quads)
    print(f"model: {len(quads):,} quads = {2 * len(quads):,} triangles, {len(vertices):,} vertices; "
          f"{js_path.stat().st_size / 1e6:.1f} MB three.js JSON (written in {time.perf_counter() - t:.1f} s)")

    ours, mesh = best_of(args.repeat, lambda: toonshade.load(js_path))
    print(f"toonshade.load (three.js JSON 3)      {ours:8.3f} s   "
          f"({mesh.triangle_count:,} triangles, {mesh.vertex_count:,} vertices)")

    node = shutil.which("node")
    r73 = None
    if node is None or not THREE.exists():
        print("three.js r73 JSONLoader (Node)        skipped: Node or tests/js/node_modules/three missing "
              "(run `make test` once)")
    else:
        out = subprocess.run([node, "--max-old-space-size=8192", "--expose-gc", "-e", NODE_TIMER,
                              str(THREE), str(js_path), str(args.repeat)],
                             check=True, capture_output=True, text=True).stdout
        r = json.loads(out.strip().splitlines()[-1])
        r73 = r["jsonloader"]
        print(f"three.js r73 JSON.parse+JSONLoader   {r73:8.3f} s   "
              f"(JSON.parse alone {r['json_parse']:.3f} s; then fromGeometry {r['from_geometry']:.3f} s; "
              f"{r['triangles']:,} triangles)")

    mixed_path = work / "grid_mixed.json"
    mixed_faces, changes = mixed_records(quads)
    write_threejs(mixed_path, vertices, normals, mixed_faces)
    mixed, mesh2 = best_of(args.repeat, lambda: toonshade.load(mixed_path))
    assert mesh2.triangle_count == mesh.triangle_count
    print(f"toonshade.load, mixed quads/triangles {mixed:8.3f} s   (same triangles; record types change "
          f"{changes:,} times)")

    if not args.skip_obj:
        import trimesh
        obj_time, tm = best_of(args.repeat, lambda: trimesh.load(obj_path, force="mesh", process=False))
        print(f"trimesh.load (same mesh as OBJ)       {obj_time:8.3f} s   ({len(tm.faces):,} triangles)")

    # smooth normals for a file that has none (load(normals="auto") on such a
    # file; here forced on the same mesh), split at the auto crease angle
    from toonshade.mesh.load import AUTO_CREASE_ANGLE
    from toonshade.mesh.normals import with_smooth_normals
    flat = toonshade.Mesh(positions=mesh.positions[mesh.indices.reshape(-1)],
                          indices=np.arange(3 * mesh.triangle_count).reshape(-1, 3))
    from toonshade.mesh import normals as normals_module
    smooth, smoothed = best_of(args.repeat, lambda: with_smooth_normals(flat, AUTO_CREASE_ANGLE))
    steps = normals_module.RELAX_STEPS
    try:                                                  # the same without relaxing the fans' normals
        normals_module.RELAX_STEPS = 0
        unrelaxed, _ = best_of(args.repeat, lambda: with_smooth_normals(flat, AUTO_CREASE_ANGLE))
    finally:
        normals_module.RELAX_STEPS = steps
    print(f"smooth normals, split at {AUTO_CREASE_ANGLE:g} degrees  {smooth:8.3f} s   "
          f"({flat.triangle_count:,} triangles, unindexed as a file without normals; "
          f"{smoothed.vertex_count:,} vertices after; goal < 1 s: {'met' if smooth < 1 else 'NOT met'}); "
          f"{unrelaxed:.3f} s without the {steps} relaxing steps")

    if r73 is not None:
        ratio = ours / r73
        print(f"ratio toonshade / r73 = {ratio:.2f}  (goal <= 1.0: {'met' if ratio <= 1.0 else 'NOT met'})")
    if args.dir is None:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
