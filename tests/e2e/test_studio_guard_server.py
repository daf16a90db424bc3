"""The real server's guard (issue 13, item 8): raw sockets, no browser needed."""
from __future__ import annotations

import base64
import os
import re
import socket
import time

import pytest

from .conftest import StudioServer


def raw(port: int, request: str, timeout: float = 10.0) -> str:
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        s.sendall(request.encode("latin-1"))
        data = b""
        while b"\r\n\r\n" not in data:
            chunk = s.recv(65536)
            if not chunk:
                break
            data += chunk
    return data.decode("latin-1")


def upgrade(port: int, origin: str, host: str | None = None) -> str:
    key = base64.b64encode(os.urandom(16)).decode()
    return raw(port, f"GET /_nicegui_ws/socket.io/?EIO=4&transport=websocket HTTP/1.1\r\n"
                     f"Host: {host or f'127.0.0.1:{port}'}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                     f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\nOrigin: {origin}\r\n\r\n")


def wait_answering(server: StudioServer, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if server.proc.poll() is not None:
            raise RuntimeError(server.output())
        try:
            raw(server.port, f"GET /favicon.ico HTTP/1.1\r\nHost: 127.0.0.1:{server.port}\r\nConnection: close\r\n\r\n", 2)
            return
        except OSError:
            time.sleep(0.3)
    raise RuntimeError(f"no answer within {timeout} s:\n{server.output()}")


@pytest.fixture
def server(tmp_path):
    s = StudioServer(tmp_path / "ws")
    try:
        s.wait_ready()
        yield s
    finally:
        s.stop()


def test_a_websocket_from_another_origin_is_refused_by_the_real_server(server):
    assert upgrade(server.port, "http://evil.example").startswith("HTTP/1.1 403")
    assert upgrade(server.port, f"http://localhost:{server.port}", host="attacker.example").startswith("HTTP/1.1 403")
    assert upgrade(server.port, f"http://127.0.0.1:{server.port}").startswith("HTTP/1.1 101")
    head = raw(server.port, "GET / HTTP/1.1\r\nHost: attacker.example\r\nConnection: close\r\n\r\n")
    assert head.startswith("HTTP/1.1 400")
    head = raw(server.port, f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{server.port}\r\nConnection: close\r\n\r\n")
    assert head.startswith("HTTP/1.1 200") and "x-frame-options: deny" in head.lower()


def test_beyond_loopback_the_server_prints_a_token_url_and_refuses_requests_without_it(tmp_path):
    s = StudioServer(tmp_path / "ws", "--host", "0.0.0.0")
    try:
        wait_answering(s)
        printed = re.search(r"http://\S+:%d/\?token=([A-Za-z0-9_-]{24,})" % s.port, s.output())
        assert printed, s.output()
        token = printed.group(1)
        assert raw(s.port, f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{s.port}\r\nConnection: close\r\n\r\n").startswith("HTTP/1.1 403")
        assert upgrade(s.port, f"http://127.0.0.1:{s.port}").startswith("HTTP/1.1 403")
        head = raw(s.port, f"GET /?token={token} HTTP/1.1\r\nHost: 127.0.0.1:{s.port}\r\nConnection: close\r\n\r\n")
        assert head.startswith("HTTP/1.1 302")
        cookie = re.search(r"set-cookie: ([^;\r\n]+)", head, re.I).group(1)
        head = raw(s.port, f"GET / HTTP/1.1\r\nHost: 192.168.7.7:{s.port}\r\nCookie: {cookie}\r\nConnection: close\r\n\r\n")
        assert head.startswith("HTTP/1.1 200")
    finally:
        s.stop()
