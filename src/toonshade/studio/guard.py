"""Who may talk to the studio: Host and Origin checks, a token beyond loopback, security headers.

An ASGI middleware in front of everything (pages, uploads, frames, socket.io's
polling and its WebSocket):

* ``Host`` must name this machine the way a browser on it does (``localhost``,
  ``*.localhost``, ``127.0.0.1``, ``[::1]``) or be the ``--host`` value:
  a page of another site that rebinds its DNS name to 127.0.0.1 sends its own
  name and is refused (400). A wildcard bind (``0.0.0.0``, ``::``) accepts any
  Host, and is covered by the token instead.
* ``Origin``, when a browser sends one, must be this server itself (the same
  host and port as ``Host``): another site's script gets 403, its WebSocket is
  closed before it opens (the server answers 403).
* With a token (``--token``, or generated whenever ``--host`` is not a loopback
  address, as Jupyter does) every request needs it: ``?token=...`` once (the
  browser then gets an HttpOnly, SameSite=Strict cookie and is redirected to the
  URL without it) or that cookie. Without it: 403.
* Every HTTP answer says ``X-Frame-Options: DENY`` and
  ``Content-Security-Policy: frame-ancestors 'none'`` (no other site can frame
  the studio), ``X-Content-Type-Options: nosniff`` and
  ``Referrer-Policy: no-referrer`` (the token never leaves in a Referer).
"""
from __future__ import annotations

import hashlib
import hmac
import ipaddress
import secrets
import time
from http.cookies import SimpleCookie
from urllib.parse import parse_qsl, urlencode, urlsplit

LOOPBACK_NAMES = frozenset({"localhost", "127.0.0.1", "::1"})
WILDCARD_HOSTS = frozenset({"0.0.0.0", "::", ""})
SECURITY_HEADERS = [
    (b"x-frame-options", b"DENY"),
    (b"content-security-policy", b"frame-ancestors 'none'"),
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"no-referrer"),
]


#: the shortest --token accepted (a short token is guessed; a generated one has 32 characters)
MIN_TOKEN_CHARS = 16
#: wrong tokens one client address may present within GUESS_WINDOW_S before it is refused
#: without a compare until the window has passed (guessing, not a mistyped URL)
MAX_GUESSES = 10
GUESS_WINDOW_S = 60.0
#: client addresses whose wrong guesses are remembered (the oldest forgotten first)
GUESSERS_KEPT = 4096


def new_token() -> str:
    return secrets.token_urlsafe(24)


def check_token(token: str) -> str:
    """A user's --token, refused (ValueError) when shorter than MIN_TOKEN_CHARS."""
    if len(token) < MIN_TOKEN_CHARS:
        raise ValueError(f"a token of {len(token)} characters is guessed: give at least {MIN_TOKEN_CHARS}, "
                         f"or leave --token out for a generated one")
    return token


def split_host(value: str) -> tuple[str, str | None]:
    """``"Example.org:8765"`` -> ``("example.org", "8765")``; ``"[::1]:80"`` -> ``("::1", "80")``."""
    value = value.strip().lower()
    if value.startswith("["):
        end = value.find("]")
        if end < 0:
            return "", None
        rest = value[end + 1:]
        return value[1:end], (rest[1:] if rest.startswith(":") else None)
    if value.count(":") == 1:
        name, port = value.split(":")
        return name, port
    return value, None


def _normal(name: str) -> str:
    name = name.strip().lower().rstrip(".")
    try:
        return str(ipaddress.ip_address(name.strip("[]")))
    except ValueError:
        return name


class HostPolicy:
    def __init__(self, bind_host: str, extra_hosts: tuple[str, ...] = ()):
        self.any_host = bind_host.strip("[]") in WILDCARD_HOSTS
        self.names = {_normal(n) for n in (*LOOPBACK_NAMES, bind_host, *extra_hosts)}

    def allows(self, host_header: str | None) -> bool:
        if host_header is None:
            return False
        name, port = split_host(host_header)
        if not name or (port is not None and not port.isdigit()):
            return False
        if self.any_host:
            return True
        name = _normal(name)
        return name in self.names or name.endswith(".localhost")


def _cookie_value(token: str) -> str:
    return hashlib.sha256(b"toonshade studio cookie\0" + token.encode("utf-8")).hexdigest()


