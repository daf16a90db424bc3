"""The studio's parts without a page: style parameters, the view, sizes, the render worker's watchdog."""
from __future__ import annotations

import asyncio
import math
from dataclasses import dataclass, field

import pytest

from toonshade.studio.params import (angles_to_direction, direction_to_angles, from_hex, params_of, to_hex,
                                     with_params)
from toonshade.studio.upload_limit import human_size, parse_size
from toonshade.studio.view import View


@dataclass
class Rich:
    strength: float = 0.5
    count: int = 3
    outline: bool = True
    ink_color: tuple = (0.1, 0.2, 0.3)
    light_dir: tuple = (0.0, 1.0, 0.0)
    bands: tuple = (-0.6, 0.1, 0.97)
    mode: str = field(default="a", metadata={"choices": ("a", "b")})
    width: float = field(default=2.0, metadata={"min": 0.5, "max": 8.0, "doc": "line width in pixels"})


def test_every_field_kind_gets_a_control_and_values_are_checked():
    kinds = {p.name: p.kind for p in params_of(Rich())}
    assert kinds == {"strength": "float", "count": "int", "outline": "bool", "ink_color": "color",
                     "light_dir": "direction", "bands": "vector", "mode": "choice", "width": "float"}
    width = next(p for p in params_of(Rich()) if p.name == "width")
    assert (width.min, width.max, width.help) == (0.5, 8.0, "line width in pixels")
    r = with_params(Rich(), {"width": 100, "mode": "zzz", "ink_color": [2, -1, 0.5], "light_dir": [0, 0, 2],
                             "strength": float("nan"), "unknown": 1, "bands": [0, "x", 1]})
    assert r.width == 8.0 and r.mode == "a" and r.ink_color == (1.0, 0.0, 0.5) and r.light_dir == (0, 0, 1.0)
    assert r.strength == 0.5 and r.bands == (-0.6, 0.1, 0.97)


def test_the_engine_styles_are_described_by_their_dataclass():
    from toonshade.styles import resolve_style
    names = {p.name for p in params_of(resolve_style("thesis"))}
    assert {"background", "light", "threshold"} <= names


def test_colour_and_direction_conversions_round_trip():
    assert to_hex((0.0, 0.6, 0.5)) == "#009980"
    assert from_hex("#009980") == pytest.approx((0.0, 0.6, 0.5), abs=1 / 255)
    assert from_hex("nonsense") is None
    n = math.sqrt(0.48 ** 2 + 0.32 ** 2 + 0.82 ** 2)
    unit = (0.48 / n, 0.32 / n, -0.82 / n)
    assert angles_to_direction(*direction_to_angles(unit)) == pytest.approx(unit, abs=1e-9)
    assert direction_to_angles((1.0, 0.0, 0.0)) == pytest.approx((90.0, 0.0))
    assert direction_to_angles((0.0, 3.0, 3.0)) == pytest.approx((0.0, 45.0)), "lengths other than 1"


def test_view_turns_at_one_radian_per_second_and_orbits_zooms_resets():
    one_radian = math.degrees(1.0)                    # the view's angles are degrees, as render() takes them
    v = View()
    v.start(now=10.0)
    assert v.current_yaw(now=12.5) == pytest.approx(2.5 * one_radian)
    v.stop(now=13.0)
    assert v.yaw == pytest.approx(3 * one_radian) and v.current_yaw(now=99) == pytest.approx(3 * one_radian)
    assert not v.drag(100, 100, buttons=1)            # first move starts the drag
    assert v.drag(150, 80, buttons=1)
    assert v.yaw == pytest.approx(3 * one_radian + 25.0) and v.pitch == pytest.approx(-10.0)   # 0.5 degrees/px
    v.drag(150, 2000, buttons=1)
    assert v.pitch == pytest.approx(89.0)             # never over the pole
    assert not v.drag(300, 300, buttons=0)
    v.wheel(-100)
    assert v.zoom > 1
    v.wheel(1e9)                                   # one event moves at most 10 notches
    assert v.zoom == pytest.approx(1.1 * 1.1 ** -10)
    for _ in range(5):
        v.wheel(1000)
    assert v.zoom == pytest.approx(0.2)
    v.reset()
    assert (v.yaw, v.pitch, v.zoom) == (0.0, 0.0, 1.0)


