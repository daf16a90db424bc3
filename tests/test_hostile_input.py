"""Hostile input (issue 13): limits on expansion, every load failure a
ModelError, one-line CLI errors (internal: exit 70; full disk, permissions:
exit 2), interrupted writes swept, Renderers freed when garbage-collected."""
from __future__ import annotations

import errno
import gc
import json
import os
import signal
import struct
import subprocess
import sys
import textwrap
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import toonshade
from toonshade.cli import main
from toonshade.mesh.limits import MAX_DEPTH, MAX_NUMBER_CHARS, MAX_TRIANGLES

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
import hostile_corpus  # noqa: E402

BIG = "1" * 20_000_000


@pytest.fixture(scope="module")
def bases() -> dict[str, dict[str, bytes]]:
    return hostile_corpus.base_files()


def _cli(args):
    result = CliRunner().invoke(main, args)
    return result.exit_code, result.stdout, result.stderr


# -- limits on expansion -------------------------------------------------------------

def _amplified_object(children: int) -> bytes:
    """Object JSON whose children share one 850-triangle geometry (the issue's 0.2 MB / 5.1 M case)."""
    rng = np.random.default_rng(0)
    geometry = {"uuid": "g", "type": "BufferGeometry", "data": {"attributes": {"position": {
        "itemSize": 3, "type": "Float32Array", "array": rng.uniform(-1, 1, 9).round(2).tolist()}},
        "index": {"type": "Uint16Array", "array": [0, 1, 2] * 850}}}
    return json.dumps({"metadata": {"type": "Object"}, "geometries": [geometry], "materials": [],
                       "object": {"type": "Scene", "children": [{"type": "Mesh", "geometry": "g"}] * children}},
                      separators=(",", ":")).encode()


def test_object_json_amplification_is_refused_from_counts_before_flattening():
    data = _amplified_object(6000)                    # 0.2 MB describing 5.1 M triangles
    assert len(data) < 250_000
    tracemalloc.start()
    try:
        with pytest.raises(toonshade.ModelError, match=r"^<bytes>: object.children\[2352\]: flattening 2,353 "
                                                       r"mesh instances would have 2,000,050 triangles, more than "
                                                       r"the limit of 2,000,000"):
            toonshade.load(data, max_triangles=2_000_000)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 100 * 2 ** 20, f"peaked at {peak / 2 ** 20:.0f} MB before refusing"
    assert toonshade.load(_amplified_object(3), max_triangles=2550).triangle_count == 2550


def test_default_limit_is_one_constant_well_above_the_benchmark():
    assert MAX_TRIANGLES >= 10 * 1_000_000
    import inspect
    assert inspect.signature(toonshade.load).parameters["max_triangles"].default == MAX_TRIANGLES
    with pytest.raises(ValueError, match="max_triangles must be a positive integer"):
        toonshade.load(_amplified_object(1), max_triangles=0)


