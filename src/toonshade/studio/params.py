"""Style parameters as form fields, generic over a dataclass's fields.

The Style tab is built from :func:`params_of`: every field of a style's
dataclass becomes a slider, switch, colour picker, light-direction control,
choice or checked text (lists), so richer styles appear in the studio without
studio code. Fields that are themselves dataclasses (``Toon``'s ``lines``,
``tone``, ``hatching``, ``paper``) are walked too: their parameters get dotted
names (``lines.width``) and a ``group``, which the tab shows as one card each.

A field declared with a descriptor (:mod:`toonshade.styles.fields`: ``Range``,
``Choice``, ``Color``, ``ServerPath``, ...) gets the control its descriptor
names, the slider range and step it states, and its valid range for values
from the browser; a ``ServerPath`` is shown, never taken from the browser.
A plain dataclass field (``SceneOptions``, a style of one's own) gets a
control from its type and value, steered by ``dataclasses.field(metadata=...)``
keys ``min``, ``max``, ``step``, ``label``, ``choices``, ``kind`` and ``help`` /
``doc``; a plain text field is text, never a server path.

:func:`with_value` applies one edit and lets the dataclass validate it (a bad
value is a :class:`ParamError` naming the key); :func:`with_params` applies
untrusted saved values leniently (whatever does not fit is skipped).
"""
from __future__ import annotations

import dataclasses
import math
import re
import types
import typing
from dataclasses import dataclass
from typing import Any

from ..styles import fields as typed
from ..styles.fields import parse_hex as from_hex        # the one hex parser
from ..styles.fields import to_hex


class ParamError(ValueError):
    """A value the style does not take; the message names the key."""


@dataclass
class SceneOptions:
    """What the editor's shaders are drawn with besides themselves (they set their own colours and light)."""

    background: tuple[float, float, float] = dataclasses.field(
        default=(0xEE / 255, 0xEE / 255, 0xFA / 255), metadata={"label": "Background"})


@dataclass
class Param:
    name: str                      # dotted for nested groups: "lines.width"
    label: str
    kind: str                      # float | int | bool | color | direction | choice | text | path | list | vector
    value: Any
    min: float = 0.0
    max: float = 1.0
    step: float = 0.01
    choices: tuple = ()
    help: str = ""
    group: str = ""                # "" for top-level fields, else the nested dataclass's field name
    optional: bool = False         # None is a value (e.g. colour None: the model's own colours)
    item: str = "number"           # list items: number | color
    lo: float = -math.inf          # the valid range of a number (the slider spans min..max)
    hi: float = math.inf
    #: the field's descriptor (styles.fields), which checks what the browser sends as it checks a
    #: style file or --set; None for untyped fields of plug-in styles (checked here by kind)
    descriptor: Any = None

    @property
    def key(self) -> str:          # the last part of the name
        return self.name.rsplit(".", 1)[-1]


@dataclass
class Group:
    name: str                      # "" for the top-level fields
    label: str
    help: str
    params: list[Param]


def _args(hint: Any) -> tuple:
    return typing.get_args(hint) if hint is not None else ()


def _is_optional(hint: Any) -> bool:
    origin = typing.get_origin(hint)
    return (origin is typing.Union or origin is types.UnionType) and type(None) in _args(hint)


def _strip_optional(hint: Any) -> Any:
    if _is_optional(hint):
        rest = [a for a in _args(hint) if a is not type(None)]
        return rest[0] if len(rest) == 1 else None
    return hint


def _variadic(hint: Any) -> Any:
    """The item type of ``tuple[X, ...]`` / ``list[X]``, else None."""
    hint = _strip_optional(hint)
    origin = typing.get_origin(hint)
    args = _args(hint)
    if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
        return args[0]
    if origin is list and len(args) == 1:
        return args[0]
    return None


def _is_triple(hint: Any) -> bool:
    hint = _strip_optional(hint)
    return typing.get_origin(hint) is tuple and _args(hint) == (float, float, float)


def _colourish(name: str) -> bool:
    lowered = name.lower()
    return ("colo" in lowered or "tint" in lowered or "ink" in lowered
            or lowered in {"background", "paper", "warm", "cool"})


def _numbers_only(value: Any) -> bool:
    return isinstance(value, (tuple, list)) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                    for v in value)


def _kind(name: str, value: Any, hint: Any, meta: dict) -> str:
    if "kind" in meta:
        return meta["kind"]
    if meta.get("choices"):
        return "choice"
    if value is None and _is_optional(hint) and (_is_triple(hint) or _colourish(name)):
        return "color"
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "float"
    item = _variadic(hint)
    if item is not None:
        return "list"
    if _numbers_only(value) and len(value) in (3, 4):
        lowered = name.lower()
        if "light" in lowered or "dir" in lowered:
            return "direction"
        if _colourish(name) or (_is_triple(hint) and all(0 <= v <= 1 for v in value)):
            return "color"
    if _numbers_only(value) and value:
        return "vector"
    if isinstance(value, str):
        return "text"               # a server path is a ServerPath descriptor, never guessed
    return "unsupported"