def test_sizes_parse_with_clear_errors():
    assert parse_size("200MB") == 200_000_000
    assert parse_size("1.5 GB") == 1_500_000_000
    assert parse_size("512KiB") == 512 * 1024
    for bad in ("", "MB", "-3MB", "12 parsecs"):
        with pytest.raises(ValueError, match="not a size"):
            parse_size(bad)
    assert human_size(200_000_000) == "200 MB"


@pytest.mark.asyncio
async def test_watchdog_stops_a_shader_that_never_finishes_and_keeps_serving():
    from toonshade.protocol import default_shaders
    from toonshade.studio.models import load_model
    from toonshade.studio.worker import FrameRequest, RenderWorker
    vs, fs = default_shaders()
    end = fs.rindex("}")
    # (Mesa caps a loop at 65535 iterations: nest three, and use the result so it is not optimised away)
    endless = fs[:end] + "    float x = 0.0;\n    for (int i = 0; i >= 0; i++) { for (int j = 0; j >= 0; j++) {" \
        " x += sin(x + float(j)); } }\n    if (x < -1e30) gl_FragColor = vec4(1.0);\n}\n"
    model = load_model(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "tri.obj")
    worker = RenderWorker(watchdog_s=2.0).start()
    try:
        req = FrameRequest(session="t", mesh_key=model.key, mesh=model.mesh, width=64, height=48, shaders=(vs, fs),
                           )
        first = await worker.render(req)
        assert first.ok and first.image, first.error
        pid = worker.pid
        req.shaders, req.fallback = (vs, endless), (vs, fs)
        req.width, req.height = 320, 240        # Mesa ends each loop after 65535 turns: enough pixels for minutes
        stopped = await worker.render(req)
        assert not stopped.ok and stopped.error["kind"] == "watchdog", stopped.error
        assert "did not finish a frame within 2 s" in stopped.error["text"]
        assert worker.pid != pid and worker.restarts == 1
        assert len(worker.hangs["t"]) == 1                     # the tab's strike
        req.shaders, req.fallback = (vs, fs), None
        again = await worker.render(req)
        assert again.ok and again.image
    finally:
        worker.close()


@pytest.mark.asyncio
async def test_latest_request_wins_per_tab():
    from toonshade.protocol import default_shaders
    from toonshade.studio.models import load_model
    from toonshade.studio.worker import FrameRequest, RenderWorker
    vs, fs = default_shaders()
    model = load_model(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "tri.obj")
    worker = RenderWorker().start()
    try:
        def req(yaw):
            return FrameRequest(session="tab", mesh_key=model.key, mesh=model.mesh, width=32, height=32,
                                shaders=(vs, fs), yaw=yaw)
        results = await asyncio.gather(*(worker.render(req(y)) for y in range(6)))
        superseded = [r.superseded for r in results]
        assert not superseded[-1] and results[-1].ok
        assert sum(superseded) >= 4, superseded       # the first may already be drawing
    finally:
        worker.close()


def test_models_that_break_a_reader_are_reported_as_model_errors(monkeypatch):
    from toonshade.mesh import ModelError
    from toonshade.studio import models

    def broken(stream, **options):
        raise IndexError("list index out of range")

    monkeypatch.setattr(models, "load", broken)
    with pytest.raises(ModelError, match=r"odd\.obj: cannot be read \(IndexError: list index out of range\)"):
        models.load_model(b"v 0 0 0\n", "../odd.obj")
    monkeypatch.undo()
    with pytest.raises(ModelError, match=r"points\.obj: no faces"):     # the reader names it
        models.load_model(b"v 0 0 0\nv 1 0 0\n", "points.obj")


@pytest.mark.asyncio
async def test_a_render_process_that_dies_mid_frame_is_replaced():
    import os
    import signal

    from toonshade.protocol import default_shaders
    from toonshade.studio.models import load_model
    from toonshade.studio.worker import FrameRequest, RenderWorker
    vs, fs = default_shaders()
    end = fs.rindex("}")
    slow = fs[:end] + "    float x = 0.0;\n    for (int i = 0; i >= 0; i++) { for (int j = 0; j >= 0; j++) {" \
        " x += sin(x + float(j)); } }\n    if (x < -1e30) gl_FragColor = vec4(1.0);\n}\n"
    model = load_model(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "tri.obj")
    worker = RenderWorker(watchdog_s=30.0).start()
    try:
        req = FrameRequest(session="t", mesh_key=model.key, mesh=model.mesh, width=320, height=240,
                           shaders=(vs, fs))
        assert (await worker.render(req)).ok
        pid = worker.pid
        req.shaders, req.fallback = (vs, slow), (vs, fs)
        task = asyncio.ensure_future(worker.render(req))
        await asyncio.sleep(1.0)
        os.kill(pid, signal.SIGKILL)
        died = await asyncio.wait_for(task, 20)
        assert died.error["kind"] == "crash" and "restarted" in died.error["text"]
        again = await worker.render(req)              # the program that was drawing is not tried again
        assert again.image is not None and again.error["kind"] == "hung" and worker.pid != pid
    finally:
        worker.close()


