"""Server-side upload size limit.

The browser's uploader refuses big files before sending them (and the studio
says why), but a client can post anyway: this ASGI middleware answers 413 to
any upload request whose body is, or turns out to be, larger than the limit,
before it is spooled to disk.
"""
from __future__ import annotations

import json
import logging

log = logging.getLogger("toonshade.studio")


def parse_size(text: str) -> int:
    """'200MB', '1.5 GB', '512k', '1000' -> bytes (decimal units; KiB/MiB/GiB are binary)."""
    units = {"": 1, "b": 1, "k": 10**3, "kb": 10**3, "m": 10**6, "mb": 10**6, "g": 10**9, "gb": 10**9,
             "kib": 2**10, "mib": 2**20, "gib": 2**30}
    s = str(text).strip().lower().replace(" ", "")
    num = s.rstrip("abcdefghijklmnopqrstuvwxyz")
    unit = s[len(num):]
    try:
        value = float(num)
    except ValueError:
        raise ValueError(f"not a size: {text!r} (use e.g. 200MB, 1GB, 500k)") from None
    if unit not in units or value <= 0:
        raise ValueError(f"not a size: {text!r} (use e.g. 200MB, 1GB, 500k)")
    return int(value * units[unit])


def human_size(n: int) -> str:
    for unit, size in (("GB", 10**9), ("MB", 10**6), ("kB", 10**3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n} bytes"


class UploadLimit:
    """Reject uploads to NiceGUI's upload routes larger than ``max_bytes``."""

    def __init__(self, app, max_bytes: int):
        self.app = app
        self.max_bytes = max_bytes

    def _applies(self, scope) -> bool:
        return (scope["type"] == "http" and scope.get("method") == "POST"
                and "/upload/" in scope.get("path", ""))

    async def _reject(self, send) -> None:
        body = json.dumps({"detail": f"upload larger than the limit of {human_size(self.max_bytes)}"}).encode()
        await send({"type": "http.response.start", "status": 413,
                    "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]})
        await send({"type": "http.response.body", "body": body})

    async def __call__(self, scope, receive, send):
        if not self._applies(scope):
            return await self.app(scope, receive, send)
        headers = dict(scope.get("headers") or [])
        length = headers.get(b"content-length")
        if length is not None and length.isdigit() and int(length) > self.max_bytes:
            return await self._reject(send)
        seen = 0
        too_big = gone = False

        async def limited_receive():
            nonlocal seen, too_big, gone
            message = await receive()
            if message["type"] == "http.disconnect":
                gone = True
            elif message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > self.max_bytes:
                    too_big = True
                    raise _TooBig()
            return message

        started = False

        async def tracking_send(message):
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, limited_receive, tracking_send)
        except _TooBig:
            if not started:
                await self._reject(send)
        except Exception as exc:
            if too_big and not started:
                await self._reject(send)
            elif gone:                     # the browser went away mid-upload: one line, not a traceback
                log.info("an upload to %s ended when its client left (%s, %d bytes received)",
                         scope.get("path", "?"), type(exc).__name__, seen)
            else:
                raise


class _TooBig(Exception):
    pass
