"""One visitor cannot stop the studio for others (issue 13, items 2-4).

The watchdog's verdict is per tab and per (program, model, size); its notice
reaches the page; a model past the studio's triangle limit is refused before
it is built; a page whose browser never connects (a script posting an
upload) is closed and its model freed.
"""
from __future__ import annotations

import asyncio
import gc
import json
import weakref

import pytest

from toonshade.mesh import ModelError
from toonshade.protocol import default_shaders
from toonshade.studio.config import StudioConfig
from toonshade.studio.worker import FrameRequest, FrameResult, RenderWorker, program_key

from .helpers import draw_with_shaders, session_of, until

pytestmark = pytest.mark.asyncio

TRI = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def slow_when_wide() -> str:
    """The default fragment shader with a loop that never ends on images wider than 1.2:1
    (``aspect`` is the image size): slow for one size, fine for another."""
    _, fs = default_shaders()
    end = fs.rindex("}")
    return fs[:end] + ("    float x = 0.0;\n    if (aspect.x > 1.2 * aspect.y) {\n"
                       "      for (int i = 0; i >= 0; i++) { for (int j = 0; j >= 0; j++) { x += sin(x + float(j)); } }\n"
                       "    }\n    if (x < -1e30) gl_FragColor = vec4(1.0);\n}\n")


async def test_a_verdict_holds_for_one_tab_program_model_and_size_only():
    from toonshade.studio.models import load_model
    vs, fs = default_shaders()
    slow = (vs, slow_when_wide())
    model = load_model(TRI, "tri.obj")
    worker = RenderWorker(watchdog_s=2.0).start()
    try:
        def req(session, w, h, shaders=slow, fallback=None):
            return FrameRequest(session=session, mesh_key=model.key, mesh=model.mesh, width=w, height=h,
                                shaders=shaders, fallback=fallback)
        assert (await worker.render(req("a", 64, 64, (vs, fs)))).ok          # the process is warm
        stopped = await worker.render(req("a", 320, 240))
        assert stopped.error["kind"] == "watchdog"
        assert worker.hung == {("a", program_key(slow), model.key, 320, 240)}
        assert (await worker.render(req("a", 240, 240))).ok, "another size of the same program still draws"
        assert (await worker.render(req("b", 240, 240))).ok, "another tab still draws it"
        assert (await worker.render(req("b:export", 240, 240))).ok
        again = await worker.render(req("a", 320, 240, fallback=(vs, fs)))      # not tried again: no 2 s wait
        assert again.error["kind"] == "hung" and again.used == "fallback" and again.image is not None
        assert again.total_ms < 1500
        worker.forget("a")
        assert not worker.hung, "a closed tab's verdicts go with it"
    finally:
        worker.close()


async def alice_and_bob(studio, new_user):
    """Two visitors: alice draws with the shaders (her first frame in), bob's page is open on
    the cel preset. Their users and tabs."""
    alice, bob = new_user(), new_user()
    a = await draw_with_shaders(alice, studio)
    await until(lambda: a.last_image is not None, what="alice's first frame")
    await bob.open("/")
    return alice, bob, a, next(s for s in studio.sessions if s is not a)


async def test_one_tab_s_slow_frame_disables_nothing_for_another_and_its_notice_is_shown(tmp_path):
    from .conftest import studio_simulation
    config = StudioConfig(workspace=tmp_path / "ws", show=False, watchdog_s=2.0)
    async with studio_simulation(config) as (studio, new_user):
        alice, bob, a, b = await alice_and_bob(studio, new_user)
        await draw_with_shaders(bob, session=b)
        await until(lambda: b.last_image is not None, what="bob's first frame")
        slow = slow_when_wide()
        alice.find(marker="fragment-editor").elements.pop().set_value(slow)        # 640x480: never ends
        await until(lambda: a.hung, timeout=30, what="the watchdog")
        await until(lambda: a.notice and "stopped" in a.notice, what="alice's notice")
        await alice.should_see("was stopped")                # the status line (the toast: the next test)
        assert a.hung == {(program_key((a.vertex, slow)), a.model.key, 640, 480)}
        assert not b.hung and b.notice is None and not b.status_text()
        frames = b.stats.frames
        b.request()
        await until(lambda: b.stats.frames > frames, what="bob's next frame with the default program")
        assert b.good == studio.default_shaders
        b.resize(480, 480)                                   # bob draws the same program at another size
        bob.find(marker="fragment-editor").elements.pop().set_value(slow)
        await until(lambda: b.good is not None and b.good[1] == slow, timeout=30, what="bob drawing it")
        assert not b.hung
        a.resize(480, 480)                                   # and so does alice, at that size
        await until(lambda: a.good is not None and a.good[1] == slow, timeout=30, what="alice at 480x480")


