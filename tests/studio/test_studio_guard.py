"""Host and Origin checks, security headers, the token beyond loopback (issue 13, item 8): raw HTTP."""
from __future__ import annotations

import json

import pytest

from toonshade.studio.config import StudioConfig

from .helpers import session_of

pytestmark = pytest.mark.asyncio
POLL = "/_nicegui_ws/socket.io/?EIO=4&transport=polling"


async def test_foreign_host_and_origin_are_refused_and_pages_cannot_be_framed(user, studio_app):
    http = user.http_client
    r = await http.get("/", headers={"Host": "attacker.example"})           # DNS rebinding
    assert r.status_code == 400 and "Host" in r.text and len(r.text.strip().splitlines()) == 1
    r = await http.get("/", headers={"Host": "attacker.example:8765"})
    assert r.status_code == 400
    for host in ("127.0.0.1:8765", "localhost:8765", "[::1]:8765", "LOCALHOST", "studio.localhost:8765"):
        r = await http.get("/", headers={"Host": host})
        assert r.status_code == 200, host
        assert r.headers["x-frame-options"] == "DENY"
        assert "frame-ancestors 'none'" in r.headers["content-security-policy"]
        assert r.headers["referrer-policy"] == "no-referrer"
    assert "nicegui" in r.text.lower()                                        # the page itself is unchanged
    r = await http.get(POLL, headers={"Origin": "http://evil.example"})
    assert r.status_code == 403 and "access-control-allow-origin" not in r.headers
    r = await http.post(POLL, content=b"40", headers={"Origin": "http://evil.example"})
    assert r.status_code == 403
    for origin in ("null", "http://127.0.0.1:9999", "https://127.0.0.1:8765", "http://127.0.0.1.evil.example:8765"):
        r = await http.get(POLL, headers={"Origin": origin})
        assert r.status_code == 403, origin
    r = await http.get(POLL, headers={"Origin": "http://127.0.0.1:8765"})   # the page's own socket.io
    assert r.status_code == 200 and r.text.startswith("0{")
    r = await http.get(POLL)                                                  # no Origin: not a cross-site browser
    assert r.status_code == 200
    r = await http.get("/", headers={"Host": "attacker.example", "Origin": "http://attacker.example"})
    assert r.status_code == 400


async def test_a_foreign_origin_websocket_is_closed_before_it_opens():
    """The guard as an ASGI app: a WebSocket with another site's Origin is closed before accept
    (uvicorn answers it 403; the e2e test checks that on a real server)."""
    from toonshade.studio.guard import RequestGuard
    reached = []

    async def app(scope, receive, send):
        reached.append(scope["type"])

    guard = RequestGuard(app, host="127.0.0.1", port=8765)
    for origin, allowed in ((b"http://evil.example", False), (b"http://127.0.0.1:8765", True)):
        sent = []

        async def receive():
            return {"type": "websocket.connect"}

        async def send(message):
            sent.append(message)
        scope = {"type": "websocket", "path": "/_nicegui_ws/socket.io/", "query_string": b"EIO=4&transport=websocket",
                 "headers": [(b"host", b"127.0.0.1:8765"), (b"origin", origin)]}
        reached.clear()
        await guard(scope, receive, send)
        assert (reached == ["websocket"]) is allowed
        assert (sent == [{"type": "websocket.close", "code": 1008}]) is (not allowed)


