"""Style parameters as form fields, generic over a dataclass's fields.

The Style tab is built from :func:`params_of`: every field of a style's
dataclass becomes a slider, switch, colour picker, light-direction control or
choice, so richer styles appear in the studio without studio code. A field may
steer its control through ``dataclasses.field(metadata=...)`` keys ``min``,
``max``, ``step``, ``label``, ``choices``, ``kind`` and ``help``.
"""
from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass
from typing import Any

@dataclass
class SceneOptions:
    """What the editor's shaders are drawn with besides themselves (they set their own colours and light)."""

    background: tuple[float, float, float] = dataclasses.field(
        default=(0xEE / 255, 0xEE / 255, 0xFA / 255), metadata={"label": "Background"})


@dataclass
class Param:
    name: str
    label: str
    kind: str                      # float | int | bool | color | direction | choice | text
    value: Any
    min: float = 0.0
    max: float = 1.0
    step: float = 0.01
    choices: tuple = ()
    help: str = ""


def _kind(name: str, value: Any, hint: Any, meta: dict) -> str:
    if "kind" in meta:
        return meta["kind"]
    if meta.get("choices"):
        return "choice"
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "float"
    if isinstance(value, (tuple, list)) and len(value) in (3, 4) and all(isinstance(v, (int, float)) for v in value):
        lowered = name.lower()
        if "colo" in lowered or "tint" in lowered or "ink" in lowered or lowered in {"background", "paper"}:
            return "color"
        if "light" in lowered or "dir" in lowered:
            return "direction"
    if isinstance(value, (tuple, list)) and value and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                          for v in value):
        return "vector"
    if isinstance(value, str):
        return "text"
    return "unsupported"


def params_of(obj: Any) -> list[Param]:
    """The editable parameters of a dataclass instance, in field order."""
    if not dataclasses.is_dataclass(obj):
        return []
    try:
        hints = typing.get_type_hints(type(obj))
    except Exception:                     # noqa: BLE001 - forward references we cannot resolve
        hints = {}
    out: list[Param] = []
    for f in dataclasses.fields(obj):
        if f.name.startswith("_") or not f.init:
            continue
        value = getattr(obj, f.name)
        meta = dict(f.metadata)
        kind = _kind(f.name, value, hints.get(f.name), meta)
        if kind == "unsupported":
            continue
        label = meta.get("label") or f.name.replace("_", " ").capitalize()
        p = Param(f.name, label, kind, value, help=meta.get("help") or meta.get("doc", ""),
                  choices=tuple(meta.get("choices", ())))
        if kind == "vector":
            reach = max([1.0] + [2 * abs(float(v)) for v in value])
            p.min = float(meta.get("min", 0.0 if all(0 <= v <= 1 for v in value) else -reach))
            p.max = float(meta.get("max", 1.0 if all(0 <= v <= 1 for v in value) else reach))
            p.step = float(meta.get("step", (p.max - p.min) / 200))
        if kind in ("float", "int"):
            default = float(value)
            p.min = float(meta.get("min", 0.0 if default >= 0 else -2 * abs(default)))
            p.max = float(meta.get("max", 1.0 if 0.0 <= default <= 1.0 else max(1.0, 2 * abs(default))))
            p.step = float(meta.get("step", 1 if kind == "int" else (p.max - p.min) / 200))
        out.append(p)
    return out


def with_params(obj: Any, values: dict[str, Any]) -> Any:
    """A copy of the dataclass ``obj`` with ``values`` (checked, converted) applied.

    Unknown names and values of the wrong kind are ignored: saved workspaces
    (and a browser's local storage) are untrusted and may come from an older style.
    """
    if not dataclasses.is_dataclass(obj):
        return obj
    changes: dict[str, Any] = {}
    for p in params_of(obj):
        if p.name not in values:
            continue
        v = coerce(p, values[p.name])
        if v is not None:
            changes[p.name] = v
    return dataclasses.replace(obj, **changes) if changes else obj


def coerce(p: Param, v: Any) -> Any:
    """``v`` as a value of the parameter's kind, or None when it is not one."""
    try:
        if p.kind == "bool":
            return bool(v) if isinstance(v, (bool, int)) else None
        if p.kind == "int":
            return int(min(max(int(v), p.min), p.max))
        if p.kind == "float":
            x = float(v)
            return float(min(max(x, p.min), p.max)) if math.isfinite(x) else None
        if p.kind == "vector":
            t = tuple(min(max(float(c), p.min), p.max) for c in v)
            return t if len(t) == len(p.value) and all(math.isfinite(c) for c in t) else None
        if p.kind in ("color", "direction"):
            t = tuple(float(c) for c in v)
            if len(t) != len(p.value) or not all(math.isfinite(c) for c in t):
                return None
            if p.kind == "color":
                return tuple(min(max(c, 0.0), 1.0) for c in t)
            n = math.sqrt(sum(c * c for c in t[:3]))
            return tuple(c / n for c in t) if n > 0 else None
        if p.kind == "choice":
            return v if v in p.choices else None
        if p.kind == "text":
            return str(v)[:500]
    except (TypeError, ValueError):
        return None
    return None


def values_of(obj: Any) -> dict[str, Any]:
    """The parameters' current values, JSON-ready."""
    return {p.name: (list(p.value) if isinstance(p.value, tuple) else p.value) for p in params_of(obj)}


# -- conversions the controls need
def to_hex(rgb) -> str:
    return "#" + "".join(f"{int(round(min(max(c, 0.0), 1.0) * 255)):02x}" for c in rgb[:3])


def from_hex(text: str) -> tuple[float, float, float] | None:
    text = (text or "").strip().lstrip("#")
    if len(text) == 3:
        text = "".join(c * 2 for c in text)
    if len(text) < 6:
        return None
    try:
        return tuple(int(text[i:i + 2], 16) / 255 for i in (0, 2, 4))
    except ValueError:
        return None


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