class RequestGuard:
    """ASGI middleware: see the module docstring."""

    def __init__(self, app, *, host: str, port: int, token: str | None = None, extra_hosts: tuple[str, ...] = ()):
        self.app = app
        self.hosts = HostPolicy(host, extra_hosts)
        self.token = check_token(token) if token is not None else None
        self.cookie_name = f"toonshade-token-{port}"
        self.guesses: dict[str, list[float]] = {}        # client address -> times of its wrong tokens

    async def __call__(self, scope, receive, send):
        kind = scope["type"]
        if kind not in ("http", "websocket"):
            return await self.app(scope, receive, send)
        headers: dict[bytes, bytes] = {}
        for key, value in scope.get("headers") or []:
            headers.setdefault(key.lower(), value)
        host = headers.get(b"host", b"").decode("latin-1") or None
        if not self.hosts.allows(host):
            return await self._refuse(kind, send, receive, 400, "invalid Host header: this studio answers only to "
                                                                 "the names it listens on (DNS rebinding)")
        origin = headers.get(b"origin")
        if origin is not None and not self._same_origin(origin.decode("latin-1"), host, scope):
            return await self._refuse(kind, send, receive, 403, "cross-origin request refused")
        set_cookie = None
        if self.token is not None:
            query = dict(parse_qsl(scope.get("query_string", b"").decode("latin-1"), keep_blank_values=True))
            client = str((scope.get("client") or ("?",))[0])
            if self._guessing(client):
                return await self._refuse(kind, send, receive, 429, f"too many wrong tokens from this address: "
                                                                     f"wait {GUESS_WINDOW_S:.0f} s")
            if self._has_cookie(headers):
                pass
            elif hmac.compare_digest(query.get("token", "").encode("utf-8", "replace"), self.token.encode("utf-8")):
                set_cookie = (f"{self.cookie_name}={_cookie_value(self.token)}; Path=/; HttpOnly; SameSite=Strict"
                              ).encode("latin-1")
                if kind == "http" and scope.get("method") == "GET":       # the URL without the token
                    rest = urlencode([(k, v) for k, v in query.items() if k != "token"])
                    location = (scope.get("root_path", "") + scope.get("path", "/")) + (f"?{rest}" if rest else "")
                    return await self._redirect(send, location, set_cookie)
            else:
                if "token" in query or b"cookie" in headers:
                    self._guessed(client)
                return await self._refuse(kind, send, receive, 403, "this studio needs its token: open the URL "
                                                                     "it printed when it started (…/?token=…)")
        if kind == "websocket":
            return await self.app(scope, receive, send)

        async def with_headers(message):
            if message["type"] == "http.response.start":
                message = dict(message)
                extra = list(SECURITY_HEADERS) + ([(b"set-cookie", set_cookie)] if set_cookie else [])
                names = {k for k, _ in extra if k != b"set-cookie"}
                message["headers"] = [(k, v) for k, v in message.get("headers", []) if k.lower() not in names] + extra
            await send(message)

        return await self.app(scope, receive, with_headers)

    def _recent(self, client: str) -> list[float]:
        now = time.monotonic()
        times = [t for t in self.guesses.get(client, ()) if now - t < GUESS_WINDOW_S]
        if times:
            self.guesses[client] = times
        else:
            self.guesses.pop(client, None)
        return times

    def _guessing(self, client: str) -> bool:
        return len(self._recent(client)) >= MAX_GUESSES

    def _guessed(self, client: str) -> None:
        times = self._recent(client)
        times.append(time.monotonic())
        self.guesses.pop(client, None)
        self.guesses[client] = times[-MAX_GUESSES:]          # the newest last: the oldest go first
        while len(self.guesses) > GUESSERS_KEPT:
            self.guesses.pop(next(iter(self.guesses)))

    def _same_origin(self, origin: str, host: str, scope) -> bool:
        try:
            parts = urlsplit(origin.strip())
            port = parts.port
        except ValueError:
            return False
        if parts.scheme not in ("http", "https") or not parts.hostname:
            return False                                  # "null", file:, chrome-extension: ...
        default = 443 if parts.scheme == "https" else 80
        o_name, o_port = _normal(parts.hostname), str(port or default)
        h_name, h_port = split_host(host)
        secure = scope.get("scheme", "http") in ("https", "wss")
        h_port = h_port or str(443 if secure else 80)
        return (parts.scheme == "https") == secure and o_name == _normal(h_name) and o_port == h_port

    def _has_cookie(self, headers: dict[bytes, bytes]) -> bool:
        raw = headers.get(b"cookie")
        if not raw:
            return False
        try:
            jar = SimpleCookie(raw.decode("latin-1"))
        except Exception:                      # noqa: BLE001 - a malformed cookie header is no cookie
            return False
        morsel = jar.get(self.cookie_name)
        return morsel is not None and hmac.compare_digest(morsel.value.encode("latin-1", "replace"),
                                                          _cookie_value(self.token).encode("ascii"))

    async def _refuse(self, kind: str, send, receive, status: int, text: str) -> None:
        if kind == "websocket":
            await receive()                    # websocket.connect
            await send({"type": "websocket.close", "code": 1008})    # before accept: the server answers 403
            return
        body = (text + "\n").encode("utf-8")
        await send({"type": "http.response.start", "status": status,
                    "headers": [(b"content-type", b"text/plain; charset=utf-8"),
                                (b"content-length", str(len(body)).encode())] + SECURITY_HEADERS})
        await send({"type": "http.response.body", "body": body})

    async def _redirect(self, send, location: str, set_cookie: bytes) -> None:
        await send({"type": "http.response.start", "status": 302,
                    "headers": [(b"location", location.encode("latin-1", "replace")), (b"set-cookie", set_cookie),
                                (b"content-length", b"0")] + SECURITY_HEADERS})
        await send({"type": "http.response.body", "body": b""})