async def test_beyond_loopback_every_request_needs_the_token_and_the_workspace_is_per_token(tmp_path):
    from .conftest import studio_simulation
    token = "k3y-0123456789-abcdef"
    config = StudioConfig(workspace=tmp_path / "ws", show=False, host="0.0.0.0", token=token)
    async with studio_simulation(config) as (studio, new_user):
        user = new_user()
        http = user.http_client
        r = await http.get("/", headers={"Host": "192.168.1.20:8765"})
        assert r.status_code == 403 and "token" in r.text
        for path in ("/?token=wrong", POLL, "/studio/frame/abcdefghijkl/1.jpg", "/_nicegui/client/x/upload/1"):
            r = await http.get(path)
            assert r.status_code == 403, path
        r = await http.get(f"/?token={token}&x=1")
        assert r.status_code == 302 and r.headers["location"] == "/?x=1"
        assert "HttpOnly" in r.headers["set-cookie"] and "SameSite=Strict" in r.headers["set-cookie"]
        assert token not in r.headers["set-cookie"]
        await user.open("/")                                       # the cookie from now on
        s = session_of(studio)
        saved = studio.store.save(s.workspace(), s.browser_id)
        assert studio.store.root == (tmp_path / "ws" / "tokens").resolve() / studio.store.root.name
        assert json.loads((studio.store.root / "workspace.json").read_text())["saved_at"] == saved.saved_at
        assert not (tmp_path / "ws" / "workspace.json").exists()
    other = StudioConfig(workspace=tmp_path / "ws", show=False, host="0.0.0.0", token="another-token-42")
    from toonshade.studio.config import workspace_root
    assert workspace_root(other) != workspace_root(config)
    assert workspace_root(StudioConfig(workspace=tmp_path / "ws")) == tmp_path / "ws"


async def _status(guard, query: bytes, client: str) -> int:
    sent = []

    async def receive():
        return {"type": "http.request", "body": b"", "more_body": False}

    async def send(message):
        sent.append(message)
    scope = {"type": "http", "method": "GET", "path": "/", "query_string": query, "client": (client, 40000),
             "headers": [(b"host", b"127.0.0.1:8765")]}
    await guard(scope, receive, send)
    return next(m["status"] for m in sent if m["type"] == "http.response.start")


async def test_token_guesses_are_throttled_per_address(monkeypatch):
    """MAX_GUESSES wrong tokens from one address within the window: that address is refused (429)
    without a compare, even with the right token, until the window has passed; others go on."""
    from toonshade.studio import guard as guard_module
    from toonshade.studio.guard import GUESS_WINDOW_S, MAX_GUESSES, RequestGuard

    async def app(scope, receive, send):
        await send({"type": "http.response.start", "status": 200, "headers": []})
        await send({"type": "http.response.body", "body": b""})
    now = [1000.0]
    monkeypatch.setattr(guard_module.time, "monotonic", lambda: now[0])
    token = "k3y-0123456789-abcdef"
    guard = RequestGuard(app, host="0.0.0.0", port=8765, token=token)
    for k in range(MAX_GUESSES):
        assert await _status(guard, b"token=guess%d" % k, "10.0.0.7") == 403
    assert await _status(guard, b"token=" + token.encode(), "10.0.0.7") == 429
    assert await _status(guard, b"", "10.0.0.7") == 429
    assert await _status(guard, b"token=" + token.encode(), "10.0.0.8") == 302       # another address
    now[0] += GUESS_WINDOW_S + 1
    assert await _status(guard, b"token=" + token.encode(), "10.0.0.7") == 302
    # visits without a token are no guesses
    for _ in range(3 * MAX_GUESSES):
        assert await _status(guard, b"", "10.0.0.9") == 403
    assert await _status(guard, b"token=" + token.encode(), "10.0.0.9") == 302


async def test_a_short_token_is_refused():
    from click.testing import CliRunner
    from toonshade.cli import main
    from toonshade.studio.guard import MIN_TOKEN_CHARS, RequestGuard
    with pytest.raises(ValueError, match=f"give at least {MIN_TOKEN_CHARS}"):
        RequestGuard(None, host="0.0.0.0", port=1, token="x" * (MIN_TOKEN_CHARS - 1))
    RequestGuard(None, host="0.0.0.0", port=1, token="x" * MIN_TOKEN_CHARS)
    r = CliRunner().invoke(main, ["studio", "--token", "a", "--no-browser"])
    assert r.exit_code == 2 and "a token of 1 characters is guessed" in r.output