def test_turntables_keep_the_preview_aspect_at_most_480_px_with_even_sides():
    from toonshade.studio.exports import turntable_size
    assert turntable_size(1440, 900) == (480, 300)
    assert turntable_size(641, 479) == (480, 358)
    assert turntable_size(201, 101) == (200, 100)


def test_params_walk_nested_groups_and_check_values():
    import json

    from toonshade.studio.params import ParamError, groups_of, values_of, with_value
    from toonshade.styles import resolve_style
    cel = resolve_style("cel")
    groups = groups_of(cel)
    assert [g.name for g in groups] == ["", "lines", "tone", "hatching", "paper", "svg"]
    kinds = {p.name: p.kind for p in params_of(cel)}
    assert kinds["lines.width"] == "float" and kinds["lines.silhouettes"] == "bool"
    assert kinds["tone.mode"] == kinds["hatching.space"] == "choice"
    assert kinds["tone.thresholds"] == kinds["tone.colors"] == kinds["hatching.levels"] == "list"
    assert kinds["tone.warm"] == kinds["tone.rim_color"] == kinds["lines.color"] == kinds["color"] == "color"
    assert kinds["light"] == "direction" and kinds["tone.bands"] == kinds["seed"] == "int"
    assert kinds["tone.ramp"] == "path", "a server file is not named from the browser"
    width = next(p for p in params_of(cel) if p.name == "lines.width")
    assert (width.min, width.max, width.step) == (0.0, 12.0, 0.25) and "pixels" in width.help
    assert with_value(cel, "lines.width", 3).lines.width == 3.0
    assert with_value(cel, "hatching.levels", "0.6 0.4 0.1").hatching.levels == (0.6, 0.4, 0.1)
    for name, value, message in [("tone.thresholds", "1, 0", "tone.thresholds"),
                                 ("hatching.levels", "0.5", "hatching.levels"),
                                 ("tone.colors", "#12345", "tone.colors"),
                                 ("tone.mode", "zigzag", "tone.mode"),
                                 ("tone.ramp", "/etc/passwd", "tone.ramp"),
                                 ("tone.bands", 2.5, "tone.bands")]:
        with pytest.raises(ParamError, match=message.replace(".", r"\.")):
            with_value(cel, name, value)
    # saved values: nested, untrusted, applied leniently (bad ones skipped, pairs that only fit together kept)
    edited = with_value(with_value(cel, "tone.bands", 3), "tone.thresholds", "0.1, 0.5")
    restored = with_params(resolve_style("cel"), json.loads(json.dumps(values_of(edited))))
    assert restored.tone.bands == 3 and restored.tone.thresholds == (0.1, 0.5)
    junk = with_params(resolve_style("cel"), {"lines": {"width": "wide", "opacity": 0.5, "nope": 1},
                                              "tone": "not a table", "seed": 7})
    assert junk.lines.width == cel.lines.width and junk.lines.opacity == 0.5 and junk.seed == 7
    assert type(junk).name == "cel"


def test_server_opened_models_keep_their_side_files(tmp_path):
    """An example opened by the server reads its MTL and texture next to it; an upload of the same
    bytes (no server path) cannot, and its Model text stays editable either way."""
    from toonshade import examples
    from toonshade.studio.models import load_model, open_server_model

    path = examples.path("spot")
    opened, data = open_server_model(path)
    assert opened.mesh.materials and opened.mesh.materials[0].texture is not None
    assert opened.text is not None
    assert opened.side_files.names() == ["spot.mtl", "spot_texture.png"]
    uploaded = load_model(data, path.name)
    assert uploaded.side_files is None
    assert not any(m.texture is not None for m in uploaded.mesh.materials)


