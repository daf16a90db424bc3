"""Errors raised while reading models."""
from __future__ import annotations

from ..errors import ToonshadeError


class ModelError(ToonshadeError, ValueError):
    """A model could not be read.

    The message always names the file (or ``<bytes>`` / ``<dict>``) and the
    place in it, e.g.
    ``monkey.json: faces[1234] (record 311): vertex index 99999 out of range (12207 vertices)``.
    """

    def __init__(self, source: str, place: str | None, message: str):
        self.source = source
        self.place = place
        self.detail = message
        text = f"{source}: {place}: {message}" if place else f"{source}: {message}"
        super().__init__(text)
