"""`toonshade batch` throughput: a collection of >= 100 models (generated tori
and spheres of 1k-100k triangles, plus the shipped and ../shared models), 4
views x 2 styles (cel, ink) at 512x512, PNG; images/s with 1 and 2 local
workers and through a local Ray with 2 actors, the share of the workers' time
in load / render / encode, and each worker's memory over the batch. Then the
goal's own figure: `cel` alone on the models of up to 50k triangles, 4 views,
2 workers.

Every figure is wall time of the whole ``toonshade.batch`` call (planning,
worker start: spawn, imports, GL context, shader compiles; the manifest),
except that Ray's own start (``ray.init``: a cluster is already running when
a user passes ``--ray ADDRESS``) is timed and printed on its own; the actors'
start (imports, GL context) is counted, as the pool's workers' is. Each line
carries the 1-minute load average when it finished and ``other_load``, the share
of the machine's CPU that other processes used during the run (a shared machine
is noisy: a figure is this machine's only where that is near 0). Before any
run it compiles the package's bytecode (as ``pip install`` does) and times a
fixed piece of CPU work that the goal's issue timed on its machine (Pillow's
PNG encode of the cel monkey at 512x512), so that a slower machine can be
told from slower code.

    .venv/bin/python bench/batch.py [--models 100] [--size 512] [--no-ray] [--repeat N] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
GOAL_TRIANGLES = 50_000           # the goal: >= 60 images/s for cel on meshes up to 50k triangles
#: the issue that set the goal: "one process ... encodes its [the cel monkey's 512x512] PNG in 10.7 ms"
GOAL_MACHINE_PILLOW_MS = 10.7
SHARED = Path(os.environ.get("TOONSHADE_SHARED", ROOT.parent / "shared")) / "models"


def write_ply(path: Path, pos: np.ndarray, tri: np.ndarray) -> None:
    header = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(pos)}\nproperty float x\n"
              f"property float y\nproperty float z\nelement face {len(tri)}\n"
              "property list uchar int vertex_indices\nend_header\n").encode()
    faces = np.zeros(len(tri), dtype=[("n", "u1"), ("i", "<i4", 3)])
    faces["n"], faces["i"] = 3, tri
    path.write_bytes(header + pos.astype("<f4").tobytes() + faces.tobytes())


def grid_mesh(kind: str, triangles: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """A torus or a sphere-like closed grid of about ``triangles`` triangles, with random bumps."""
    n = max(8, int(np.sqrt(triangles)))
    m = max(4, -(-triangles // (2 * n)))                   # at least ``triangles``
    u = np.linspace(0, 2 * np.pi, n, endpoint=False)[:, None]
    v = np.linspace(0, 2 * np.pi, m, endpoint=False)[None, :]
    bump = 1 + 0.08 * np.sin(rng.integers(2, 7) * u + rng.uniform(0, 6)) * np.cos(rng.integers(2, 7) * v)
    if kind == "torus":
        r = rng.uniform(0.25, 0.45) * bump
        x, y, z = (1 + r * np.cos(v)) * np.cos(u), r * np.sin(v), (1 + r * np.cos(v)) * np.sin(u)
    else:                                       # a bumpy closed "sphere" seen as a torus of zero hole
        th = (v + 1e-3) / 2                     # 0..pi
        x, y, z = bump * np.sin(th) * np.cos(u), bump * np.cos(th) * rng.uniform(0.7, 1.4), bump * np.sin(th) * np.sin(u)
    pos = np.stack([x, y, z], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    a, b = i * m + j, ((i + 1) % n) * m + j
    c, d = ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m
    tri = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return pos, tri


def make_collection(folder: Path, count: int) -> list[Path]:
    import toonshade
    folder.mkdir(parents=True, exist_ok=True)
    shipped = []
    for sub in ("classic", "thesis"):
        for p in sorted((SHARED / sub).glob("*")) if (SHARED / sub).is_dir() else []:
            if p.suffix.lower() in (".obj", ".ply", ".stl", ".glb", ".json"):
                shipped.append(p)
    pkg = Path(toonshade.__file__).parent / "examples"
    shipped += sorted(p for p in pkg.rglob("*") if p.suffix.lower() in (".obj", ".ply", ".stl", ".glb"))
    out = []
    for p in shipped:
        try:
            n = len(toonshade.load(p).indices)
        except toonshade.ToonshadeError:
            continue
        if not 1000 <= n <= 100_000:                        # the collection is 1k-100k triangles
            continue
        dst = folder / "shipped" / p.parent.name / p.name            # spot.obj is both shipped and in ../shared
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(p, dst)
        if p.suffix == ".obj":
            for extra in p.parent.glob(p.stem + "*"):       # mtl, textures
                if extra != p:
                    shutil.copy(extra, dst.parent / extra.name)
        out.append(dst)
    rng = np.random.default_rng(7)
    sizes = np.exp(rng.uniform(np.log(1000), np.log(100_000), max(0, count - len(out))))
    for k, t in enumerate(sizes):
        kind = "torus" if k % 2 else "blob"
        pos, tri = grid_mesh(kind, int(t), rng)
        path = folder / "generated" / f"{kind}{k:03d}_{len(tri)}.ply"
        path.parent.mkdir(exist_ok=True)
        write_ply(path, pos, tri)
        out.append(path)
    return out


def compile_package(package) -> str:
    """Compile the package's modules to bytecode, as ``pip install`` does: a
    worker process then reads them instead of compiling every module from
    source at its start (a source checkout run with PYTHONDONTWRITEBYTECODE=1
    never writes them: ~0.2 s of CPU more per worker)."""
    import compileall
    root = Path(package.__file__).resolve().parent
    ok = compileall.compile_dir(str(root), quiet=1)
    return f"compiled ({root})" if ok else f"not all compiled ({root})"


def reference_encode_ms(repeat: int = 7) -> float | None:
    """Pillow's PNG encode (zlib, its own filter choice) of the cel monkey
    at 512x512, median ms: a fixed piece of CPU work that the goal's
    machine timed when the goal was set (:data:`GOAL_MACHINE_PILLOW_MS`), so
    that a reader can tell this machine's speed from the code's."""
    import io
    from PIL import Image
    import toonshade
    path = SHARED / "thesis" / "monkey.json"
    if not path.is_file():
        return None
    with toonshade.Renderer(512, 512) as r:
        img = r.render(toonshade.load(path), style="cel")
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        Image.fromarray(img).save(io.BytesIO(), format="PNG")
        times.append(time.perf_counter() - t0)
    return 1000 * statistics.median(times)


def machine_busy_s() -> float | None:
    """CPU seconds the whole machine has been busy (all processes, /proc/stat), or None."""
    try:
        with open("/proc/stat") as f:
            ticks = [int(v) for v in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None
    return (sum(ticks) - ticks[3] - ticks[4]) / os.sysconf("SC_CLK_TCK")      # less idle and iowait


def run(models, outdir: Path, workers: int, size: int, ray: str | None = None, styles: str = "cel,ink",
        label: str = ""):
    import toonshade
    stats: list[dict] = []
    shutil.rmtree(outdir, ignore_errors=True)
    busy0, own0 = machine_busy_s(), time.process_time()
    t0 = time.perf_counter()
    rows = toonshade.batch(models, outdir, styles=styles, views=4, size=(size, size), workers=workers,
                           ray=ray, progress=False, stats=stats)
    wall = time.perf_counter() - t0
    busy1, own = machine_busy_s(), time.process_time() - own0
    ok = [r for r in rows if not r.get("error")]
    parts = {k: sum(s.get(k, 0.0) for s in stats) for k in ("load", "render", "encode")}
    total = sum(parts.values()) or 1.0
    mem: dict[int, list[float]] = {}
    for s in stats:
        if "pid" in s:
            mem.setdefault(s["pid"], []).append(s["rss_mb"])
    workers_cpu = sum(max(s.get("cpu_s", 0.0) for s in stats if s.get("pid") == pid) for pid in mem)
    # what else ran meanwhile: the machine's busy time less this run's own (driver, workers; Ray's
    # own daemons count as other), as a share of all the cores over the run
    others = (None if busy0 is None or busy1 is None else
              max(0.0, (busy1 - busy0) - own - workers_cpu) / (wall * (os.cpu_count() or 1)))
    return {"run": label, "styles": styles, "models": len(models), "workers": workers, "ray": ray is not None,
            "images": len(ok), "failed": len(rows) - len(ok),
            "seconds": round(wall, 2), "images_per_s": round(len(ok) / wall, 2),
            "share": {k: round(v / total, 3) for k, v in parts.items()},
            "memory_mb": {str(pid): {"first": round(v[0]), "last": round(v[-1]), "max": round(max(v)),
                                     "median": round(statistics.median(v))} for pid, v in mem.items()},
            "memory_growth_mb": round(statistics.median([v[-1] - v[0] for v in mem.values()]) if mem else 0.0),
            # flat, not leaking: what the second half of each worker's jobs added (the first ones import
            # readers lazily, e.g. trimesh for glTF, and fill caches)
            "memory_growth_second_half_mb": round(statistics.median([v[-1] - v[len(v) // 2] for v in mem.values()])
                                                  if mem else 0.0),
            "lp_num_threads": sorted({str(s.get("lp_threads")) for s in stats}),
            # CPU time of the workers (every thread, their start included) per image: less at the
            # mercy of other load than images/s; cores / this = images/s with no waiting at all
            "worker_cpu_ms_per_image": round(1000 * workers_cpu / max(1, len(ok)), 1),
            "other_load": None if others is None else round(others, 3),
            "load_average": round(os.getloadavg()[0], 2)}


def run_one_core(models, outdir: Path, size: int, **kw):
    """One worker with this process (and so its worker) held to one core
    (``sched_setaffinity``): one core's worth, what two workers on two cores are
    measured against. (One worker on the whole machine also uses the second core:
    llvmpipe's threads and the PNG thread.)"""
    if not hasattr(os, "sched_setaffinity"):
        return None
    cores = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(cores)})
    try:
        return run(models, outdir, 1, size, **kw)
    finally:
        os.sched_setaffinity(0, cores)