async def test_the_watchdog_notice_from_the_render_loop_reaches_the_page(tmp_path):
    """The render loop is a background task: ui.notify there finds no slot unless the page
    enters its client (the RuntimeError of the issue)."""
    from nicegui import ui
    from nicegui.functions.notify import notify as real_notify

    from .conftest import studio_simulation
    config = StudioConfig(workspace=tmp_path / "ws", show=False)
    async with studio_simulation(config) as (studio, new_user):
        user = new_user()
        client = await user.open("/")
        s = session_of(studio)
        sent = []
        original = client.outbox.enqueue_message
        client.outbox.enqueue_message = lambda kind, data, target: (sent.append((kind, data)), original(kind, data, target))
        req = s.frame_request()
        ui.notify = real_notify                   # the real one, not the simulation's recorder
        try:
            result = FrameResult(ok=False, error={"kind": "watchdog", "text": "the shader did not finish (test)"})
            task = asyncio.get_running_loop().create_task(_later(lambda: s._take(req, result)))
            await task                                # raises if notify found no slot
        finally:
            client.outbox.enqueue_message = original
        assert any(k == "notify" and d["message"] == "the shader did not finish (test)" for k, d in sent), sent
        assert s.notice == "the shader did not finish (test)"


async def _later(fn):
    await asyncio.sleep(0)
    fn()


