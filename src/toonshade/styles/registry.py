"""The style registry: name -> Style, and resolving names, Styles and files.

Styles register themselves (``register(MyStyle())``), the shipped presets are
TOML files (:mod:`toonshade.styles.toml`), and a style in another package
registers through an entry point in the group :data:`ENTRY_POINT_GROUP`::

    [project.entry-points."toonshade.styles"]
    watercolour = "my_package.styles:Watercolour"

The object it names is a :class:`Style` instance, a Style subclass (made with
its defaults) or a callable returning a Style or a list of them; they are
registered after the built-in styles and presets, under their ``name``.
"""
from __future__ import annotations

import copy
from pathlib import Path
from typing import Callable

from .base import Style, StyleError
from .fields import kind_of

#: name -> Style with its default parameters (resolve_style returns copies)
STYLES: dict[str, Style] = {}

#: file suffix (e.g. '.toml') -> loader(path) -> Style; style-file formats register here
FILE_LOADERS: dict[str, Callable[[Path], Style]] = {}


def register(style: Style, name: str | None = None) -> Style:
    """Add (or replace) a preset."""
    if not isinstance(style, Style):
        raise TypeError(f"register() takes a Style instance, not {type(style).__name__}")
    STYLES[name or style.name] = style
    return style


#: the entry-point group other packages register their styles in
ENTRY_POINT_GROUP = "toonshade.styles"


def register_entry_points() -> list[str]:
    """Register the styles other packages declare in :data:`ENTRY_POINT_GROUP`;
    returns their names. A plug-in that fails to load is a warning naming it,
    never an error of toonshade's own commands."""
    import warnings
    from importlib.metadata import entry_points
    added: list[str] = []
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        try:
            obj = ep.load()
            if isinstance(obj, type) and issubclass(obj, Style):
                made = obj()
            elif isinstance(obj, Style):
                made = obj
            elif callable(obj):
                made = obj()
            else:
                raise TypeError(f"{type(obj).__name__} is not a Style")
            for style in made if isinstance(made, (list, tuple)) else [made]:
                if not isinstance(style, Style):
                    raise TypeError(f"{type(style).__name__} is not a Style")
                register(style)
                added.append(style.name)
        except Exception as exc:            # a broken plug-in must not break toonshade
            warnings.warn(f"style plug-in {ep.name} ({ep.value}) not loaded: {type(exc).__name__}: {exc}",
                          stacklevel=2)
    return added


def names() -> list[str]:
    return list(STYLES)


def resolve_style(style: "str | Style | Path") -> Style:
    """A fresh Style from a preset name, a Style (returned as a copy) or a
    style file whose suffix has a loader in FILE_LOADERS."""
    if isinstance(style, Style):
        return copy.deepcopy(style)
    if isinstance(style, (str, Path)):
        key = str(style)
        if key in STYLES:
            return copy.deepcopy(STYLES[key])
        path = Path(key)
        loader = FILE_LOADERS.get(path.suffix.lower())
        if loader is not None:
            if not path.is_file():
                raise StyleError(f"{path}: no such style file")
            return loader(path)
        known = ", ".join(STYLES)
        if path.suffix:
            formats = ", ".join(FILE_LOADERS) or "none yet"
            raise StyleError(f"{key}: not a style file toonshade reads (style files: {formats}; presets: {known})")
        raise StyleError(f"unknown style {key!r} (presets: {known})")
    raise TypeError(f"style must be a name, a path or a Style, not {type(style).__name__}")


_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"0", "false", "no", "off"}


def _parse_like(current, text: str, key: str):
    """Parse ``text`` as a value of the same kind as ``current`` (for a field
    declared without a descriptor; typed fields parse with theirs)."""
    from .base import parse_color
    text = text.strip()
    try:
        if isinstance(current, bool):
            low = text.lower()
            if low in _TRUE | _FALSE:
                return low in _TRUE
            raise ValueError
        if isinstance(current, int):
            return int(text)
        if isinstance(current, float):
            return float(text)
        if isinstance(current, tuple) or current is None and ("," in text or text.startswith("#")):
            if text.startswith("#"):
                return parse_color(text, key)
            values = tuple(float(v) for v in text.strip("()[] ").split(","))
            if isinstance(current, tuple) and len(values) != len(current):
                raise ValueError
            return values
        if current is None and text.lower() in ("none", "model"):
            return None
        return text
    except ValueError:
        kind = "true/false" if isinstance(current, bool) else type(current).__name__
        if isinstance(current, tuple):
            kind = f"{len(current)} comma-separated numbers"
        raise StyleError(f"--set {key}={text}: not a valid value (expected {kind})") from None


def parameter_keys(style) -> list[str]:
    """Every key ``--set`` takes for ``style``: its parameters, dotted into
    nested dataclass parameters (``lines.width``)."""
    import dataclasses
    keys = []
    for f in dataclasses.fields(style):
        value = getattr(style, f.name)
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            keys += [f"{f.name}.{k}" for k in parameter_keys(value)]
        else:
            keys.append(f.name)
    return keys


def _no_parameter(style: Style, key: str) -> str:
    """The one line for a ``--set`` key the style lacks: the nearest keys it has."""
    import difflib
    keys = parameter_keys(style)
    tail = key.rsplit(".", 1)[-1]

    def score(k: str) -> float:                    # the whole key, or its last name alone ('widht': lines.width)
        return max(difflib.SequenceMatcher(None, key, k).ratio(),
                   difflib.SequenceMatcher(None, tail, k.rsplit(".", 1)[-1]).ratio())
    scored = sorted(((score(k), k) for k in keys), key=lambda sk: (-sk[0], sk[1]))
    near = [k for sc, k in scored[:3] if sc >= 0.75]
    hint = f"did you mean {' or '.join(repr(k) for k in near)}? " if near else ""
    return (f"--set {key}: style {style.name!r} has no parameter {key!r} ({hint}"
            f"`toonshade styles --show {style.name}` lists its {len(keys)} parameters)")


def apply_overrides(style: Style, settings) -> Style:
    """Apply ``key=value`` strings (``--set``): ``key`` names a parameter of
    the style, dotted for nested dataclass parameters (``lines.width=3``)."""
    import dataclasses
    for item in settings or ():
        key, sep, text = str(item).partition("=")
        key = key.strip()
        if not sep or not key:
            raise StyleError(f"--set {item!r}: expected key=value")
        path = key.split(".")
        chain = [style]
        for part in path[:-1]:
            parent = chain[-1]
            if not dataclasses.is_dataclass(parent) or part not in {f.name for f in dataclasses.fields(parent)}:
                raise StyleError(_no_parameter(style, key))
            chain.append(getattr(parent, part))
        leaf = chain[-1]
        by_name = {f.name: f for f in dataclasses.fields(leaf)} if dataclasses.is_dataclass(leaf) else {}
        if path[-1] not in by_name:
            raise StyleError(_no_parameter(style, key))
        kind = kind_of(by_name[path[-1]])
        if kind is not None:
            value = kind.parse(text, key)
        else:
            value = _parse_like(getattr(leaf, path[-1]), text, key)
        for obj, part in zip(reversed(chain), reversed(path)):
            value = dataclasses.replace(obj, **{part: value})
        style = value
    return style