def _steady_work(args) -> int:
    """Rounds of frame-like work (array arithmetic and a sort over an image's
    worth of memory, a plain Python loop) done in ``seconds`` from the wall-clock
    time ``start`` on (so that processes started one after another work together)."""
    start, seconds = args
    a = np.random.default_rng(0).random(512 * 512)
    while time.time() < start:
        time.sleep(0.001)
    t0 = time.perf_counter()
    rounds = 0
    while time.perf_counter() - t0 < seconds:
        b = np.sort(a[: 1 << 16]) + a[:1 << 16] * 1.5
        c = np.sqrt(a * a + 2.0)
        s = 0
        for i in range(2000):
            s += i * i
        rounds += 1 + int(b[0] + c[0] > 1e9)
    return rounds


def machine_scaling(seconds: float = 3.0, repeat: int = 2) -> float:
    """How much work two processes do together against one, on work that
    shares nothing (:func:`_steady_work`), best of ``repeat`` each, one and two
    in turn: the ceiling this machine puts on "2 workers / 1 worker", whatever
    the workers do."""
    import multiprocessing as mp
    one, two = 0, 0
    with mp.get_context("spawn").Pool(2) as pool:
        pool.map(_steady_work, [(0.0, 0.1)] * 2)          # both up before anything is timed
        for _ in range(repeat):
            one = max(one, pool.map(_steady_work, [(time.time() + 0.3, seconds)])[0])
            two = max(two, sum(pool.map(_steady_work, [(time.time() + 0.3, seconds)] * 2, chunksize=1)))
    return two / one


