"""`toonshade batch` / `toonshade.batch`: sources, layout, manifest, failures, resume, AOVs,
the local pool against one process and against Ray (same bytes, same manifest)."""
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import toonshade
from toonshade.cli import main

from conftest import shared_path

SIZE = "96x80"
TIMING = ("seconds",)


def cli(*args):
    return CliRunner().invoke(main, ["batch", *map(str, args)])


@pytest.fixture(scope="module")
def collection(tmp_path_factory):
    """A folder (nested) with two models and a broken file, and a CSV manifest with overrides."""
    root = tmp_path_factory.mktemp("collection")
    (root / "models" / "sub").mkdir(parents=True)
    shutil.copy(shared_path("models", "classic", "spot.obj"), root / "models" / "spot.obj")
    shutil.copy(shared_path("models", "classic", "teapot.stl"), root / "models" / "sub" / "teapot.stl")
    (root / "models" / "sub" / "broken.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")   # cut short
    (root / "rows.csv").write_text("model,style,views,name\nmodels/spot.obj,ink,3,spot-ink\n")
    return root


def _strip(rows):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


def _files(out: Path) -> dict:
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()
            and p.name != "manifest.jsonl"}


def test_batch_cli_layout_manifest_failures_resume(collection, tmp_path):
    out = tmp_path / "out"
    args = [collection / "models", collection / "rows.csv", "-o", out, "--styles", "cel,ink", "--views", "2",
            "--size", SIZE, "--aov", "depth,normal,mask", "--workers", "2"]
    res = cli(*args)
    assert res.exit_code == 1, res.output                      # the broken model failed, the rest went on
    assert "toonshade: batch: 4 of 15 images failed (1 model); first:" in res.output
    assert "broken.off" in res.output.splitlines()[-1]
    lines = (out / "manifest.jsonl").read_text().splitlines()
    rows = [json.loads(line) for line in lines]
    assert lines == [json.dumps(r, sort_keys=True) for r in rows]        # canonical JSON text, a row a line
    # order: sources in order (folder sorted, recursive), then styles, then views
    views = ["az000_el20", "az180_el20"]
    expected = [(m, st, v) for m in ("spot.obj", "broken.off", "teapot.stl") for st in ("cel", "ink") for v in views]
    expected += [("spot.obj", "ink", v) for v in ("az000_el20", "az120_el20", "az240_el20")]
    assert [(Path(r["model"]).name, r["style"], r["view"]) for r in rows] == expected
    broken = [r for r in rows if r["error"]]
    assert len(broken) == 4 and all("broken.off" in r["error"] and r["files"] == {} for r in broken)
    assert not (out / "broken").exists()                        # nothing half-written
    ok = [r for r in rows if not r["error"]]
    spot = ok[0]
    assert spot["model_sha256"] == __import__("hashlib").sha256((collection / "models/spot.obj").read_bytes()).hexdigest()
    assert spot["triangles"] == len(toonshade.load(collection / "models/spot.obj").indices)
    assert spot["style_parameters"]["lines"]["width"] > 0 and spot["camera"]["width"] == 96
    assert spot["files"]["png"] == "spot/cel/az000_el20.png"
    manifest_row = [r for r in rows if r["stem"] == "spot-ink"]
    assert [r["view"] for r in manifest_row] == ["az000_el20", "az120_el20", "az240_el20"]
    assert all(r["style"] == "ink" for r in manifest_row)
    for r in ok:
        for f in r["files"].values():
            assert (out / f).is_file()
    assert not list(out.rglob("*.tmp")) and not (out / "manifest.jsonl.partial").exists()

    # AOVs: coverage = the image's model pixels, depth in metres along the view axis, normals face the camera
    from toonshade.camera_json import camera_from_record
    mesh = toonshade.load(collection / "models/spot.obj")
    camera, extras = camera_from_record(spot["camera"])
    with toonshade.Renderer(*extras["size"]) as r:                 # the row's camera draws the row's image
        again = r.render(mesh, "cel", camera=camera)
        alpha = r.render(mesh, "diffuse", camera=camera, transparent=True)[:, :, 3] > 0
    assert np.array_equal(again, np.asarray(Image.open(out / spot["files"]["png"])))
    mask = np.asarray(Image.open(out / spot["files"]["mask"])) > 0
    assert (mask & alpha).sum() / (mask | alpha).sum() > 0.97
    depth = np.asarray(Image.open(out / spot["files"]["depth"]))
    assert depth.dtype == np.uint16 and (depth[~mask] == 0).all() and (depth[mask] > 0).all()
    metres = depth[mask] / spot["depth_scale"]
    cam = spot["camera"]
    assert cam["near"] <= metres.min() and metres.max() <= cam["far"]
    # the depth of the pixel under a projected vertex is its camera z where it is seen, never less
    p = np.c_[mesh.positions, np.ones(len(mesh.positions))] @ np.array(cam["opencv"]["object_to_camera"]).T
    uv = p[:, :3] @ np.array(cam["opencv"]["K"]).T
    uv = np.rint(uv[:, :2] / uv[:, 2:]).astype(int)
    hit = depth[uv[:, 1], uv[:, 0]] / spot["depth_scale"]
    pad = np.pad(mask, 1)
    inside = np.all([pad[uv[:, 1] + 1 + dy, uv[:, 0] + 1 + dx] for dy in (-1, 0, 1) for dx in (-1, 0, 1)], axis=0)
    near_front = np.abs(hit - p[:, 2]) < 0.01              # visible vertices: depth = their camera z
    assert near_front.mean() > 0.1                          # (hidden ones lie behind what is seen there:)
    assert (hit[inside] <= p[inside, 2] + 0.05).mean() > 0.98     # (half a pixel on a steep slope: ~0.05)
    normal = np.asarray(Image.open(out / spot["files"]["normal"])).astype(float) / 127.5 - 1
    # (a few silhouette pixels of thin parts, horn and ear tips, get interpolated normals turned a little away)
    assert (normal[mask][:, 2] >= -0.01).mean() > 0.995
    assert np.abs(np.linalg.norm(normal[mask], axis=1) - 1).max() < 0.02

    # --resume: nothing drawn again (same bytes, same mtimes); a changed parameter draws again
    stamps = {f: (out / f).stat().st_mtime_ns for r in ok for f in r["files"].values()}
    res = cli(*args, "--resume")
    assert res.exit_code == 1
    again = [json.loads(line) for line in (out / "manifest.jsonl").read_text().splitlines()]
    assert _strip(again) == _strip(rows)
    assert {f: (out / f).stat().st_mtime_ns for f in stamps} == stamps
    res = cli(*args, "--resume", "--set", "seed=3")
    changed = [json.loads(line) for line in (out / "manifest.jsonl").read_text().splitlines()]
    assert all((out / f).stat().st_mtime_ns != stamps[f] for r in changed if not r["error"]
               for f in r["files"].values())


