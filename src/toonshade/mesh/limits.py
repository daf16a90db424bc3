"""How much a model file may make toonshade build: every limit, written once.

A small file can describe a huge model (a three.js Object JSON whose
thousands of children share one geometry, a glTF or 3MF instancing one mesh
in many nodes, a PLY or STL header declaring billions of records), a number
can be millions of digits long, JSON can nest until a parser's stack gives
out. The readers check these limits from the counts a file declares, before
they build any array of that size, and refuse with a :class:`ModelError`
naming the file and the place.

``load(..., max_triangles=N)`` sets the triangle limit of one call (readers
see it through :func:`max_triangles`); the other limits are fixed.
"""
from __future__ import annotations

import contextvars
import re
from contextlib import contextmanager
from typing import Iterator

from .errors import ModelError

#: ``load()``'s default: the triangles a model may expand to (the 1M-triangle
#: benchmark model 20 times over; about 1.5 GB of mesh arrays).
MAX_TRIANGLES = 20_000_000

#: The longest number token a text model may hold (a double needs 24 characters).
MAX_NUMBER_CHARS = 100

#: The deepest JSON or XML nesting accepted (three.js, glTF and 3MF documents nest a
#: few levels; Python's own parser and repr() give out near 1000).
MAX_DEPTH = 256

#: The most bytes a 3MF archive may decompress to (its members are inflated as streams).
MAX_ARCHIVE_BYTES = 2 * 2 ** 30

#: The most object instances a scene may place (3MF build items and components,
#: counted through the object graph before any is placed).
MAX_PLACEMENTS = 100_000

#: The most materials a model may use: the material colours are one row of a
#: texture, and OpenGL 3.3 guarantees textures 1024 wide.
MAX_MATERIALS = 1024

#: The most pixels a texture may have (8192 x 8192: 256 MB as RGBA), checked
#: from the image's header before it is decoded.
MAX_TEXTURE_PIXELS = 8192 * 8192


#: The most tokens a user's shader may become after the preprocessor (the thesis's
#: shaders are a few hundred; nested macros can multiply a few hundred bytes into
#: millions, which a driver's compiler takes gigabytes and minutes over).
MAX_SHADER_TOKENS = 100_000


class TextureTooLarge(ValueError):
    """A texture over :data:`MAX_TEXTURE_PIXELS` (the readers name the file and the place)."""


def check_texture(size: tuple[int, int]) -> None:
    """Refuse a texture of ``size`` (width, height) over :data:`MAX_TEXTURE_PIXELS`."""
    w, h = (int(v) for v in size)
    if w * h > MAX_TEXTURE_PIXELS:
        raise TextureTooLarge(f"{w}x{h} pixels, more than the limit of {MAX_TEXTURE_PIXELS:,}")

_max_triangles: contextvars.ContextVar[int] = contextvars.ContextVar("max_triangles", default=MAX_TRIANGLES)


