"""Typed style parameters: each field of a style says once what it holds.

A style's fields are declared with :func:`param` and a *descriptor*::

    width: float = param(2.0, "line width in output pixels", Range(0.0, 64.0, slider=(0.0, 12.0), step=0.25))
    mode: str = param("bands", "how light and shade are drawn", Choice("bands", "ramp", "gooch"))
    ramp: str = param("", "gradient map image", ServerPath())

Everything that reads or writes a value dispatches on the descriptor (in
``field.metadata["param"]``): validation (:func:`check_fields`, called by the
dataclass's ``__post_init__``), ``--set key=value`` (:meth:`Param.parse`),
TOML load and dump (:meth:`Param.from_toml`, :meth:`Param.to_toml`; so
``toonshade styles --show``), and the studio's controls and value conversion
(:attr:`Param.control`, ``studio/params.py``). A :class:`Range` states both
its valid range and its slider range; a :class:`ServerPath` is a file only the
server or the command line may name (the studio never takes one from the
browser). Errors are :class:`~toonshade.styles.base.StyleError`\\s naming the key.
"""
from __future__ import annotations

import dataclasses
import math
import re
from typing import Any

_HEX = re.compile(r"^#?([0-9a-fA-F]{6}|[0-9a-fA-F]{3})$")
_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"0", "false", "no", "off"}


def _error(message: str) -> Exception:
    from .base import StyleError
    return StyleError(message)


# -- the one parser of each kind of value -------------------------------------
def parse_hex(text: str) -> tuple[float, float, float] | None:
    """'#rrggbb', 'rrggbb', '#rgb' -> (r, g, b) in 0..1, or None when it is not one."""
    m = _HEX.match((text or "").strip())
    if not m:
        return None
    h = m.group(1)
    if len(h) == 3:
        h = "".join(c * 2 for c in h)
    return tuple(int(h[i:i + 2], 16) / 255.0 for i in (0, 2, 4))  # type: ignore[return-value]


def parse_color(value: Any, what: str = "colour") -> tuple[float, float, float]:
    """'#rrggbb', '#rgb', 'r,g,b' or a sequence of 3 floats in 0..1 -> (r, g, b)."""
    if isinstance(value, str):
        text = value.strip()
        rgb = parse_hex(text)
        if rgb is not None:
            return rgb
        parts = text.split(",")
        if len(parts) == 3:
            try:
                value = [float(p) for p in parts]
            except ValueError:
                pass
        if isinstance(value, str):
            raise _error(f"{what} {text!r} is not a colour (use '#rrggbb' or r,g,b in 0..1)")
    try:
        rgb = tuple(float(c) for c in value)
    except (TypeError, ValueError):
        raise _error(f"{what} {value!r} is not a colour (use '#rrggbb' or (r, g, b) in 0..1)") from None
    if len(rgb) != 3 or not all(math.isfinite(c) for c in rgb) or min(rgb) < 0 or max(rgb) > 1:
        raise _error(f"{what} {value!r} must be three numbers in 0..1 (or '#rrggbb')")
    return rgb  # type: ignore[return-value]


def parse_vector(value: Any, what: str = "light") -> tuple[float, float, float]:
    """'x,y,z' or a sequence of 3 finite numbers, not all zero."""
    if isinstance(value, str):
        value = value.split(",")
    try:
        v = tuple(float(c) for c in value)
    except (TypeError, ValueError):
        raise _error(f"{what} {value!r} is not a direction (use x,y,z)") from None
    if len(v) != 3 or not all(math.isfinite(c) for c in v) or not any(v):
        raise _error(f"{what} {value!r} must be three finite numbers, not all zero")
    return v  # type: ignore[return-value]


def to_hex(rgb) -> str:
    """(r, g, b) in 0..1 -> '#rrggbb' (rounded, clamped)."""
    return "#" + "".join(f"{int(round(min(max(c, 0.0), 1.0) * 255)):02x}" for c in rgb[:3])


def _number(value: Any, key: str, lo: float | None = None, hi: float | None = None, integer: bool = False):
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise _error(f"{key} = {value!r}: expected a {'whole ' if integer else ''}number")
    try:
        v = float(value)
    except ValueError:
        raise _error(f"{key} = {value!r}: expected a {'whole ' if integer else ''}number") from None
    if not math.isfinite(v):
        raise _error(f"{key} = {value!r}: expected a finite number")
    if integer:
        if v != int(v):
            raise _error(f"{key} = {value!r}: expected a whole number")
        v = int(v)
    if lo is not None and v < lo or hi is not None and v > hi:
        rng = f"{lo}..{hi}" if lo is not None and hi is not None else (f">= {lo}" if lo is not None else f"<= {hi}")
        raise _error(f"{key} = {value!r}: must be in {rng}")
    return v


def _toml_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _toml_float(x: float) -> str:
    if not math.isfinite(x):
        raise ValueError(f"{x} cannot be written to TOML")
    return repr(float(x))