def test_style_parameters_encoded_once_give_the_same_text():
    """The driver encodes a style's parameters once (batching.run._Encoded);
    a row's text is json.dumps's all the same, key order and unicode included."""
    from toonshade.batching.run import _Encoded
    enc = _Encoded()
    style = toonshade.styles.resolve_style("cel")
    params = enc.parameters(style)
    assert enc.parameters(style) is params and params["lines"]["width"] > 0
    row = {"view": "az000", "style_parameters": params, "camera": {"K": [[1.5, 0, 2]], "near": 0.1},
           "error": None, "model": "d\u00e9j\u00e0.obj", "files": {}}
    assert enc.dumps(row, "style_parameters") == json.dumps(row, sort_keys=True)
    again = json.loads(json.dumps(row))                  # equal parameters, another object: encoded afresh
    assert enc.dumps(again, "style_parameters") == json.dumps(again, sort_keys=True)
    key = {"style": params, "size": [64, 64], "model_sha256": None, "view": {"camera": Path("x")}}
    assert enc.dumps(key, "style", str) == json.dumps(key, sort_keys=True, default=str)


def test_aov_of_a_facing_quad_is_exact(tmp_path):
    """A square at z = 0 seen head on: depth = the eye's distance to it everywhere, normals +z, full mask."""
    quad = tmp_path / "quad.obj"
    quad.write_text("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n")
    (row,) = toonshade.batch([quad], tmp_path / "o", views=1, elevation=0, size=(64, 64), aov="depth,normal,mask",
                             workers=0)
    eye_z = row["camera"]["eye"][2]
    mask = np.asarray(Image.open(tmp_path / "o" / row["files"]["mask"])) > 0
    depth = np.asarray(Image.open(tmp_path / "o" / row["files"]["depth"]))
    normal = np.asarray(Image.open(tmp_path / "o" / row["files"]["normal"]))
    assert 0.5 < mask.mean() < 0.9
    assert row["depth_scale"] == 1000 and (depth[mask] == round(eye_z * 1000)).all() and (depth[~mask] == 0).all()
    assert (normal[mask] == (128, 128, 255)).all()