def check_limit_value(value) -> int:
    """``max_triangles`` as given to ``load``: a positive integer."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"max_triangles must be a positive integer, not {value!r}")
    return value


@contextmanager
def applying(max_triangles: int | None) -> Iterator[None]:
    """The triangle limit of the readers run inside the block (None: the default)."""
    token = _max_triangles.set(MAX_TRIANGLES if max_triangles is None else check_limit_value(max_triangles))
    try:
        yield
    finally:
        _max_triangles.reset(token)


def max_triangles() -> int:
    """The triangle limit of the current ``load`` call."""
    return _max_triangles.get()


def check_triangles(count: int, name: str, place: str | None, what: str = "") -> None:
    """Refuse a model that would have more than :func:`max_triangles` triangles
    (``count`` may be a lower bound, computed from the file's declared counts)."""
    limit = _max_triangles.get()
    if count > limit:
        raise ModelError(name, place, f"{what or 'the model'} would have {count:,} triangles, more than "
                                      f"the limit of {limit:,} (max_triangles / --max-triangles)")


def check_number_tokens(tokens, name: str, place_of, slack: int = 1) -> None:
    """Refuse a token longer than MAX_NUMBER_CHARS * slack (+ separators);
    ``place_of(i)`` names the i-th token's place."""
    limit = MAX_NUMBER_CHARS * slack + (slack - 1)
    for i, token in enumerate(tokens):
        if len(token) > limit:
            raise ModelError(name, place_of(i), f"a number of {len(token):,} characters "
                                                f"(at most {MAX_NUMBER_CHARS} are read)")


# -- JSON nesting ------------------------------------------------------------------

_KEEP = bytes(range(256)).translate(None, b'[]{}"')       # every byte but these: deleted
_STRING = re.compile(rb'"[^"]*"')
_EVENTS = re.compile(rb'[\[\]{}"\\]')


def check_json_depth(data: bytes, name: str, where: str | None = None, limit: int = MAX_DEPTH) -> None:
    """Refuse JSON nested deeper than ``limit`` before any parser recurses into it.

    Fast on model files (a few C passes: escapes dropped, every byte but
    brackets and quotes dropped, strings dropped); only a refusal walks the
    text to say where the limit was passed."""
    events = data.translate(None, _KEEP)           # one C pass; model files have few brackets
    if events.count(b"[") + events.count(b"{") <= limit:
        return
    if b"\\" in data:                                  # escaped quotes and backslashes are no events
        events = data.replace(b"\\\\", b"").replace(b'\\"', b"").translate(None, _KEEP)
    brackets = _STRING.sub(b"", events)
    depth = deepest = 0
    # fast: count in chunks; the deepest point of a chunk is only looked for where it could pass the limit
    for chunk in re.findall(rb"[\[{]+|[\]}]+", brackets):
        depth += len(chunk) if chunk[:1] in b"[{" else -len(chunk)
        deepest = max(deepest, depth)
        if deepest > limit:
            break
    if deepest <= limit:
        return
    depth, in_string, escaped, pos, previous = 0, False, False, 0, -2
    for match in _EVENTS.finditer(data):
        c, pos = match.group(), match.start()
        if escaped and pos == previous + 1:
            escaped = False
            continue
        escaped = False
        if c == b"\\":
            escaped, previous = in_string, pos
        elif c == b'"':
            in_string = not in_string
        elif not in_string:
            depth += 1 if c in b"[{" else -1
            if depth > limit:
                break
    line = data.count(b"\n", 0, pos) + 1
    column = pos - (data.rfind(b"\n", 0, pos) + 1) + 1
    place = f"line {line}, column {column}"
    raise ModelError(name, f"{where} {place}" if where else place,
                     f"JSON nested deeper than {limit} levels")


# -- number tokens in text ------------------------------------------------------------

_NUMBER_BYTES = b"0123456789+-.eE"
_AS_DIGITS = bytes(48 if b in _NUMBER_BYTES else 32 for b in range(256))     # number bytes -> "0", others -> " "


def find_long_number(data: bytes, limit: int = MAX_NUMBER_CHARS) -> int:
    """Offset of the first run of more than ``limit`` number characters in
    ``data``, or -1 (two C passes over the text)."""
    return data.translate(_AS_DIGITS).find(b"0" * (limit + 1))


def check_long_number(data: bytes, name: str, where: str | None = None) -> None:
    """Refuse text holding a number token longer than MAX_NUMBER_CHARS, naming its line and column."""
    pos = find_long_number(data)
    if pos < 0:
        return
    line = data.count(b"\n", 0, pos) + 1
    column = pos - (data.rfind(b"\n", 0, pos) + 1) + 1
    end = re.compile(rb"0+").match(data.translate(_AS_DIGITS), pos).end()
    place = f"line {line}, column {column}"
    raise ModelError(name, f"{where} {place}" if where else place,
                     f"a number of {end - pos:,} characters (at most {MAX_NUMBER_CHARS} are read)")