async def test_models_past_the_studio_s_triangle_limit_are_refused_before_they_are_built():
    from toonshade.studio.models import load_model
    geometry = {"uuid": "g", "type": "Geometry",
                "data": {"vertices": [0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0], "faces": [0, 0, 1, 2, 0, 1, 3, 2] * 50}}
    children = [{"uuid": f"c{i}", "type": "Mesh", "geometry": "g", "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}
                for i in range(200)]
    js = {"metadata": {"version": 4.3, "type": "Object"}, "geometries": [geometry], "materials": [],
          "object": {"uuid": "root", "type": "Scene", "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
                     "children": children}}
    data = json.dumps(js).encode()
    assert load_model(data, "shared.json", max_triangles=20_000).mesh.triangle_count == 20_000
    with pytest.raises(ModelError, match=r"shared\.json: .*(19,999|limit)") as info:
        load_model(data, "shared.json", max_triangles=19_999)
    assert len(str(info.value).splitlines()) == 1


async def test_an_upload_from_a_page_no_browser_connects_to_is_freed(tmp_path):
    """curl fetches the page, posts a model to its upload URL and never connects: the page is
    closed after the connect timeout, its model freed here and in the render process."""
    from nicegui import Client, ui

    from .conftest import studio_simulation
    # (the connect timeout leaves the upload's read, in a child process, time to finish first)
    config = StudioConfig(workspace=tmp_path / "ws", show=False, connect_timeout_s=8.0)
    async with studio_simulation(config) as (studio, new_user):
        user = new_user()
        await user.open("/")                                     # a real tab, for the render process to be busy
        tab = session_of(studio)
        await until(lambda: tab.last_image is not None, what="the tab's first frame")
        before = set(Client.instances)
        r = await user.http_client.get("/")                      # a script, no socket.io
        assert r.status_code == 200
        client = next(Client.instances[c] for c in set(Client.instances) - before)
        upload = next(e for e in client.elements.values() if isinstance(e, ui.upload))
        big = b"".join(f"v {i} 0 0\nv {i} 1 0\nv {i} 0 1\n".encode() for i in range(2000)) + \
            b"".join(f"f {3 * i + 1} {3 * i + 2} {3 * i + 3}\n".encode() for i in range(2000))
        r = await user.http_client.post(upload.props["url"], files={"file": ("big.obj", big, "text/plain")})
        assert r.status_code == 200
        await until(lambda: any(s.model.name == "big.obj" for s in studio.sessions), what="the upload read")
        ghost = next(s for s in studio.sessions if s.model.name == "big.obj")
        assert ghost.stats.frames == 0, "a page nobody looks at is not rendered"
        mesh = weakref.ref(ghost.model.mesh)
        await until(lambda: ghost.closed and client.is_deleted, timeout=20,  # noqa: F821  (deleted below)
                    what="the page to be closed")
        assert studio.sessions == {tab}
        del ghost, client, upload
        for _ in range(20):
            gc.collect()
            if mesh() is None:
                break
            await asyncio.sleep(0.1)
        assert mesh() is None
        key = tab.model.key                                      # a tab that leaves: its model leaves the
        assert key in studio.worker._meshes                      # render process too
        user.client.delete()
        await until(lambda: tab.closed and key not in studio.worker._meshes, what="the tab's model dropped")
        assert not studio.sessions


async def test_a_large_models_first_frame_is_not_the_shaders_fault():
    """A new model's first frame moves it to the render process and uploads it: it has the
    first-frame limit, not the watchdog's (a 2M-triangle tab was stopped and blamed on its
    shader, then never drawn); a frame of a known-good program that overruns names the model."""
    import numpy as np

    from toonshade.mesh import Mesh
    from toonshade.studio.models import load_model
    from toonshade.studio.worker import FrameRequest, RenderWorker
    vs, fs = default_shaders()
    small = load_model(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "tri.obj")
    n = 1_500_000
    rng = np.random.default_rng(0)
    big = Mesh(positions=rng.random((3 * n, 3)).astype(np.float32),
               indices=np.arange(3 * n, dtype=np.uint32).reshape(-1, 3))
    worker = RenderWorker(watchdog_s=1.0, first_frame_s=120).start()
    try:
        first = await worker.render(FrameRequest(session="tab", mesh_key=small.key, mesh=small.mesh, width=64,
                                                 height=64, shaders=(vs, fs)))
        assert first.ok
        result = await worker.render(FrameRequest(session="tab", mesh_key="big", mesh=big, width=64, height=64,
                                                  shaders=(vs, fs)))
        print("moved, uploaded and drawn in", round(result.total_ms), "ms; the frame alone", round(result.render_ms), "ms")
        assert result.ok, result.error                    # moved and uploaded within the first-frame limit
        again = await worker.render(FrameRequest(session="tab", mesh_key="big", mesh=big, width=640, height=480,
                                                 shaders=(vs, fs), yaw=30))
        if not again.ok:                                  # over the watchdog: the model is named, not the shader
            assert "a frame of this model (1,500,000 triangles at 640x480)" in again.error["text"], again.error
    finally:
        worker.close()


def never_ends() -> str:
    """The default fragment shader with a loop that never ends, at every size."""
    _, fs = default_shaders()
    end = fs.rindex("}")
    return fs[:end] + ("    float x = 0.0;\n    for (int i = 0; i >= 0; i++) { for (int j = 0; j >= 0; j++) "
                       "{ x += sin(x + float(j)); } }\n    if (x < -1e30) gl_FragColor = vec4(1.0);\n}\n")


async def test_a_hanging_shader_stalls_no_other_visitors_frames(tmp_path):
    """An untried program is drawn in the trial process (studio/pool.py): while it hangs there
    until the watchdog kills that process, another visitor's animation keeps its frames and
    the preview process is never restarted; a program that drew a frame is proven."""
    from .conftest import studio_simulation
    config = StudioConfig(workspace=tmp_path / "ws", show=False, watchdog_s=3.0)
    async with studio_simulation(config) as (studio, new_user):
        alice, bob, a, b = await alice_and_bob(studio, new_user)
        assert b.uses_style                                     # bob draws the cel preset
        b.resize(160, 120)
        b.animate()
        await until(lambda: b.stats.frames > 3, timeout=30, what="bob animating")
        start, t0 = b.stats.frames, asyncio.get_running_loop().time()
        alice.find(marker="fragment-editor").elements.pop().set_value(never_ends())
        await until(lambda: a.hung, timeout=30, what="the watchdog stopping alice's program")
        seconds = asyncio.get_running_loop().time() - t0
        assert seconds >= config.watchdog_s, "the hang was not waited out"
        assert seconds < config.watchdog_s + 20, "a tried program waited the first frame's allowance"
        got = b.stats.frames - start
        print(f"bob: {got} frames in the {seconds:.1f} s alice's shader hung ({got / seconds:.1f} frames/s); "
              f"before it {start} frames since his Animate")
        assert got >= 3 * seconds, f"bob got {got} frames in the {seconds:.1f} s alice's shader hung"
        assert studio.workers.preview.restarts == 0 and studio.workers.trial.restarts >= 1
        b.stop()
        assert program_key((a.vertex, never_ends())) not in studio.workers.proven
        _, fs = default_shaders()
        red = fs.replace("vec3(0.0, 0.6, 0.5)", "vec3(0.9, 0.1, 0.1)")
        alice.find(marker="fragment-editor").elements.pop().set_value(red)
        await until(lambda: program_key((a.vertex, red)) in studio.workers.proven, timeout=30,
                    what="alice's working program proven")