def test_pool_inline_and_ray_write_the_same(collection, tmp_path):
    """Deterministic bytes: 2 pool workers = one process = 2 Ray actors; the same manifest."""
    src = [collection / "models" / "spot.obj", collection / "models" / "sub" / "teapot.stl"]
    kw = dict(styles="cel,sketch", views=2, size=SIZE, formats="png,svg", aov="depth")
    pool = toonshade.batch(src, tmp_path / "pool", workers=2, **kw)
    inline = toonshade.batch(src, tmp_path / "inline", workers=0, **kw)
    assert len(pool) == 8 and not any(r["error"] for r in pool)
    assert _files(tmp_path / "pool") == _files(tmp_path / "inline")
    assert _strip(pool) == _strip(inline)
    assert [json.loads(line) for line in (tmp_path / "pool" / "manifest.jsonl").read_text().splitlines()] == pool
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'toonshade[ray]')")
    ray.init(num_cpus=2, include_dashboard=False, logging_level="ERROR", log_to_driver=False)
    try:
        via_ray = toonshade.batch(src, tmp_path / "ray", ray="auto", workers=2, **kw)
    finally:
        ray.shutdown()
    assert _files(tmp_path / "ray") == _files(tmp_path / "pool")
    assert _strip(via_ray) == _strip(pool)


TETRA = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def die_on_marked_models(job):
    """A pool worker's job that kills its process on models named *crash* (the crash test's)."""
    if "crash" in Path(job.model).name:
        os._exit(3)
    from toonshade.batching import executor
    return executor._run_local(job)


def test_a_worker_that_dies_fails_its_model_alone(tmp_path):
    """A model that kills its worker process is one failed model; the others in flight with it
    and the rest of the batch are drawn (the pool restarts, the suspects run one at a time);
    workers that keep dying on every model give up on the rest at once."""
    from toonshade.batching.executor import LocalPool

    class DyingPool(LocalPool):
        target = staticmethod(die_on_marked_models)

    names = ["a.obj", "b.obj", "crash_me.obj", "c.obj", "d.obj", "e.obj"]
    for n in names:
        (tmp_path / n).write_text(TETRA)
    rows = toonshade.batch([tmp_path / n for n in names], tmp_path / "out", styles="cel", views=2,
                           size=(48, 40), executor=DyingPool(2), progress=False)
    bad = {r["model"] for r in rows if r["error"]}
    assert len(rows) == 12 and len(bad) == 1 and "crash_me" in bad.pop()
    assert all("worker process died" in r["error"] for r in rows if r["error"])
    assert all((tmp_path / "out" / r["files"]["png"]).is_file() for r in rows if not r["error"])
    for n in names:
        (tmp_path / "all" / n.replace(".obj", "_crash.obj")).parent.mkdir(exist_ok=True)
        (tmp_path / "all" / n.replace(".obj", "_crash.obj")).write_text(TETRA)
    rows = toonshade.batch(sorted((tmp_path / "all").glob("*.obj")), tmp_path / "out2", styles="cel", views=1,
                           size=(48, 40), executor=DyingPool(2), progress=False)
    errors = [r["error"] for r in rows]
    assert all(errors) and sum("in a row" in e for e in errors) == len(names) - LocalPool.GIVE_UP


def test_a_ray_actor_that_dies_fails_its_model_alone(tmp_path):
    """The same through Ray: the dead actor is replaced, its queued jobs run again one at a time."""
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'toonshade[ray]')")
    from toonshade.batching.executor import RayPool, _RayWorker

    class DyingActor(_RayWorker):
        def run(self, job):
            if "crash" in Path(job.model).name:
                os._exit(3)
            return super().run(job)

    class DyingRay(RayPool):
        actor_class = DyingActor

    names = ["a.obj", "crash_me.obj", "b.obj", "c.obj", "d.obj"]
    for n in names:
        (tmp_path / n).write_text(TETRA)
    ray.init(num_cpus=2, include_dashboard=False, logging_level="ERROR", log_to_driver=False)
    try:
        with DyingRay(2) as pool:
            rows = toonshade.batch([tmp_path / n for n in names], tmp_path / "out", styles="cel", views=2,
                                   size=(48, 40), executor=pool, progress=False)
    finally:
        ray.shutdown()
    bad = {r["model"] for r in rows if r["error"]}
    assert len(rows) == 10 and len(bad) == 1 and "crash_me" in bad.pop()
    assert all("Ray actor died" in r["error"] for r in rows if r["error"])


