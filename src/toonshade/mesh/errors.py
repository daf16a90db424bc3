"""Errors raised while reading models."""
from __future__ import annotations

import contextvars
import warnings
from contextlib import contextmanager
from typing import Iterator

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


#: whether the readers of the current ``load`` call refuse recoverable faults (``load(strict=True)``)
_strict: contextvars.ContextVar[bool] = contextvars.ContextVar("strict", default=False)


@contextmanager
def strictness(strict: bool) -> Iterator[None]:
    """Whether the readers run inside the block refuse a recoverable fault
    (a face with fewer than 3 corners...) instead of dropping it with a warning."""
    token = _strict.set(bool(strict))
    try:
        yield
    finally:
        _strict.reset(token)


def is_strict() -> bool:
    """Whether the current ``load`` call refuses recoverable faults."""
    return _strict.get()


def recoverable(source: str, place: str, message: str, count: int, what: str) -> None:
    """A fault a reader can leave out (``count`` of ``what``, the first at
    ``place``: ``message``): refused as a :class:`ModelError` where the load is
    strict, else dropped with one warning that counts them."""
    if _strict.get():
        raise ModelError(source, place, message)
    first = "it" if count == 1 else "the first"
    warnings.warn(f"{source}: dropped {count:,} {what} ({first}: {place}: {message}; --strict refuses the file)",
                  stacklevel=2)
