"""Workspace saving: atomic writes, per-browser saves, concurrent tabs, untrusted input."""
from __future__ import annotations

import json
import threading

import pytest

from toonshade.studio.workspace import Workspace, WorkspaceError, WorkspaceStore, atomic_write, safe_model_name


def ws(tag: str, size: int = 0) -> Workspace:
    return Workspace(vertex=f"// vertex {tag}\n" + "x" * size, fragment=f"// fragment {tag}\n" + "y" * size,
                     model_name="m.obj", model_text=f"# {tag}\nv 0 0 0\n", params={"scene": {"background": [1, 1, 1]}})


def test_save_and_load_round_trip_per_browser(tmp_path):
    store = WorkspaceStore(tmp_path)
    store.save(ws("a"), "browser-a")
    store.save(ws("b"), "browser-b")
    assert store.load("browser-a").vertex.startswith("// vertex a")
    assert store.load("browser-b").vertex.startswith("// vertex b")
    assert store.load("never-saved").vertex.startswith("// vertex b"), "a new browser starts from the latest save"
    assert (tmp_path / "fragment.glsl").read_text().startswith("// fragment b")
    assert store.load(None).saved_at > 0


def test_concurrent_saves_never_leave_a_mixture(tmp_path):
    store = WorkspaceStore(tmp_path)
    errors = []

    def saver(tag: str) -> None:
        try:
            for _ in range(15):
                store.save(ws(tag, 200_000), "same-browser")
        except Exception as exc:       # noqa: BLE001 - collected for the assertion
            errors.append(exc)

    threads = [threading.Thread(target=saver, args=(t,)) for t in "ab"]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    final = store.load("same-browser")
    tag = final.vertex.split()[2]
    assert final.fragment.split()[2] == tag and final.model_text.startswith(f"# {tag}")
    shared = json.loads((tmp_path / "workspace.json").read_text())
    assert (tmp_path / "vertex.glsl").read_text() == shared["vertex"]
    assert not list(tmp_path.glob("**/*.tmp")), "temporary files left behind"


def test_atomic_write_keeps_the_old_file_when_writing_fails(tmp_path):
    target = tmp_path / "f.txt"
    atomic_write(target, b"old")

    with pytest.raises(TypeError):
        atomic_write(target, None)           # write() raises before the rename
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]


@pytest.mark.parametrize("data, message", [
    ([], "expected a JSON object"),
    ({"vertex": 1, "fragment": ""}, "'vertex' must be the shader's text"),
    ({"vertex": "", "fragment": ""}, "needs 'model_text' or 'model_hash'"),
    ({"vertex": "", "fragment": "", "model_hash": "../../etc/passwd"}, "sha256 hex digest"),
    ({"vertex": "", "fragment": "", "model_text": "v", "params": []}, "'params' must be an object"),
])
def test_untrusted_workspace_data_is_rejected_with_the_reason(data, message):
    with pytest.raises(WorkspaceError, match="browser storage: .*" + message.replace("(", r"\(")):
        Workspace.from_json(data, "browser storage")


def test_client_file_names_never_become_paths(tmp_path):
    assert safe_model_name("../../etc/passwd") == "passwd"
    assert safe_model_name("C:\\Users\\x\\model.obj") == "model.obj"
    assert safe_model_name("..") == "model"
    store = WorkspaceStore(tmp_path)
    digest = store.store_model(b"solid x\nendsolid x\n", "../../evil.stl")
    path = store.model_path(digest, "../../evil.stl")
    assert path.parent == tmp_path / "models" and path.name == digest + ".stl"
    with pytest.raises(WorkspaceError, match="invalid model hash"):
        store.model_path("../secret", "x.obj")
    with pytest.raises(WorkspaceError, match="invalid session id"):
        store.save(ws("a"), "../escape")