def test_bad_input_is_one_line_exit_2(collection, tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"model": "models/spot.obj"}\n{"model": "x.obj", "colour": "red"}\n')
    res = cli(bad, "-o", tmp_path / "o")
    assert res.exit_code == 2 and "bad.jsonl: line 2: unknown column 'colour'" in res.output
    csvf = collection / "bad.csv"
    csvf.write_text("model,views\nmodels/spot.obj,two\n")
    res = cli(csvf, "-o", tmp_path / "o")
    assert res.exit_code == 2 and "bad.csv: line 2: column 'views': 'two' is not a whole number" in res.output
    res = cli(collection / "nothing", "-o", tmp_path / "o")
    assert res.exit_code == 2 and "nothing: no such file or folder" in res.output
    res = cli(collection / "models", "-o", tmp_path / "o", "--aov", "albedo")
    assert res.exit_code == 2 and "--aov 'albedo'" in res.output
    res = cli(collection / "models", "-o", tmp_path / "o", "--styles", "nope")
    assert res.exit_code == 2 and "nope" in res.output
    res = cli("--ray", collection / "models", "-o", tmp_path / "o")
    assert res.exit_code == 2 and "--ray" in res.output and "HOST:PORT" in res.output
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("shape,dtype", [((9, 7), np.uint8), ((9, 7, 2), np.uint8), ((9, 7, 3), np.uint8),
                                         ((9, 7, 4), np.uint8), ((9, 7), np.uint16), ((1, 1, 4), np.uint8)])
def test_png_bytes_are_the_pixels(shape, dtype):
    """Our PNG writer (every row filter, zlib levels 0-9) decodes to the array it was given, and
    the same array gives the same bytes."""
    from io import BytesIO
    from toonshade.image import PNG_FILTERS, png_bytes
    a = np.random.default_rng(3).integers(0, np.iinfo(dtype).max + 1, shape, dtype=dtype)
    for name in PNG_FILTERS:
        for level in (0, 1, 9):
            data = png_bytes(a, level, name)
            back = np.asarray(Image.open(BytesIO(data)))
            assert back.dtype == dtype and np.array_equal(back.reshape(a.shape), a), (name, level)
            assert png_bytes(a.copy(), level, name) == data
    with pytest.raises(ValueError):
        png_bytes(a.astype(np.float32))


def test_fast_level_goes_through_isal():
    """Level 1, the batch's default, is ISA-L's deflate (installed with toonshade); other levels zlib's."""
    import zlib
    isal_zlib = pytest.importorskip("isal.isal_zlib", reason="isal has no wheel on this platform")
    from toonshade.image import deflate
    data = np.random.default_rng(5).integers(0, 4, 200_000, dtype=np.uint8).tobytes()
    assert deflate(data, 1) == isal_zlib.compress(data, 1) != zlib.compress(data, 1)
    assert deflate(data, 6) == zlib.compress(data, 6)
    assert zlib.decompress(deflate(data, 1)) == data


def test_llvmpipe_threads_and_the_order_jobs_go_out():
    """A worker with two cores or fewer renders in its thread (LP_NUM_THREADS=0), else gets its share;
    the dearest job goes out first (frames x the model's size), ties in order."""
    from toonshade.batching.worker import Job, longest_first, worker_threads
    assert worker_threads(2, cores=2) == "0" and worker_threads(4, cores=2) == "0" and worker_threads(1, cores=2) == "0"
    assert worker_threads(2, cores=8) == "4" and worker_threads(1, cores=3) == "3" and worker_threads(1, cores=1) == "0"
    jobs = [Job(i, f"m{i}", {}, "out", (8, 8), ("png",), (), frames=[None] * n, model_bytes=b)
            for i, (n, b) in enumerate([(8, 10_000), (8, 2_000_000), (1, 2_000_000), (8, 10_000), (16, 10_000)])]
    assert [j.index for j in longest_first(jobs)] == [1, 4, 0, 3, 2]


