"""The headless context: backends, threads, re-entrancy."""
import threading

import numpy as np
import pytest
import trimesh

from toonshade import GLUnavailableError, Mesh, Renderer
from toonshade.gl.context import create_context, current, describe


def test_default_context_is_headless_gl33(monkeypatch):
    monkeypatch.delenv("TOONSHADE_GL", raising=False)
    ctx = create_context()
    try:
        assert ctx.version_code >= 330
        assert "OpenGL" in describe(ctx)
    finally:
        ctx.release()


def test_forced_egl_and_device(monkeypatch):
    monkeypatch.setenv("TOONSHADE_GL", "egl:0")
    ctx = create_context()
    ctx.release()
    monkeypatch.setenv("TOONSHADE_GL", "egl:first")
    with pytest.raises(GLUnavailableError, match="device number"):
        create_context()
    monkeypatch.setenv("TOONSHADE_GL", "egl:99")
    with pytest.raises(GLUnavailableError, match="tried egl:99"):
        create_context()


def test_renderer_made_in_one_thread_used_in_another():
    """The studio's case: a Renderer created here, used only by a worker."""
    tm = trimesh.creation.icosphere(2)
    mesh = Mesh(positions=tm.vertices, indices=tm.faces, normals=tm.vertex_normals)
    r = Renderer(32, 32)
    here = r.render(mesh, style="diffuse")
    out = {}

    def work():
        try:
            out["img"] = r.render(mesh, style="diffuse")
            out["img2"] = r.render(mesh, style="thesis", camera="fit")
        except Exception as exc:          # reported below
            out["error"] = exc

    t = threading.Thread(target=work)
    t.start()
    t.join()
    assert "error" not in out, out.get("error")
    assert np.array_equal(out["img"], here)
    assert np.array_equal(r.render(mesh, style="thesis", camera="fit"), out["img2"])
    r.close()


def test_two_renderers_side_by_side():
    tm = trimesh.creation.box()
    mesh = Mesh(positions=tm.vertices, indices=tm.faces)
    a, b = Renderer(24, 24), Renderer(24, 24)
    try:
        x = a.render(mesh, style="diffuse", yaw=17)
        y = b.render(mesh, style="diffuse", yaw=17)
        z = a.render(mesh, style="diffuse", yaw=17)
        assert np.array_equal(x, y) and np.array_equal(x, z)
        with current(a.ctx):
            with current(a.ctx):                    # re-entrant
                a.render(mesh, style="diffuse")
            assert a.render(mesh, style="diffuse").shape == (24, 24, 4)
    finally:
        a.close()
        b.close()
