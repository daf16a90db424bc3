"""The studio reads a browser's model bytes in a child process with CPU and memory limits
(toonshade.studio.reader): the same model as in-process, every refusal a ModelError naming
the file, a reader past its limits or killed is a one-line refusal, the server unharmed."""
from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from toonshade.mesh.errors import ModelError
from toonshade.studio.models import load_model
from toonshade.studio.reader import ModelReader

def _readers() -> list[int]:
    """This process's reader children (from /proc)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            cmd = (stat.parent / "cmdline").read_bytes()
        except OSError:
            continue
        if int(fields[1]) == os.getpid() and b"toonshade.studio.reader" in cmd:
            out.append(int(stat.parent.name))
    return out


TRI = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


@pytest.fixture(scope="module")
def big_obj() -> bytes:
    """A 1.6M-triangle grid as OBJ text (about 40 MB): seconds of CPU and hundreds of MB to read."""
    n = 900
    y, x = np.mgrid[0:n, 0:n].reshape(2, -1)
    verts = "\n".join(f"v {a} {b} 0" for a, b in zip(x.tolist(), y.tolist()))
    i = (np.arange(n - 1)[:, None] * n + np.arange(n - 1)[None, :]).reshape(-1) + 1
    faces = np.stack([i, i + 1, i + n, i + 1, i + n + 1, i + n], axis=1).reshape(-1, 3)
    return (verts + "\n" + "\n".join(f"f {a} {b} {c}" for a, b, c in faces.tolist()) + "\n").encode()


def test_a_read_in_the_child_is_the_read_in_process():
    reader = ModelReader()
    try:
        model = reader.read(TRI, "tri.obj")
        here = load_model(TRI, "tri.obj")
        assert model.name == here.name == "tri.obj" and model.key == here.key
        np.testing.assert_array_equal(model.mesh.positions, here.mesh.positions)
        with pytest.raises(ModelError, match=r"^bad\.obj: line 2: vertex index \d+ out of range"):
            reader.read(b"v 0 0 0\nf 1 2 9\n", "../../etc/bad.obj")        # a browser's name: no path
    finally:
        reader.close()


def test_a_read_past_its_cpu_is_stopped_and_said(big_obj):
    reader = ModelReader(cpu_s=1, wall_s=60)
    try:
        with pytest.raises(ModelError, match=r"^grid\.obj: reading it took more than the studio's 1 s of CPU$"):
            reader.read(big_obj, "grid.obj")
        assert reader.read(TRI, "tri.obj").mesh.triangle_count == 1    # the next reader reads
    finally:
        reader.close()


def test_a_read_past_its_memory_is_refused_as_too_large(big_obj):
    reader = ModelReader(memory=64 * 2 ** 20)
    try:
        with pytest.raises(ModelError, match=r"^grid\.obj: .*(too large|memory)"):
            reader.read(big_obj, "grid.obj")
    finally:
        reader.close()


def test_a_reader_that_dies_is_a_refusal_not_a_crash(big_obj):
    reader = ModelReader()
    got: list = []

    def read():
        try:
            got.append(reader.read(big_obj, "grid.obj"))
        except ModelError as exc:
            got.append(exc)
    thread = threading.Thread(target=read)
    thread.start()
    deadline = time.monotonic() + 30
    child = None
    while child is None and time.monotonic() < deadline:
        time.sleep(0.05)
        child = next(iter(_readers()), None)
    assert child is not None
    time.sleep(0.5)
    os.kill(child, signal.SIGKILL)
    thread.join(30)
    reader.close()
    assert len(got) == 1 and isinstance(got[0], ModelError), got
    assert "grid.obj" in str(got[0]) and "\n" not in str(got[0])


@pytest.mark.asyncio
async def test_the_studio_reads_uploads_in_the_child_not_on_its_threads(user, studio_app, monkeypatch):
    from nicegui import ui
    from nicegui.elements.upload_files import SmallFileUpload

    from toonshade.studio import models

    from .helpers import session_of, until
    studio, _ = studio_app
    await user.open("/")
    s = session_of(studio)

    def not_here(*args, **kwargs):
        raise AssertionError("the server parsed a browser's model itself")
    monkeypatch.setattr(models, "_load", not_here)                 # the server's own copy of the readers
    upload = user.find(ui.upload).elements.pop()
    await upload.handle_uploads([SmallFileUpload(name="tri.obj", content_type="text/plain", _data=TRI)])
    await until(lambda: s.model.name == "tri.obj", what="the upload, read in the child")
    assert s.model.mesh.triangle_count == 1 and s.model.text == TRI.decode()


#: the corpus's amplification and nesting cases, and each format's file as it is
BOMBS = {"unmodified", "amplified", "billion-laughs", "deep-100000", "deep-xml", "inflated-64MB", "many-nodes",
         "node-cycle", "node-fan-1M", "placement-bomb", "huge-counts", "20MB-number", "accessor-count-1000000000000",
         "face-count-4294967295", "vertex-count-4294967295", "huge-list", "nan-coordinate", "index-out-of-range"}


def test_the_hostile_corpus_special_cases_as_studio_uploads():
    """The corpus's special cases (bombs, cycles, huge numbers, deep nesting...) and each
    format's unmodified file, uploaded: a model or a one-line ModelError naming the upload,
    each within the reader's limits; the server's own memory stays put."""
    import resource

    import hostile_corpus
    from concurrent.futures import ThreadPoolExecutor
    cases = [c for c in hostile_corpus.corpus(per_base=0) if c[1] in BOMBS]
    reader = ModelReader()
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

    def upload(case):
        base, label, files = case
        name, data = next(iter(files.items()))
        try:
            reader.read(data, name)
            return "read"
        except ModelError as exc:
            text = str(exc)
            assert text.startswith(name.rsplit("/", 1)[-1]) and "\n" not in text, (base, label, text)
            return "refused"
    try:
        with ThreadPoolExecutor(2) as pool:                          # two readers at a time
            results = list(pool.map(upload, cases))
    finally:
        reader.close()
    outcomes = {k: results.count(k) for k in ("read", "refused")}
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    print(len(cases), "cases", outcomes, f"server peak RSS grew {grown_mb:.0f} MB")
    assert outcomes["read"] >= 13 and outcomes["refused"] >= 15
    assert grown_mb < 100