def _hints(obj: Any) -> dict:
    try:
        return typing.get_type_hints(type(obj))
    except Exception:                     # noqa: BLE001 - forward references we cannot resolve
        return {}


def _typed_param(f: dataclasses.Field, kind: typed.Param, value: Any, prefix: str, group: str) -> Param:
    """The control a descriptor states."""
    meta = f.metadata
    label = meta.get("label") or f.name.replace("_", " ").capitalize()
    p = Param(prefix + f.name, label, kind.control, value, help=meta.get("help") or meta.get("doc", ""), group=group,
              descriptor=kind)
    if isinstance(kind, typed.Range):
        p.min, p.max = (float(x) for x in kind.slider_range)
        p.min, p.max = min(p.min, float(value)), max(p.max, float(value))   # a style file may go beyond the slider
        p.step = float(kind.slider_step)
        p.lo = -math.inf if kind.lo is None else float(kind.lo)
        p.hi = math.inf if kind.hi is None else float(kind.hi)
    elif isinstance(kind, typed.Choice):
        p.choices = kind.options
    elif isinstance(kind, typed.Color):
        p.optional = kind.optional
    elif isinstance(kind, typed.Colors):
        p.item = "color"
    elif isinstance(kind, typed.Numbers):
        if kind.slider is not None:
            p.min, p.max = (float(x) for x in kind.slider)
            p.min = min([p.min, *map(float, value)])
            p.max = max([p.max, *map(float, value)])
            p.step = (p.max - p.min) / 200
        p.lo = -math.inf if kind.lo is None else float(kind.lo)
        p.hi = math.inf if kind.hi is None else float(kind.hi)
    return p


def _param(f: dataclasses.Field, value: Any, hint: Any, prefix: str, group: str) -> Param | None:
    descriptor = typed.kind_of(f)
    if descriptor is not None:
        return _typed_param(f, descriptor, value, prefix, group)
    meta = dict(f.metadata)
    kind = _kind(f.name, value, hint, meta)
    if kind == "unsupported":
        return None
    label = meta.get("label") or f.name.replace("_", " ").capitalize()
    p = Param(prefix + f.name, label, kind, value, help=meta.get("help") or meta.get("doc", ""),
              choices=tuple(meta.get("choices", ())), group=group, optional=_is_optional(hint))
    if kind == "list":
        item = _variadic(hint)
        p.item = "color" if (_is_triple(item) or _colourish(f.name)) else "number"
    if kind == "vector":
        reach = max([1.0] + [2 * abs(float(v)) for v in value])
        unit = all(0 <= v <= 1 for v in value)
        p.min = float(meta.get("min", 0.0 if unit else -reach))
        p.max = float(meta.get("max", 1.0 if unit else reach))
        p.step = float(meta.get("step", (p.max - p.min) / 200))
    if kind in ("float", "int"):
        default = float(value)
        p.min = float(meta.get("min", 0.0 if default >= 0 else -2 * abs(default)))
        p.max = float(meta.get("max", 1.0 if 0.0 <= default <= 1.0 else max(1.0, 2 * abs(default))))
        p.min, p.max = min(p.min, default), max(p.max, default)    # a style file may go beyond the slider
        p.step = float(meta.get("step", 1 if kind == "int" else (p.max - p.min) / 200))
    if kind in ("float", "int", "vector"):
        p.lo, p.hi = p.min, p.max                  # an untyped field: the slider is all we know
    return p


def _fields(obj: Any):
    for f in dataclasses.fields(obj):
        if f.name.startswith("_") or not f.init:
            continue
        yield f, getattr(obj, f.name)


def groups_of(obj: Any) -> list[Group]:
    """The parameters of a dataclass instance: its own fields first, then one group per nested dataclass."""
    if not dataclasses.is_dataclass(obj):
        return []
    hints = _hints(obj)
    top = Group("", "General", "", [])
    nested: list[Group] = []
    for f, value in _fields(obj):
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            sub_hints = _hints(value)
            doc = f.metadata.get("doc") or (type(value).__doc__ or "").strip().split("\n")[0]
            g = Group(f.name, f.metadata.get("label") or f.name.replace("_", " ").capitalize(), doc, [])
            for sf, sv in _fields(value):
                if dataclasses.is_dataclass(sv):
                    continue                       # two levels are all the studio shows
                p = _param(sf, sv, sub_hints.get(sf.name), f.name + ".", f.name)
                if p is not None:
                    g.params.append(p)
            nested.append(g)
            continue
        p = _param(f, value, hints.get(f.name), "", "")
        if p is not None:
            top.params.append(p)
    return ([top] if top.params else []) + nested