def test_batch_says_what_it_did_names_skipped_files_and_gives_workers_warnings_one_line(tmp_path):
    from toonshade import examples
    models = tmp_path / "models"
    models.mkdir()
    shutil.copy(examples.path("spot"), models / "spot.obj")
    (models / "short.obj").write_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2\nf 1 3 4\n")
    (models / "duck.fbx").write_text("Kaydara FBX Binary")
    (models / "texture.png").write_bytes(b"")
    args = [models, "-o", tmp_path / "out", "--styles", "cel", "--views", "1", "--size", "48x48", "--workers", "1"]
    res = cli(*args)
    assert res.exit_code == 0, res.output
    lines = res.output.splitlines()
    assert f"toonshade: warning: {models}: skipped 1 file of formats toonshade does not read (.fbx; " \
           f"the first: {models / 'duck.fbx'})" in lines                  # (not the texture: no 3D format)
    short = [line for line in lines if "short.obj" in line]
    assert short == ["toonshade: warning: short.obj: dropped 1 faces with fewer than 3 corners (it: line 6: "
                     "face with 2 corners (needs at least 3); --strict refuses the file)"]
    assert "toonshade: batch: 2 images: 2 rendered, 0 kept from an earlier run, 0 failed" in lines
    assert not any("warnings.warn" in line or ".py:" in line for line in lines)
    again = cli(*args, "--resume")
    assert "toonshade: batch: 2 images: 0 rendered, 2 kept from an earlier run, 0 failed" in again.output.splitlines()
    strict = cli(*args, "--strict")
    assert strict.exit_code == 1 and "short.obj: line 6: face with 2 corners" in strict.output


def test_batch_stems_stay_inside_outdir_names_never_collide_and_svg_alone_works(tmp_path):
    from toonshade import examples
    models = tmp_path / "models"
    models.mkdir()
    shutil.copy(examples.path("teapot"), models / "...obj")                 # its stem is '..'
    out = tmp_path / "out"
    res = cli(models / "...obj", "-o", out, "--styles", "ink", "--views", "1", "--size", "48x48", "--workers", "0",
              "--formats", "svg")                                          # (a folder would skip it: a dot name)
    assert res.exit_code == 0, res.output
    rows = [json.loads(line) for line in (out / "manifest.jsonl").read_text().splitlines()]
    assert rows[0]["stem"] == "model" and rows[0]["error"] is None
    svg = out / rows[0]["files"]["svg"]
    assert svg.is_file() and out in svg.resolve().parents and not (tmp_path / "ink").exists()
    shutil.copy(examples.path("spot"), models / "spot.obj")
    clash = tmp_path / "rows.csv"
    clash.write_text(f"model,name\n{models / 'spot.obj'},same\n{models / '...obj'},same\n")
    res = cli(clash, "-o", tmp_path / "out2", "--styles", "ink", "--views", "1", "--size", "48x48")
    assert res.exit_code == 2 and "name 'same' is already" in res.output and not (tmp_path / "out2").exists()
    own = tmp_path / "own.csv"
    own.write_text(f"model,name\n{models / 'spot.obj'},manifest.jsonl\n")
    res = cli(own, "-o", tmp_path / "out3", "--styles", "ink", "--views", "1", "--size", "48x48")
    assert res.exit_code == 2 and "the manifest's own file name" in res.output


def test_resume_draws_a_changed_model_again(tmp_path):
    """The resume key holds the model's bytes (its hash): a model edited in place, same name,
    same options, is drawn again and its row gets the new hash; an untouched one is kept."""
    import hashlib
    folder = tmp_path / "models"
    folder.mkdir()
    src = toonshade.examples.path("teapot")
    shutil.copy(src, folder / "a.obj")
    shutil.copy(src, folder / "b.obj")
    out = tmp_path / "out"
    args = [folder, "-o", out, "--styles", "cel", "--views", "1", "--size", SIZE]
    assert cli(*args).exit_code == 0
    stamp = {p.parent.parent.name: p.stat().st_mtime_ns for p in out.rglob("*.png")}
    text = (folder / "a.obj").read_text().replace("v ", "v  ", 1)       # same geometry, other bytes
    (folder / "a.obj").write_text(text)
    res = cli(*args, "--resume")
    assert res.exit_code == 0, res.output
    now = {p.parent.parent.name: p.stat().st_mtime_ns for p in out.rglob("*.png")}
    assert now["b"] == stamp["b"] and now["a"] != stamp["a"], (stamp, now)
    rows = {Path(r["model"]).name: r for r in map(json.loads, (out / "manifest.jsonl").read_text().splitlines())}
    assert rows["a.obj"]["model_sha256"] == hashlib.sha256(text.encode()).hexdigest()