# -- descriptors --------------------------------------------------------------
class Param:
    """What a style field holds. Subclasses define :meth:`check` (any accepted
    form -> the canonical value, or StyleError naming ``key``) and say which
    studio control shows it (``control``)."""

    control = "text"

    def check(self, value: Any, key: str) -> Any:      # pragma: no cover - abstract
        raise NotImplementedError

    def parse(self, text: str, key: str) -> Any:
        """A value from ``--set key=text``."""
        return self.check(text.strip(), key)

    def from_toml(self, value: Any, key: str) -> Any:
        """A value from a TOML file (checked later by the dataclass)."""
        if isinstance(value, list):
            return tuple(tuple(v) if isinstance(v, list) else v for v in value)
        return value

    def to_toml(self, value: Any) -> str:               # pragma: no cover - abstract
        raise NotImplementedError


@dataclasses.dataclass(frozen=True)
class Range(Param):
    """A number in ``lo..hi`` (None: unbounded on that side); the studio's
    slider spans ``slider`` (default: lo..hi) in steps of ``step``."""

    lo: float | None = None
    hi: float | None = None
    slider: tuple[float, float] | None = None
    step: float | None = None
    integer: bool = False

    def __post_init__(self) -> None:
        lo, hi = self.slider or (self.lo, self.hi)
        if lo is None or hi is None:
            raise ValueError("a Range without lo and hi needs a slider range")
        if self.lo is not None and lo < self.lo or self.hi is not None and hi > self.hi:
            raise ValueError(f"slider {lo}..{hi} reaches beyond the valid range {self.lo}..{self.hi}")

    @property
    def control(self) -> str:                           # type: ignore[override]
        return "int" if self.integer else "float"

    @property
    def slider_range(self) -> tuple[float, float]:
        return self.slider or (self.lo, self.hi)         # type: ignore[return-value]

    @property
    def slider_step(self) -> float:
        if self.step is not None:
            return self.step
        lo, hi = self.slider_range
        return 1 if self.integer else (hi - lo) / 200

    def check(self, value: Any, key: str) -> Any:
        v = _number(value, key, self.lo, self.hi, self.integer)
        return int(v) if self.integer else float(v)

    def to_toml(self, value: Any) -> str:
        return str(int(value)) if self.integer else _toml_float(value)


def Int(lo: int | None = None, hi: int | None = None, *, slider: tuple[int, int] | None = None,
        step: int = 1) -> Range:
    """A whole number in lo..hi."""
    return Range(lo, hi, slider=slider, step=step, integer=True)


@dataclasses.dataclass(frozen=True)
class Flag(Param):
    """True or false (``--set`` also takes 1/0, yes/no, on/off)."""

    control = "bool"

    def check(self, value: Any, key: str) -> bool:
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.lower() in ("true", "false"):
            return value.lower() == "true"
        raise _error(f"{key} = {value!r}: expected true or false")

    def parse(self, text: str, key: str) -> bool:
        low = text.strip().lower()
        if low in _TRUE | _FALSE:
            return low in _TRUE
        raise _error(f"--set {key}={text}: not a valid value (expected true/false)")

    def to_toml(self, value: Any) -> str:
        return "true" if value else "false"


@dataclasses.dataclass(frozen=True, init=False)
class Choice(Param):
    """One of the given options (strings, or numbers such as bit depths)."""

    options: tuple = ()
    control = "choice"

    def __init__(self, *options: Any):
        object.__setattr__(self, "options", tuple(options))

    def check(self, value: Any, key: str) -> Any:
        if not isinstance(value, bool) and value in self.options:
            return self.options[self.options.index(value)]
        raise _error(f"{key} = {value!r}: must be one of {', '.join(map(str, self.options))}")

    def parse(self, text: str, key: str) -> Any:
        text = text.strip()
        for option in self.options:
            if str(option) == text:
                return option
        return self.check(text, key)

    def to_toml(self, value: Any) -> str:
        return _toml_string(value) if isinstance(value, str) else str(value)


@dataclasses.dataclass(frozen=True)
class Color(Param):
    """An RGB colour in 0..1 ('#rrggbb', '#rgb', 'r,g,b', [r, g, b]); with
    ``optional``, None (TOML and --set: "model") for the model's own colours."""

    optional: bool = False
    control = "color"

    def check(self, value: Any, key: str) -> Any:
        if value is None and self.optional:
            return None
        return parse_color(value, key)

    def parse(self, text: str, key: str) -> Any:
        if self.optional and text.strip().lower() in ("none", "model"):
            return None
        return parse_color(text, key)

    def from_toml(self, value: Any, key: str) -> Any:
        if self.optional and isinstance(value, str) and value.lower() in ("model", "none"):
            return None
        return super().from_toml(value, key)

    def to_toml(self, value: Any) -> str:
        if value is None:
            return '"model"'
        h = to_hex(value)
        if all(abs(round(c * 255) / 255 - c) < 1e-9 for c in value):
            return f'"{h}"'
        return "[" + ", ".join(_toml_float(c) for c in value) + "]"


