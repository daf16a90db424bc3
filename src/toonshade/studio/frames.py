"""Getting rendered frames to the page.

Two transports, measured by ``bench/studio.py``:

* ``data``: the frame rides the NiceGUI websocket as a base64 ``data:`` URL
  set as the preview image's source;
* ``route``: the frame stays on the server under an unguessable per-tab token
  and the image's source becomes ``/studio/frame/<token>/<n>.<ext>``, which
  the browser fetches as binary.
"""
from __future__ import annotations

import base64
import secrets
import threading

from fastapi import HTTPException, Response

MIME = {"jpeg": "image/jpeg", "png": "image/png"}
EXT = {"jpeg": "jpg", "png": "png"}
ROUTE = "/studio/frame/{token}/{name}"


def data_url(image: bytes, fmt: str) -> str:
    return f"data:{MIME[fmt]};base64," + base64.b64encode(image).decode("ascii")


class FrameStore:
    """The latest frame of each tab, for the ``route`` transport."""

    def __init__(self) -> None:
        self._frames: dict[str, tuple[bytes, str]] = {}
        self._lock = threading.Lock()

    def new_token(self) -> str:
        return secrets.token_urlsafe(18)

    def put(self, token: str, image: bytes, fmt: str, seq: int) -> str:
        with self._lock:
            self._frames[token] = (image, fmt)
        return f"/studio/frame/{token}/{seq}.{EXT[fmt]}"

    def drop(self, token: str) -> None:
        with self._lock:
            self._frames.pop(token, None)

    def response(self, token: str) -> Response:
        with self._lock:
            frame = self._frames.get(token)
        if frame is None:
            raise HTTPException(status_code=404, detail="no such frame")
        image, fmt = frame
        return Response(content=image, media_type=MIME[fmt], headers={"Cache-Control": "no-store"})