def test_a_stored_model_changed_on_disk_is_reported(tmp_path):
    store = WorkspaceStore(tmp_path)
    digest = store.store_model(b"ply data", "m.ply")
    store.model_path(digest, "m.ply").write_bytes(b"tampered")
    with pytest.raises(WorkspaceError, match="does not match its hash"):
        store.read_model(digest, "m.ply")


def test_storage_secret_survives_restarts_and_is_private(tmp_path):
    first = WorkspaceStore(tmp_path).secret()
    assert len(first) >= 32
    assert WorkspaceStore(tmp_path).secret() == first
    assert (tmp_path / ".storage_secret").stat().st_mode & 0o077 == 0


class _Killed(BaseException):
    """The process dying at that instant (nothing after it runs; no except clause catches it)."""


def test_a_save_killed_at_any_step_leaves_shaders_and_workspace_json_agreeing(tmp_path, monkeypatch):
    """Kill a save before each of its file-system steps in turn (every write, fsync, link and rename):
    the directory then holds the previous save or the new one, all three files of it; the next start
    sweeps the temporary files and folders the killed save left."""
    import os

    root = tmp_path / "ws"
    WorkspaceStore(root).save(ws("old"), "b")
    steps = ("replace", "rename", "symlink", "fsync", "mkdir", "unlink")
    k = 0
    while True:
        k += 1
        calls = {"n": 0}
        real = {name: getattr(os, name) for name in steps}

        def counted(name):
            def call(*args, **kwargs):
                calls["n"] += 1
                if calls["n"] == k:
                    raise _Killed(name)
                return real[name](*args, **kwargs)
            return call
        store = WorkspaceStore(root)
        for name in steps:
            monkeypatch.setattr(os, name, counted(name))
        try:
            store.save(ws(f"new{k}"), "b")
            finished = True
        except _Killed:
            finished = False
        finally:
            for name in steps:
                monkeypatch.setattr(os, name, real[name])
        latest = json.loads((root / "workspace.json").read_text())
        vertex, fragment = (root / "vertex.glsl").read_text(), (root / "fragment.glsl").read_text()
        assert (vertex, fragment) == (latest["vertex"], latest["fragment"]), f"killed at step {k}"
        assert latest["vertex"].startswith(("// vertex old", f"// vertex new{k}")), k
        WorkspaceStore(root)                                      # the next start
        left = [p for p in root.rglob("*") if p.name.endswith(".tmp")]
        assert not left, (k, left)
        assert len(list((root / "saves").iterdir())) == 1 if (root / "saves").exists() else True, k
        assert WorkspaceStore(root).load("b").vertex == (f"// vertex new{k}\n" if finished else
                                                          WorkspaceStore(root).load("b").vertex)
        if finished:
            break
    assert k > 8, "every step of a save was interrupted once"


def test_uploads_no_save_names_are_removed_once_old(tmp_path):
    """A stored upload that no save names goes when the directory is next opened after
    UNSAVED_MODEL_S; one a save names stays, and so does a recent one (a tab may show it)."""
    import os
    import time
    from dataclasses import replace
    from toonshade.studio.workspace import UNSAVED_MODEL_S
    store = WorkspaceStore(tmp_path)
    saved = store.store_model(b"solid saved\nendsolid\n", "saved.stl")
    old = store.store_model(b"solid old\nendsolid\n", "old.stl")
    fresh = store.store_model(b"solid fresh\nendsolid\n", "fresh.stl")
    store.save(replace(ws("a"), model_name="saved.stl", model_text=None, model_hash=saved), "browser-a")
    past = time.time() - UNSAVED_MODEL_S - 60
    for digest, name in ((saved, "saved.stl"), (old, "old.stl")):
        os.utime(store.model_path(digest, name), (past, past))
    WorkspaceStore(tmp_path)
    assert store.model_path(saved, "saved.stl").exists() and store.model_path(fresh, "fresh.stl").exists()
    assert not store.model_path(old, "old.stl").exists()
    assert store.read_model(saved, "saved.stl") == b"solid saved\nendsolid\n"