def params_of(obj: Any) -> list[Param]:
    """The editable parameters of a dataclass instance, in field order (nested ones dotted)."""
    return [p for g in groups_of(obj) for p in g.params]


def find(obj: Any, name: str) -> Param | None:
    return next((p for p in params_of(obj) if p.name == name), None)


# -- applying values
def _replace(obj: Any, changes: dict[str, Any]) -> Any:
    """``dataclasses.replace`` with the dataclass's own checks; their errors become ParamError."""
    try:
        return dataclasses.replace(obj, **changes)
    except (TypeError, ValueError) as exc:       # StyleError is a ValueError
        raise ParamError(str(exc)) from None


def with_value(obj: Any, name: str, value: Any) -> Any:
    """A copy of ``obj`` with one parameter (dotted name) set to a value from a control.

    The value is converted to the parameter's kind (text lists are parsed) and
    the style's own validation runs; anything it refuses raises ParamError
    naming the key.
    """
    p = find(obj, name)
    if p is None:
        raise ParamError(f"{name}: no such parameter")
    v = convert(p, value)
    if "." in name:
        head, rest = name.split(".", 1)
        sub = getattr(obj, head)
        return _replace(obj, {head: _replace(sub, {rest: v})})
    return _replace(obj, {name: v})


def with_params(obj: Any, values: dict[str, Any]) -> Any:
    """A copy of the dataclass ``obj`` with ``values`` (checked, converted) applied.

    ``values`` is what :func:`values_of` gives (nested dicts for nested groups).
    Unknown names and values of the wrong kind are ignored: saved workspaces
    (and a browser's local storage) are untrusted and may come from an older style.
    """
    if not dataclasses.is_dataclass(obj) or not isinstance(values, dict):
        return obj
    return _apply(obj, values, "")


def _apply(obj: Any, values: dict[str, Any], prefix: str) -> Any:
    changes: dict[str, Any] = {}
    by_name = {p.name: p for p in params_of(obj) if "." not in p.name}
    for f, current in _fields(obj):
        if f.name not in values:
            continue
        if dataclasses.is_dataclass(current):
            if isinstance(values[f.name], dict):
                changes[f.name] = _apply(current, values[f.name], prefix + f.name + ".")
            continue
        p = by_name.get(f.name)
        if p is None:
            continue
        v = coerce(p, values[f.name])
        if v is not None or (p.optional and values[f.name] is None):
            changes[f.name] = v
    if not changes:
        return obj
    try:
        return _replace(obj, changes)
    except ParamError:                 # values that only fail together: one by one, skipping the bad
        for name, v in changes.items():
            try:
                obj = _replace(obj, {name: v})
            except ParamError:
                pass
        return obj


def coerce(p: Param, v: Any) -> Any:
    """``v`` as a value of the parameter's kind, or None when it is not one (lenient: for saved values)."""
    try:
        return convert(p, v)
    except ParamError:
        return None


_NUMBER_SPLIT = re.compile(r"[,;\s]+")
_COLOR_SPLIT = re.compile(r"[;\s]+|,(?=\s*#)")


def _text_list(p: Param, v: Any) -> tuple:
    if isinstance(v, str):
        text = v.strip().strip("()[]").strip()
        if not text:
            return ()
        if p.item == "color":
            items = [t for t in _COLOR_SPLIT.split(text) if t]
            out = []
            for t in items:
                rgb = from_hex(t) if t.startswith("#") else None
                if rgb is None:
                    raise ParamError(f"{p.name}: {t!r} is not a colour (write '#rrggbb; #rrggbb; ...')")
                out.append(rgb)
            return tuple(out)
        out = []
        for t in (t for t in _NUMBER_SPLIT.split(text) if t):
            try:
                x = float(t)
            except ValueError:
                raise ParamError(f"{p.name}: {t!r} is not a number (write numbers separated by commas)") from None
            if not math.isfinite(x):
                raise ParamError(f"{p.name}: {t!r} is not a finite number")
            out.append(x)
        return tuple(out)
    if not isinstance(v, (list, tuple)):
        raise ParamError(f"{p.name}: expected a list")
    if p.item == "color":
        out = []
        for c in v:
            t = tuple(float(x) for x in c)
            if len(t) != 3 or not all(math.isfinite(x) and 0 <= x <= 1 for x in t):
                raise ParamError(f"{p.name}: {c!r} is not a colour")
            out.append(t)
        return tuple(out)
    t = tuple(float(x) for x in v)
    if not all(math.isfinite(x) for x in t):
        raise ParamError(f"{p.name}: expected finite numbers")
    return t


