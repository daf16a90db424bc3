"""Server-side guards and options: upload limit, frame route, --watch, --host warning."""
from __future__ import annotations


import pytest
from click.testing import CliRunner

from toonshade.studio.config import StudioConfig, exposure_warning, is_loopback

from .test_studio_page import session_of, until


@pytest.mark.asyncio
async def test_uploads_over_the_limit_are_refused_by_the_server(tmp_path):
    from .conftest import studio_simulation
    config = StudioConfig(workspace=tmp_path / "ws", show=False, max_upload=1000)
    async with studio_simulation(config) as (studio, new_user):
        user = new_user()
        await user.open("/")
        from nicegui import ui
        upload = user.find(ui.upload).elements.pop()
        assert upload.props["max-file-size"] == 1000
        url = upload.props["url"]
        big = b"v 0 0 0\n" * 500
        r = await user.http_client.post(url, files={"file": ("big.obj", big, "text/plain")})
        assert r.status_code == 413 and "1 kB" in r.json()["detail"]
        r = await user.http_client.post(url, files={"file": ("t.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")})
        assert r.status_code == 200
        s = session_of(studio)
        await until(lambda: s.model.name == "t.obj", what="the small upload")


@pytest.mark.asyncio
async def test_frame_route_serves_only_a_tab_s_own_token(tmp_path):
    from .conftest import studio_simulation
    config = StudioConfig(workspace=tmp_path / "ws", show=False, transport="route")
    async with studio_simulation(config) as (studio, new_user):
        user = new_user()
        await user.open("/")
        s = session_of(studio)
        await until(lambda: s.last_image is not None, what="the first frame")
        src = user.find(marker="preview").elements.pop().source
        assert src.startswith(f"/studio/frame/{s.token}/")
        r = await user.http_client.get(src)
        assert r.status_code == 200 and r.headers["content-type"] == "image/jpeg" and r.content == s.last_image
        r = await user.http_client.get("/studio/frame/guessed-token-123/1.jpg")
        assert r.status_code == 404


@pytest.mark.asyncio
async def test_watch_reloads_shader_files_and_keeps_the_last_good_program_on_error(tmp_path):
    from toonshade.protocol import default_shaders

    from .conftest import studio_simulation
    vs, fs = default_shaders()
    vert, frag = tmp_path / "v.glsl", tmp_path / "f.glsl"
    vert.write_text(vs)
    frag.write_text(fs)
    config = StudioConfig(workspace=tmp_path / "ws", show=False, watch=(vert, frag))
    async with studio_simulation(config) as (studio, new_user):
        user = new_user()
        await user.open("/")
        s = session_of(studio)
        await until(lambda: s.good is not None, what="the first good program")
        frag.write_text(fs.replace("vNormal)", "vNormall)", 1))
        await until(lambda: s.shader_error is not None, timeout=10, what="the watched file's error")
        assert "vNormall" in user.find(marker="fragment-editor").elements.pop().value
        assert s.good == (vs, fs)
        changed = fs.replace("0.0, 0.6, 0.5", "0.8, 0.2, 0.2")
        frag.write_text(changed)
        await until(lambda: s.shader_error is None and s.good == (vs, changed), timeout=10, what="the fix")


def test_host_warning_and_loopback_detection():
    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("localhost")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.5")
    assert exposure_warning("127.0.0.1", 8765) is None
    text = exposure_warning("0.0.0.0", 8765)
    assert "anyone who can reach" in text and "run shaders" in text


def test_cli_says_in_one_line_when_the_port_is_taken(tmp_path):
    import socket

    from toonshade.cli import main
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        r = CliRunner().invoke(main, ["studio", "--no-browser", "--port", str(port), "--workspace", str(tmp_path)])
    assert r.exit_code == 2
    assert f"cannot listen on 127.0.0.1:{port}" in r.output and "choose another --port" in r.output


def test_cli_rejects_a_bad_upload_size_and_a_missing_model():
    from toonshade.cli import main
    r = CliRunner().invoke(main, ["studio", "--max-upload", "lots", "--no-browser"])
    assert r.exit_code == 2 and "not a size: 'lots'" in r.output
    r = CliRunner().invoke(main, ["studio", "/nonexistent/model.obj", "--no-browser"])
    assert r.exit_code == 2 and "does not exist" in r.output


def test_cli_passes_the_host_explicitly_and_warns_beyond_loopback(monkeypatch, tmp_path):
    import toonshade.studio.app as app_module
    from nicegui import ui

    calls = {}
    configs = []
    monkeypatch.setattr(app_module, "install", lambda config: configs.append(config) or type("S", (), {"store": type("T", (), {
        "secret": staticmethod(lambda: "s" * 40), "root": tmp_path})})())
    monkeypatch.setattr(ui, "run", lambda **kw: calls.update(kw))
    monkeypatch.setattr(app_module, "_check_port", lambda host, port: None)
    from toonshade.cli import main
    r = CliRunner().invoke(main, ["studio", "--no-browser", "--workspace", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert calls["host"] == "127.0.0.1" and calls["port"] == 8765 and calls["show"] is False
    assert "warning" not in r.output
    r = CliRunner().invoke(main, ["studio", "--no-browser", "--host", "0.0.0.0", "--workspace", str(tmp_path)])
    assert calls["host"] == "0.0.0.0"
    assert "anyone who can reach this address can run shaders" in r.output
    token = configs[-1].token                     # beyond loopback: a token, generated, printed in the URL
    assert token and len(token) >= 24 and f"/?token={token} " in r.output
    assert configs[0].token is None
    r = CliRunner().invoke(main, ["studio", "--no-browser", "--host", "0.0.0.0", "--token", "my-own-token-123",
                                  "--workspace", str(tmp_path)])
    assert r.exit_code == 0 and configs[-1].token == "my-own-token-123" and "/?token=my-own-token-123 " in r.output