@pytest.mark.asyncio
async def test_a_turntable_is_stopped_at_its_budget_and_the_export_process_goes_on():
    """Every frame within the per-frame watchdog, the whole turn past its budget: stopped there
    (the export process restarted), and the next export draws."""
    import time
    from toonshade.protocol import default_shaders
    from toonshade.studio.models import load_model
    from toonshade.studio.worker import FrameRequest, RenderWorker
    vs, fs = default_shaders()
    model = load_model(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "tri.obj")
    worker = RenderWorker(watchdog_s=30.0).start()
    try:
        def turn(frames, budget):
            return FrameRequest(session="tab:export", mesh_key=model.key, mesh=model.mesh, width=64, height=64,
                                shaders=(vs, fs), op="turntable", timeout=30.0, budget=budget,
                                export={"suffix": ".gif", "frames": frames, "fps": 15})
        t0 = time.monotonic()
        result = await worker.render(turn(100_000, 2.0))
        assert time.monotonic() - t0 < 20
        assert not result.ok and "its budget of 2 s" in result.error["text"]
        again = await worker.render(turn(3, 60.0))
        assert again.ok and again.image[:6] == b"GIF89a"
    finally:
        worker.close()


@pytest.mark.asyncio
async def test_a_tab_whose_programs_keep_hanging_draws_its_last_good_one_for_a_while():
    """After 3 watchdog stops within 120 s (README's figures), a tab's new programs are not tried
    (its last good one is drawn, the error says when) until the window has passed; other tabs'
    new programs are tried at once."""
    import time
    from toonshade.protocol import default_shaders
    from toonshade.studio.models import load_model
    from toonshade.studio.worker import FrameRequest, RenderWorker
    HANG_STRIKES, HANG_WINDOW_S = 3, 120.0
    vs, fs = default_shaders()
    variant = fs.replace("0.0, 0.6, 0.5", "0.9, 0.6, 0.5")
    assert variant != fs
    model = load_model(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "tri.obj")
    worker = RenderWorker(watchdog_s=20.0).start()
    try:
        def new_program(tab):
            return FrameRequest(session=tab, mesh_key=model.key, mesh=model.mesh, width=32, height=32,
                                shaders=(vs, variant), fallback=(vs, fs))
        now = time.monotonic()
        worker.hangs["t"] = [now - 5.0] * HANG_STRIKES
        held = await worker.render(new_program("t"))
        assert not held.ok and held.used == "fallback" and held.image, held
        assert f"stopped the renderer {HANG_STRIKES} times" in held.error["text"]
        assert (await worker.render(new_program("u"))).used != "fallback"         # another tab
        worker.hangs["t"] = [now - HANG_WINDOW_S - 1.0] * HANG_STRIKES           # the window has passed
        tried = await worker.render(new_program("t"))
        assert tried.ok and tried.used != "fallback", tried
        worker.hangs["t"] = [now - 5.0] * (HANG_STRIKES - 1)                     # one strike short
        assert (await worker.render(new_program("t"))).ok
    finally:
        worker.close()


@pytest.mark.asyncio
async def test_an_upload_whose_client_leaves_is_one_log_line(caplog):
    """A browser that goes away mid-upload (starlette's ClientDisconnect in NiceGUI's form
    parsing): one info line, no traceback, nothing sent; other errors still propagate."""
    import logging
    from starlette.requests import ClientDisconnect
    from toonshade.studio.upload_limit import UploadLimit

    async def app(scope, receive, send):
        while (await receive())["type"] != "http.disconnect":
            pass
        raise ClientDisconnect()
    messages = iter([{"type": "http.request", "body": b"x" * 100, "more_body": True}, {"type": "http.disconnect"}])

    async def receive():
        return next(messages)
    sent = []

    async def send(message):
        sent.append(message)
    scope = {"type": "http", "method": "POST", "path": "/_nicegui/client/abc/upload/7", "headers": []}
    with caplog.at_level(logging.INFO, logger="toonshade.studio"):
        await UploadLimit(app, 10**6)(scope, receive, send)
    assert sent == []
    lines = [r for r in caplog.records if r.name == "toonshade.studio"]
    assert len(lines) == 1 and "ended when its client left (ClientDisconnect, 100 bytes" in lines[0].getMessage()
    assert lines[0].exc_info is None

    async def broken(scope, receive, send):
        await receive()
        raise RuntimeError("a bug")
    messages = iter([{"type": "http.request", "body": b"x", "more_body": False}])
    with pytest.raises(RuntimeError):
        await UploadLimit(broken, 10**6)(scope, receive, send)