def test_obj_ply_off_stl_gltf_counts_are_checked(bases):
    obj = bases["obj"]["m.obj"] + b"f 1 2 3 4 5 6 7 8 9 10\n" * 20
    with pytest.raises(toonshade.ModelError, match=r"^<bytes>: 29 faces would have 173 triangles, more than the limit of 100"):
        toonshade.load(obj, "obj", max_triangles=100)
    ply = bases["ply-binary_little_endian"]["little_endian.ply"]
    with pytest.raises(toonshade.ModelError, match=r"header line 14 \(element face\): 11 faces would have 11 triangles"):
        toonshade.load(ply, "ply", max_triangles=10)
    with pytest.raises(toonshade.ModelError, match=r"element face: 11 faces would have 20 triangles"):
        toonshade.load(ply, "ply", max_triangles=19)
    with pytest.raises(toonshade.ModelError, match=r"counts line: 9 faces would have 9 triangles"):
        toonshade.load(bases["off"]["m.off"], "off", max_triangles=8)
    stl = bases["stl-binary"]["b.stl"]
    with pytest.raises(toonshade.ModelError, match=r"header: the binary STL would have 18 triangles"):
        toonshade.load(stl, "stl", max_triangles=17)
    doc = json.loads(bases["gltf"]["m.gltf"])
    doc["nodes"] = [{"mesh": 0, "children": list(range(k + 1, 12))} for k in range(12)]   # a DAG: 2**11 paths
    doc["scenes"] = [{"nodes": [0]}]
    with pytest.raises(toonshade.ModelError, match=r"glTF JSON nodes\[\d+\]: the glTF scene would have"):
        toonshade.load(json.dumps(doc).encode(), "gltf", max_triangles=10_000)
    doc["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]
    with pytest.raises(toonshade.ModelError, match=r"glTF JSON nodes\[0\]: node is its own ancestor"):
        toonshade.load(json.dumps(doc).encode(), "gltf")


@pytest.mark.parametrize("fmt, make", [
    ("obj", lambda b: b["obj"]["m.obj"].replace(b"v ", b"v " + BIG.encode() + b" ", 1)),
    ("obj", lambda b: b["obj"]["m.obj"] + b"f 1 2 " + BIG.encode() + b"\n"),
    ("ply", lambda b: b["ply-ascii"]["a.ply"].replace(b"end_header\n", b"end_header\n" + BIG.encode() + b" ")),
    ("off", lambda b: b["off"]["m.off"].replace(b"\n-1 ", b"\n" + BIG.encode() + b" ", 1)),
    ("threejs", lambda b: b["threejs3"]["m.json"].replace(b'"vertices": [', b'"vertices": [' + BIG.encode() + b", ")),
    ("gltf", lambda b: b["gltf"]["m.gltf"].replace(b'"count":', b'"count":' + BIG.encode() + b", \"x\":", 1)),
])
def test_a_20mb_number_is_refused_without_gigabytes(bases, fmt, make):
    data = make(bases)
    tracemalloc.start()
    try:
        with pytest.raises(toonshade.ModelError, match=rf"a number of 20,000,\d{{3}} characters \(at most "
                                                       rf"{MAX_NUMBER_CHARS} are read\)") as info:
            toonshade.load(data, fmt)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert "line " in str(info.value) and "\n" not in str(info.value)
    assert peak < 400 * 2 ** 20, f"peaked at {peak / 2 ** 20:.0f} MB"


@pytest.mark.parametrize("depth", [MAX_DEPTH + 1, 1100, 100_000])
def test_deep_json_nesting_is_a_model_error_naming_the_place(bases, depth):
    doc = bases["threejs3"]["m.json"].replace(b'"colors": [16711680]', b'"colors": ' + b"[" * depth + b"1" + b"]" * depth)
    with pytest.raises(toonshade.ModelError, match=rf"^<bytes>: line 1, column \d+: JSON nested deeper than {MAX_DEPTH} levels"):
        toonshade.load(doc, "threejs")
    gltf = bases["gltf"]["m.gltf"].replace(b'"asset":', b'"x": ' + b"[" * depth + b"]" * depth + b', "asset":')
    with pytest.raises(toonshade.ModelError, match=r"glTF JSON line 1, column \d+: JSON nested deeper"):
        toonshade.load(gltf, "gltf")
    # brackets inside strings are no nesting
    quoted = bases["threejs3"]["m.json"].replace(b'"DbgName": "a"', b'"DbgName": "' + b"[\\\"" * 2000 + b'"')
    assert toonshade.load(quoted, "threejs").materials[0].name == '["' * 2000


# -- every load failure is a ModelError ----------------------------------------------------

def test_obj_20_digit_index_and_ply_uint_list_count(bases):
    with pytest.raises(toonshade.ModelError, match=r"line \d+: index '99999999999999999999' is too large"):
        toonshade.load(bases["obj"]["m.obj"] + b"f 1 2 99999999999999999999\n", "obj")
    ply = bases["ply-binary_big_endian"]["big_endian.ply"].replace(b"list uchar int", b"list uint int")
    with pytest.raises(toonshade.ModelError, match=r"element face record 0: list of 67,108,864 items runs past the end"):
        toonshade.load(ply, "ply")
    ascii_ply = bases["ply-ascii"]["a.ply"].replace(b"\n4 ", b"\n1e400 ", 1)
    with pytest.raises(toonshade.ModelError, match=r"element face record 0: bad or missing list length"):
        toonshade.load(ascii_ply, "ply")


def test_corrupt_embedded_glb_texture_is_a_model_error(bases):
    glb = bases["glb"]["m.glb"]
    at = glb.find(b"IDAT")              # a valid header, a broken stream: Pillow fails only when decoding
    broken = glb[:at + 8] + b"\xff" * 6 + glb[at + 14:]
    with pytest.raises(toonshade.ModelError, match=r"^<bytes>: node 'n\d' \(mesh 'grid_?\d?'\) texture: cannot be read "
                                                   r"\(OSError: [a-z ]+ when reading image file\)$"):
        toonshade.load(broken, "glb")


def test_huge_finite_coordinates(tmp_path):
    """3.9e24 renders (float32 squares overflowed the bounding sphere); past what
    32-bit GL can frame, one line naming the file, exit 2."""
    def stl(path, c):
        path.write_bytes(b" " * 80 + struct.pack("<I", 1) + struct.pack("<12fH", 0, 1, 0, c, 0, 0, 0, c, 0, 0, 0, -c, 0))
        return path
    mesh = toonshade.load(stl(tmp_path / "big.stl", 3.9e24))
    assert np.isfinite(mesh.bounding_sphere()[1])
    code, out, err = _cli(["render", str(tmp_path / "big.stl"), "-o", str(tmp_path / "big.png"), "--size", "32x32",
                           "--style", "cel", "--camera", "fit"])
    assert (code, err) == (0, ""), err
    path = stl(tmp_path / "huge.stl", 3.3e38)
    code, out, err = _cli(["render", str(path), "-o", str(tmp_path / "huge.png"), "--size", "32x32"])
    assert code == 2
    assert err == f"toonshade: {path}: coordinates span 2.86e+38 units, too large to render with 32-bit GL (at most 1e+36)\n"


# -- the CLI's errors -------------------------------------------------------------------------

def test_unexpected_exception_is_one_line_and_exit_70(monkeypatch, tmp_path):
    def broken(*args, **kwargs):
        raise KeyError("surprise\nsecond line")
    monkeypatch.setattr(sys.modules["toonshade.mesh.load"], "load", broken)
    code, out, err = _cli(["info", str(tmp_path / "x.obj")])
    assert code == 70
    assert err == "toonshade: internal error: KeyError: 'surprise\\nsecond line' (run with --debug for the traceback)\n"
    code, out, err = _cli(["info", str(tmp_path / "x.obj"), "--debug"])
    assert code == 70 and "Traceback (most recent call last)" in err and err.endswith("(run with --debug for the traceback)\n")


def test_permission_error_is_one_line_naming_the_path(monkeypatch, tmp_path):
    def denied(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied", str(tmp_path / "locked.obj"))
    monkeypatch.setattr(sys.modules["toonshade.mesh.load"], "load", denied)
    code, out, err = _cli(["info", str(tmp_path / "locked.obj")])
    assert (code, err) == (2, f"toonshade: {tmp_path / 'locked.obj'}: Permission denied\n")


def _dev_full_open(original):
    def _open(self):
        original(self)
        self._file.close()
        self._file = open("/dev/full", "wb", buffering=0)     # every write: ENOSPC
        return self._file
    return _open


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_full_disk_during_gif_turntable(monkeypatch, tmp_path):
    from toonshade.export.base import StreamWriter
    monkeypatch.setattr(StreamWriter, "_open", _dev_full_open(StreamWriter._open))
    out = tmp_path / "spin.gif"
    code, _, err = _cli(["turntable", "--example", "torus_knot", "-o", str(out), "--frames", "3", "--size", "32x32", "-q"])
    assert (code, err) == (2, f"toonshade: cannot write {out}: No space left on device\n")
    assert list(tmp_path.iterdir()) == []                 # the temporary file went too


def test_full_disk_during_png_directory_turntable(monkeypatch, tmp_path):
    from toonshade.export import pngdir

    def full(self, frame):
        raise OSError(errno.ENOSPC, "No space left on device", str(self._temp / pngdir.frame_name(self.count)))
    monkeypatch.setattr(pngdir.PngDirWriter, "_encode", full)
    out = tmp_path / "frames"
    code, _, err = _cli(["turntable", "--example", "torus_knot", "-o", str(out), "--frames", "3", "--size", "32x32", "-q"])
    assert (code, err) == (2, f"toonshade: cannot write {out}: No space left on device\n")
    assert list(tmp_path.iterdir()) == []


def test_permission_error_when_moving_into_place(monkeypatch, tmp_path):
    from toonshade.export import base

    def replace(src, dst):
        raise PermissionError(errno.EACCES, "Permission denied", str(dst))
    monkeypatch.setattr(base.os, "replace", replace)
    out = tmp_path / "spin.apng"
    code, _, err = _cli(["turntable", "--example", "torus_knot", "-o", str(out), "--frames", "2", "--size", "16x16", "-q"])
    assert (code, err) == (2, f"toonshade: cannot write {out}: Permission denied\n")
    assert list(tmp_path.iterdir()) == []


# -- interrupted writes ---------------------------------------------------------------------------

SLOW_WRITER = textwrap.dedent("""
    import sys, time, numpy as np
    from toonshade.export import make_writer
    writer = make_writer(sys.argv[1], fps=10)
    frame = np.zeros((16, 16, 3), np.uint8)
    for k in range(100000):
        frame[...] = k % 256
        writer.write(frame)
        if k == 2:
            print("writing", flush=True)
        time.sleep(0.01)
""")


@pytest.mark.parametrize("target", ["spin.gif", "frames"])
def test_sigkilled_turntable_leaves_a_part_that_the_next_run_sweeps(tmp_path, target):
    out = tmp_path / target
    child = subprocess.Popen([sys.executable, "-c", SLOW_WRITER, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "writing"
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait()
    left = [p.name for p in tmp_path.iterdir()]
    assert len(left) == 1 and left[0].startswith(f".{target}.") and ".part" in left[0], left
    assert str(child.pid) in left[0]                          # the temp name carries its writer's pid
    # a live writer's part, an unrelated hidden file and a fresh legacy part (no pid) stay
    mine = tmp_path / f".other.gif.{os.getpid()}.abcdefgh.part.gif"
    mine.write_bytes(b"GIF89a")
    legacy = tmp_path / ".old.gif.abcdefgh.part.gif"
    legacy.write_bytes(b"GIF89a")
    foreign = tmp_path / ".spin.gif.notes"
    foreign.write_text("keep")
    code, _, err = _cli(["turntable", "--example", "torus_knot", "-o", str(out), "--frames", "2", "--size", "16x16", "-q"])
    assert (code, err) == (0, "")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([target, mine.name, legacy.name, foreign.name])
    # once nothing has touched it for STALE_PART_SECONDS, a legacy part goes too
    from toonshade.export.base import STALE_PART_SECONDS, sweep_stale_parts
    assert sweep_stale_parts(tmp_path) == []
    assert sorted(sweep_stale_parts(tmp_path, now=time.time() + STALE_PART_SECONDS + 1)) == sorted([legacy, mine])
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([target, foreign.name])


# -- Renderer lifetime ---------------------------------------------------------------------------------

def _rss_mb() -> float:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20


def test_renderer_is_a_context_manager():
    mesh = toonshade.examples.load("torus_knot")
    with toonshade.Renderer(16, 16) as r:
        assert r.render(mesh).shape == (16, 16, 4)
    assert "closed" in repr(r)
    with pytest.raises(toonshade.render.RenderError, match="closed"):
        r.render(mesh)
    r.close()                                              # idempotent


def test_discarded_renderers_free_their_gl_objects():
    """Without a finaliser each discarded Renderer kept ~7 MB (200 of them: 2.19 GB)."""
    mesh = toonshade.examples.load("torus_knot")
    for _ in range(10):                                    # warm up: the driver's own first allocations
        toonshade.Renderer(32, 32).render(mesh, style="cel")
    gc.collect()
    before = _rss_mb()
    for _ in range(50):
        toonshade.Renderer(32, 32).render(mesh, style="cel")
    gc.collect()
    grown = _rss_mb() - before
    assert grown < 40, f"50 discarded Renderers grew RSS by {grown:.0f} MB (200 would: {4 * grown:.0f} MB)"


# -- round 3: bounded before work, writes that never replace what is not the user's --------------

def _run(*args, timeout=60):
    """The toonshade command in a process of its own (a hang is a failure, not a stuck test run)."""
    return subprocess.run([sys.executable, "-c", "from toonshade.cli import main; main()", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout)


def test_a_fifo_as_model_or_ramp_is_refused_not_waited_on(tmp_path):
    fifo = tmp_path / "model.obj"
    os.mkfifo(fifo)
    for args in (["info", fifo], ["render", fifo, "-o", tmp_path / "x.png"],
                 ["render", "--example", "spot", "-o", tmp_path / "y.png", "--set", "tone.mode=ramp",
                  "--set", f"tone.ramp={fifo}"]):
        out = _run(*args)
        assert out.returncode == 2, out.stderr
        line = out.stderr.strip()
        assert "\n" not in line and str(fifo) in line and "not a file: not read" in line


def test_outputs_never_replace_a_fifo_a_link_a_device_or_the_model(tmp_path):
    from toonshade import examples
    model = tmp_path / "spot.obj"
    model.write_bytes(examples.path("spot").read_bytes())
    (tmp_path / "spot.mtl").write_text("newmtl a\n")
    before = model.read_bytes()
    fifo = tmp_path / "out.png"
    os.mkfifo(fifo)
    target = tmp_path / "kept.png"
    target.write_bytes(b"mine")
    link = tmp_path / "link.png"
    link.symlink_to(target)
    cases = [(["-o", fifo], "not a file: not replaced"), (["-o", link], "symbolic link: not replaced"),
             (["-o", "/dev/null"], "not a file: not replaced"),
             (["--format", "png", "-o", model], "the model being drawn"),
             (["-o", tmp_path / "ok.png", "--save-camera", model], "the model being drawn")]
    for extra, says in cases:
        out = _run("render", model, *extra)
        assert out.returncode == 2 and says in out.stderr and "\n" not in out.stderr.strip(), (extra, out.stderr)
    assert model.read_bytes() == before and target.read_bytes() == b"mine" and link.is_symlink()
    assert fifo.is_fifo() and not (tmp_path / "ok.png").exists()          # refused before any work
    with pytest.raises(toonshade.ToonshadeError, match="symbolic link: not replaced"):
        toonshade.save_png(np.zeros((2, 2, 4), np.uint8), link)


def test_texture_bombs_are_refused_from_their_header(tmp_path):
    from PIL import Image
    from toonshade.mesh.limits import MAX_TEXTURE_PIXELS
    side = int(MAX_TEXTURE_PIXELS ** 0.5) + 1
    Image.new("1", (side, side)).save(tmp_path / "big.png", optimize=True)     # a few kB, 270 MB decoded
    (tmp_path / "m.mtl").write_text("newmtl a\nmap_Kd big.png\n")
    (tmp_path / "m.obj").write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                    "usemtl a\nf 1/1 2/2 3/3\n")
    tracemalloc.start()
    with pytest.raises(toonshade.ModelError, match=rf"m.mtl: line 2: texture 'big.png' cannot be read: "
                                                   rf"{side}x{side} pixels, more than the limit"):
        toonshade.load(tmp_path / "m.obj")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 64 * 2 ** 20                                           # never decoded
    small = tmp_path / "small.png"
    Image.new("RGB", (side // 2, side // 2)).save(small)
    (tmp_path / "m.mtl").write_text("newmtl a\nmap_Kd small.png\n")
    assert toonshade.load(tmp_path / "m.obj").materials[0].texture.shape[:2] == (side // 2, side // 2)


@pytest.mark.parametrize("args,says", [
    (["turntable", "--example", "spot", "-o", "{tmp}/t.gif", "--seconds", "1e308"], "inf frames, more than the limit"),
    (["turntable", "--example", "spot", "-o", "{tmp}/t.gif", "--frames", "100000000"], "more than the limit of"),
    (["render", "--example", "spot", "-o", "{tmp}/v.png", "--view", "0,0,1e308"], "the distance must be above 0"),
    (["render", "--example", "spot", "-o", "{tmp}/v.png", "--view", "0,nan"], "every number must be finite"),
])
def test_huge_and_non_finite_numbers_are_one_line_exit_2(tmp_path, args, says):
    result = CliRunner().invoke(main, [a.format(tmp=tmp_path) for a in args])
    assert result.exit_code == 2, result.output
    assert says in result.output and len(result.output.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())                                 # nothing drawn, nothing written


def test_a_non_finite_material_colour_is_refused_with_its_line(tmp_path):
    (tmp_path / "n.mtl").write_text("newmtl a\nKd nan 0 0\n")
    (tmp_path / "n.obj").write_text("mtllib n.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n")
    with pytest.raises(toonshade.ModelError, match=r"^n.mtl: line 2: 'Kd' needs finite numbers$"):
        toonshade.load(tmp_path / "n.obj")


def test_side_files_stay_inside_their_folder(tmp_path):
    """FolderFiles (the studio's side files) serves regular files inside its folder: a symbolic
    link out of it, '..', an absolute name or a folder is nothing; a link inside it is followed."""
    from toonshade.mesh.sidefiles import FolderFiles
    secret = tmp_path / "secret.mtl"
    secret.write_text("newmtl leaked\nKd 1 0 0\n")
    folder = tmp_path / "model"
    (folder / "sub").mkdir(parents=True)
    (folder / "own.mtl").write_text("newmtl own\n")
    (folder / "out.mtl").symlink_to(secret)
    (folder / "sub" / "up.mtl").symlink_to("../../secret.mtl")
    (folder / "in.mtl").symlink_to("own.mtl")
    files = FolderFiles(folder)
    assert files("own.mtl") == b"newmtl own\n" and files("in.mtl") == b"newmtl own\n"
    assert FolderFiles(tmp_path)("secret.mtl") is not None          # (what the links point at is readable)
    for name in ("out.mtl", "sub/up.mtl", "../secret.mtl", str(secret), "sub", "sub/../../secret.mtl"):
        assert files(name) is None, name
    assert FolderFiles(folder, max_bytes=5)("own.mtl") is None
    obj = b"mtllib out.mtl\nusemtl leaked\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
    with pytest.warns(UserWarning, match="out.mtl"):
        mesh = toonshade.load(obj, format="obj", side_files=FolderFiles(folder))
    assert [m.color for m in mesh.materials] != [(1.0, 0.0, 0.0)]
    served = toonshade.load(obj.replace(b"out.mtl", b"secret.mtl"), format="obj", side_files=FolderFiles(tmp_path))
    assert [m.color for m in served.materials] == [(1.0, 0.0, 0.0)]     # what a leak would have drawn


def test_the_one_atomic_writer(tmp_path):
    """errors.write_atomic, which every file toonshade writes goes through: the old file or the
    new one, never a part; nothing left behind on any failure; links refused; the plain mode."""
    from toonshade.errors import ToonshadeError, current_umask, write_atomic
    from toonshade.studio.workspace import atomic_write

    class Refused(ToonshadeError):
        pass
    out = tmp_path / "sub" / "a.bin"
    write_atomic(out, lambda f: f.write(b"one"), Refused)
    assert out.read_bytes() == b"one" and (out.stat().st_mode & 0o777) == 0o666 & ~current_umask()

    def half(f):
        f.write(b"tw")
        raise RuntimeError("killed half-way")
    with pytest.raises(RuntimeError):
        write_atomic(out, half, Refused)
    assert out.read_bytes() == b"one" and os.listdir(out.parent) == ["a.bin"]

    def full(f):
        raise OSError(errno.ENOSPC, "No space left on device")
    with pytest.raises(Refused, match=rf"^cannot write {out}: No space left on device$"):
        write_atomic(out, full, Refused)
    assert out.read_bytes() == b"one" and os.listdir(out.parent) == ["a.bin"]
    link = tmp_path / "link.bin"
    link.symlink_to(out)
    with pytest.raises(Refused, match="is a symbolic link: not replaced"):
        write_atomic(link, lambda f: f.write(b"x"), Refused)
    secret = tmp_path / "secret"
    atomic_write(secret, b"s")                            # the studio's: private, flushed
    assert (secret.stat().st_mode & 0o777) == 0o600


def test_gltf_node_instances_are_counted_through_the_graph(bases, monkeypatch):
    """A few hundred bytes of nodes, each listing the next level ten times and none of them a
    mesh, place 10^6 nodes: refused from the graph before trimesh builds any, and at the
    stated limit exactly."""
    from toonshade.mesh import trimesh_io
    doc = json.loads(bases["gltf"]["m.gltf"])
    doc["nodes"] = [{"mesh": 0}] + [{"children": [k] * 10} for k in range(6)]
    doc["scenes"] = [{"nodes": [6]}]
    with pytest.raises(toonshade.ModelError, match=r"nodes\[5\]: the node places 111,111 nodes, more than the "
                                                   r"limit of 100,000"):
        toonshade.load(json.dumps(doc).encode(), "gltf")
    one = toonshade.load(bases["gltf"]["m.gltf"], "gltf").triangle_count
    doc["nodes"] = [{"mesh": 0, "translation": [k, 0, 0]} for k in range(50)] + [{"children": list(range(50))}]
    doc["scenes"] = [{"nodes": [50]}]
    monkeypatch.setattr(trimesh_io, "MAX_PLACEMENTS", 51)                 # the root and its 50 children
    assert toonshade.load(json.dumps(doc).encode(), "gltf").triangle_count == 50 * one
    monkeypatch.setattr(trimesh_io, "MAX_PLACEMENTS", 50)
    with pytest.raises(toonshade.ModelError, match="places 51 nodes, more than the limit of 50"):
        toonshade.load(json.dumps(doc).encode(), "gltf")
