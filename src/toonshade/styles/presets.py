"""The style registry: name -> Style, and resolving names, Styles and files."""
from __future__ import annotations

import copy
from pathlib import Path
from typing import Callable

from .base import Style, StyleError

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