def convert(p: Param, v: Any) -> Any:
    """``v`` as a value of the parameter's kind; ParamError (naming the key) when it is not one.
    A typed field is checked by its descriptor, as a style file or ``--set`` is (the studio's
    own rules: server paths are not set from a browser, list text is split here)."""
    if p.descriptor is not None and p.kind != "path":
        from ..styles.base import StyleError
        try:
            if p.kind == "list" and isinstance(v, str):
                v = _text_list(p, v)
            value = p.descriptor.check(v, p.name)
        except (StyleError, TypeError, ValueError) as exc:
            raise ParamError(str(exc) if isinstance(exc, (StyleError, ParamError)) else
                             f"{p.name} = {v!r}: not a {p.kind} value") from None
        return tuple(value) if isinstance(value, list) else value
    try:
        if p.optional and v is None:
            return None
        if p.kind == "bool":
            if isinstance(v, (bool, int)):
                return bool(v)
            raise ParamError(f"{p.name} = {v!r}: expected true or false")
        if p.kind == "int":
            if isinstance(v, bool) or float(v) != int(float(v)):
                raise ParamError(f"{p.name} = {v!r}: expected a whole number")
            return int(min(max(int(float(v)), p.lo), p.hi))
        if p.kind == "float":
            x = float(v)
            if not math.isfinite(x):
                raise ParamError(f"{p.name} = {v!r}: expected a finite number")
            return float(min(max(x, p.lo), p.hi))
        if p.kind == "vector":
            t = tuple(min(max(float(c), p.lo), p.hi) for c in v)
            if len(t) != len(p.value) or not all(math.isfinite(c) for c in t):
                raise ParamError(f"{p.name}: expected {len(p.value)} finite numbers")
            return t
        if p.kind in ("color", "direction"):
            if isinstance(v, str) and p.kind == "color":
                rgb = from_hex(v)
                if rgb is None:
                    raise ParamError(f"{p.name} = {v!r}: not a colour (use #rrggbb)")
                v = rgb
            t = tuple(float(c) for c in v)
            size = len(p.value) if p.value is not None else 3
            if len(t) != size or not all(math.isfinite(c) for c in t):
                raise ParamError(f"{p.name}: expected {size} finite numbers")
            if p.kind == "color":
                return tuple(min(max(c, 0.0), 1.0) for c in t)
            n = math.sqrt(sum(c * c for c in t[:3]))
            if n <= 0:
                raise ParamError(f"{p.name}: a direction cannot be zero")
            return tuple(c / n for c in t)
        if p.kind == "choice":
            if v in p.choices:
                return v
            raise ParamError(f"{p.name} = {v!r}: must be one of {', '.join(map(str, p.choices))}")
        if p.kind == "list":
            return _text_list(p, v)
        if p.kind == "text":
            return str(v)[:500]
        if p.kind == "path":
            if v == p.value:
                return v
            raise ParamError(f"{p.name}: files on the server are set in a style file, not from the browser")
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ParamError):
            raise
        raise ParamError(f"{p.name} = {v!r}: not a {p.kind} value") from None
    raise ParamError(f"{p.name}: cannot be edited here")


def values_of(obj: Any) -> dict[str, Any]:
    """The parameters' current values, JSON-ready; nested groups as nested dicts."""
    out: dict[str, Any] = {}
    for p in params_of(obj):
        value = _jsonable(p.value)
        if "." in p.name:
            head, rest = p.name.split(".", 1)
            out.setdefault(head, {})[rest] = value
        else:
            out[p.name] = value
    return out


def _jsonable(value: Any) -> Any:
    if isinstance(value, (tuple, list)):
        return [_jsonable(v) for v in value]
    return value


def list_text(p: Param) -> str:
    """A list parameter's value as the text its input shows."""
    if p.item == "color":
        return "; ".join(to_hex(c) for c in p.value)
    return ", ".join(f"{float(x):g}" for x in p.value)


# -- conversions the controls need (to_hex, from_hex: toonshade.styles.fields)
def direction_to_angles(d) -> tuple[float, float]:
    """Direction -> (azimuth, elevation) in degrees; azimuth 0 = +Z (towards the viewer), 90 = +X."""
    n = math.sqrt(sum(float(c) * float(c) for c in d[:3])) or 1.0
    x, y, z = (float(c) / n for c in d[:3])
    az = math.degrees(math.atan2(x, z)) % 360.0
    el = math.degrees(math.asin(max(-1.0, min(1.0, y))))
    return az, el


def angles_to_direction(az: float, el: float) -> tuple[float, float, float]:
    a, e = math.radians(az), math.radians(el)
    return (math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a))
