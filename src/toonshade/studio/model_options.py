"""How the studio loads its model: the Model tab's normals, crease angle and up axis.

They are ``toonshade.load``'s ``normals=``, ``crease_angle=`` and ``up=``, part of
the workspace. Values come from a browser (a control's event, a saved workspace,
browser storage) and are checked here against :data:`~toonshade.mesh.load.NORMALS`,
0..180 degrees and :data:`~toonshade.mesh.orient.UP_AXES`; a value that is not
one of them is refused with a one-line :class:`ModelOptionError`.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from ..errors import ToonshadeError
from ..mesh.load import NORMALS, normals_for
from ..mesh.orient import UP_AXES

#: what a control sends for "not set": the style's normals, the file's up axis
DEFAULT = "default"
MAX_CREASE_ANGLE = 180.0
FIELDS = ("normals", "crease_angle", "up")


class ModelOptionError(ToonshadeError):
    """A normals mode, crease angle or up axis the studio does not take (one line)."""


@dataclass(frozen=True)
class ModelOptions:
    normals: str | None = None          # None: the style's (Style.default_normals, via normals_for)
    crease_angle: float | None = None   # None: load()'s (40 for auto where a file has none, 180 for smooth)
    up: str | None = None               # None: mesh.orient.default_up (the format, else the geometry)

    def with_value(self, name: Any, value: Any) -> "ModelOptions":
        """This with one field changed to a browser's ``value`` (checked)."""
        if name == "normals":
            return replace(self, normals=_normals(value))
        if name == "crease_angle":
            return replace(self, crease_angle=_crease_angle(value))
        if name == "up":
            return replace(self, up=_up(value))
        raise ModelOptionError(f"unknown model option {str(name)[:40]!r} (use one of: {', '.join(FIELDS)})")

    def load_kwargs(self, style: Any) -> dict[str, Any]:
        """``toonshade.load``'s keyword arguments for drawing with ``style`` (None: the
        thesis-protocol user shaders): the normals default as the CLI's do."""
        return {"normals": normals_for(self.normals, style, user_shaders=style is None),
                "crease_angle": self.crease_angle, "up": self.up}

    def to_json(self) -> dict[str, Any]:
        return {"normals": self.normals, "crease_angle": self.crease_angle, "up": self.up}

    @classmethod
    def from_json(cls, data: Any) -> "ModelOptions":
        """A saved workspace's ``model_options`` (absent in older workspaces: the defaults)."""
        if data is None:
            return cls()
        if not isinstance(data, dict):
            raise ModelOptionError(f"'model_options' must be an object, got {type(data).__name__}")
        unknown = sorted(str(k)[:40] for k in data if k not in FIELDS)
        if unknown:
            raise ModelOptionError(f"unknown model option {unknown[0]!r} (use one of: {', '.join(FIELDS)})")
        out = cls()
        for name in FIELDS:
            out = out.with_value(name, data.get(name))
        return out


def _unset(value: Any) -> bool:
    return value is None or value == DEFAULT or value == ""


def _shown(value: Any) -> str:
    """A browser's value for a one-line error: short, and never more than a type name for objects."""
    if isinstance(value, str):
        text = repr(value[:41])
    elif isinstance(value, (int, float)) and not isinstance(value, bool) and abs(value) < 1e30:
        text = repr(value)
    else:                                  # objects, and numbers too long to print (an int past 4300 digits raises)
        text = type(value).__name__
    return text if len(text) <= 40 else text[:37] + "..."


def _one_of(value: Any, choices, what: str) -> str | None:
    if _unset(value):
        return None
    if not isinstance(value, str) or value not in choices:
        raise ModelOptionError(f"{what} {_shown(value)} (use one of: {DEFAULT}, {', '.join(choices)})")
    return value


def _normals(value: Any) -> str | None:
    return _one_of(value, NORMALS, "normals: unknown mode")


def _crease_angle(value: Any) -> float | None:
    if _unset(value):
        return None
    # (NaN fails the comparison; a huge integer is compared without turning it into a float)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= MAX_CREASE_ANGLE:
        raise ModelOptionError(f"crease angle: expected degrees from 0 to {MAX_CREASE_ANGLE:g}, got {_shown(value)}")
    return float(value)


def _up(value: Any) -> str | None:
    return _one_of(value, UP_AXES, "up: unknown axis")