def run_ray(models, outdir: Path, workers: int, size: int, **kw):
    """The same work through a local Ray with ``workers`` actors; ``ray.init``
    timed apart (``ray_init_s``), the rest (actor start included) in the figure."""
    import ray
    t0 = time.perf_counter()
    ray.init(num_cpus=os.cpu_count(), include_dashboard=False, logging_level="ERROR", log_to_driver=False)
    init_s = time.perf_counter() - t0
    try:
        res = run(models, outdir, workers, size, ray="auto", **kw)
    finally:
        ray.shutdown()
    res["ray_init_s"] = round(init_s, 2)
    res["images_per_s_with_ray_init"] = round(res["images"] / (res["seconds"] + init_s), 2)
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--models", type=int, default=100)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--no-ray", action="store_true")
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--repeat", type=int, default=1, help="run every configuration N times, interleaved; "
                    "report the best (and the median): on a shared machine the least disturbed run")
    ap.add_argument("--keep", type=Path, default=None, help="keep the collection and outputs here")
    args = ap.parse_args()
    work = args.keep or Path(tempfile.mkdtemp(prefix="toonshade-bench-batch-"))
    models = make_collection(work / "models", args.models)
    import toonshade
    compiled = compile_package(toonshade)
    ref = reference_encode_ms()
    print(f"the package's bytecode: {compiled}; this machine against the one the goal was set on: "
          + (f"Pillow encodes the cel monkey at 512x512 as PNG in {ref:.1f} ms (that machine: "
             f"{GOAL_MACHINE_PILLOW_MS} ms)" if ref is not None else f"no {SHARED / 'thesis'}, not measured"),
          flush=True)
    tris = [len(toonshade.load(m).indices) for m in models]
    print(f"{len(models)} models, {min(tris)}-{max(tris)} triangles (median {int(np.median(tris))}); "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"{len(models) * 8} images per run at {args.size}x{args.size}; load average {os.getloadavg()[0]:.2f}", flush=True)
    small = [m for m, t in zip(models, tris) if t <= GOAL_TRIANGLES]
    have_ray = False
    if not args.no_ray:
        try:
            import ray  # noqa: F401
            have_ray = True
        except ImportError:
            print("ray: not installed, skipped", flush=True)
    configs = [("one", lambda: run(models, work / "out1", 1, args.size, label="mix, 1 worker")),
               ("core", lambda: run_one_core(models, work / "outcore", args.size, label="mix, 1 worker on one core")),
               ("two", lambda: run(models, work / "out2", 2, args.size, label="mix, 2 workers"))]
    if have_ray:
        configs.append(("ray", lambda: run_ray(models, work / "outray", 2, args.size, label="mix, Ray, 2 actors")))
    configs.append(("goal", lambda: run(small, work / "outgoal", 2, args.size, styles="cel",
                                        label=f"cel, <= {GOAL_TRIANGLES} triangles, 2 workers")))
    results = []
    runs: dict[str, list[dict]] = {key: [] for key, _ in configs}
    for rep in range(args.repeat):                      # interleaved: a burst of load elsewhere hits one run, not a config
        for key, fn in configs:
            res = fn()
            if res is None:
                continue
            res["repeat"] = rep
            runs[key].append(res)
            results.append(res)
            print(json.dumps(res), flush=True)
    best = {key: max(rs, key=lambda r: r["images_per_s"]) for key, rs in runs.items() if rs}
    how = f"best of {args.repeat}, " if args.repeat > 1 else ""

    def fig(key):
        rs = sorted(r["images_per_s"] for r in runs[key])
        more = f" (median {round(statistics.median(rs), 2)})" if len(rs) > 1 else ""
        b = best[key]
        return (f"{b['images_per_s']} images/s{more}, load average {b['load_average']}, "
                f"others used {100 * (b['other_load'] or 0):.0f}% of the CPU")

    one, two = best["one"]["images_per_s"], best["two"]["images_per_s"]
    # within one repetition the two ran minutes apart, on the same VM moment (its speed drifts)
    paired = [t["images_per_s"] / o["images_per_s"] for o, t in zip(runs["one"], runs["two"])]
    each = f"; within each repetition: {', '.join(f'{r:.2f}x' for r in paired)}" if len(paired) > 1 else ""
    print(f"1 worker: {fig('one')}; 2 workers: {fig('two')}; 2 workers / 1 worker: {two / one:.2f}x ({how}mix{each})",
          flush=True)
    scaling = machine_scaling()
    print(f"this machine, 2 processes of independent array + Python work / 1: {scaling:.2f}x (the ceiling on "
          f"2 workers / 1 worker; one worker also uses some of the second core: its PNG thread)", flush=True)
    if "core" in best:
        core = best["core"]["images_per_s"]
        print(f"1 worker held to one core: {fig('core')}; 2 workers / 1 worker on one core: {two / core:.2f}x; "
              f"1 worker on 2 cores / on one core: {one / core:.2f}x", flush=True)
    if have_ray:
        r = best["ray"]
        print(f"Ray, 2 actors: {fig('ray')}; Ray / local pool: {r['images_per_s'] / two:.2f} (Ray's own start, "
              f"ray.init, {r['ray_init_s']} s, not counted; counted: {r['images_per_s_with_ray_init'] / two:.2f})",
              flush=True)
    g = best["goal"]
    print(f"cel on the {len(small)} models of up to {GOAL_TRIANGLES} triangles, 4 views, 2 workers: {fig('goal')} "
          f"({g['images']} images in {g['seconds']} s, everything counted; {how.rstrip(', ') or 'one run'})", flush=True)
    if args.json:
        args.json.write_text(json.dumps({"models": len(models), "results": results}, indent=1))
    if args.keep is None:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