@dataclasses.dataclass(frozen=True)
class Direction(Param):
    """A direction x, y, z (need not be unit, not zero)."""

    control = "direction"

    def check(self, value: Any, key: str) -> tuple[float, float, float]:
        return parse_vector(value, key)

    def to_toml(self, value: Any) -> str:
        return "[" + ", ".join(_toml_float(c) for c in value) + "]"


@dataclasses.dataclass(frozen=True)
class Numbers(Param):
    """A list of numbers: ``length`` of them (None: any), each in lo..hi,
    ``increasing`` if asked. The studio shows a text field, or with ``slider``
    (a fixed length) one slider per number over that range."""

    length: int | None = None
    lo: float | None = None
    hi: float | None = None
    increasing: bool = False
    slider: tuple[float, float] | None = None

    @property
    def control(self) -> str:                           # type: ignore[override]
        return "vector" if self.slider is not None and self.length is not None else "list"

    def check(self, value: Any, key: str) -> tuple[float, ...]:
        if isinstance(value, str):
            value = [v for v in re.split(r"[,;\s]+", value.strip("()[] ")) if v.strip()]
        if not isinstance(value, (list, tuple)):
            raise _error(f"{key} = {value!r}: expected a list of numbers")
        numbers = tuple(float(_number(v, f"{key}[{i}]")) for i, v in enumerate(value))
        bad = (self.length is not None and len(numbers) != self.length
               or self.lo is not None and any(v < self.lo for v in numbers)
               or self.hi is not None and any(v > self.hi for v in numbers)
               or self.increasing and list(numbers) != sorted(numbers))
        if bad:
            what = f"{self.length} " if self.length is not None else ""
            what += "increasing " if self.increasing else ""
            rng = f" in {self.lo}..{self.hi}" if self.lo is not None and self.hi is not None else \
                (f" >= {self.lo}" if self.lo is not None else "")
            raise _error(f"{key} = {list(numbers)}: expected {what}numbers{rng}")
        return numbers

    def to_toml(self, value: Any) -> str:
        return "[" + ", ".join(_toml_float(v) for v in value) + "]"


@dataclasses.dataclass(frozen=True)
class Colors(Param):
    """A list of colours ('#334455;#ffffff' on the command line)."""

    control = "list"

    def check(self, value: Any, key: str) -> tuple:
        if isinstance(value, str):            # '#223344;#556677', '#223344,#556677' or one colour
            value = [v for v in re.split(r"[;\s]+|,(?=\s*#)", value.strip().strip("()[]")) if v]
        if not isinstance(value, (list, tuple)):
            raise _error(f"{key} = {value!r}: expected a list of colours")
        if len(value) == 3 and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            value = [value]                       # one colour given as r, g, b
        return tuple(parse_color(v, f"{key}[{i}]") for i, v in enumerate(value))

    def to_toml(self, value: Any) -> str:
        return "[" + ", ".join(Color().to_toml(c) for c in value) + "]"


@dataclasses.dataclass(frozen=True)
class ServerPath(Param):
    """The path of a file on the machine that renders (an image, ...). Style
    files and the command line name it; the studio shows it and never takes
    one from the browser. ``""``: none."""

    what: str = "image"
    control = "path"

    def check(self, value: Any, key: str) -> str:
        if not isinstance(value, str):
            raise _error(f"{key} = {value!r}: expected an {self.what} path")
        return value

    def to_toml(self, value: Any) -> str:
        return _toml_string(value)


# -- fields ---------------------------------------------------------------------
def param(default: Any, doc: str, kind: Param, **meta: Any):
    """A dataclass field of ``kind``, documented (``doc``: TOML comments, the
    studio's help). ``meta`` may add studio hints such as ``label``."""
    if not isinstance(kind, Param):
        raise TypeError(f"param() needs a Param descriptor, not {kind!r}")
    return dataclasses.field(default=default, metadata={"doc": doc, "help": doc, "param": kind, **meta})


def kind_of(f: dataclasses.Field) -> Param | None:
    """The descriptor of a field, or None (a nested table, an untyped field)."""
    kind = f.metadata.get("param")
    return kind if isinstance(kind, Param) else None


def check_fields(obj: Any, prefix: str) -> None:
    """Validate and normalise every typed field of a dataclass instance in
    place; errors name ``prefix + field name``."""
    for f in dataclasses.fields(obj):
        kind = kind_of(f)
        if kind is not None:
            object.__setattr__(obj, f.name, kind.check(getattr(obj, f.name), prefix + f.name))


__all__ = ["Choice", "Color", "Colors", "Direction", "Flag", "Int", "Numbers", "Param", "Range", "ServerPath",
           "check_fields", "kind_of", "param", "parse_color", "parse_hex", "parse_vector", "to_hex"]
