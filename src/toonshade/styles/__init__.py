"""Styles: how a mesh is drawn. See :mod:`toonshade.styles.base` for how to add one."""
from .base import GPU, Pipeline, Scene, Style, StyleError, Target, bind_base_color, parse_color, parse_vector
from .diffuse import Diffuse
from .registry import (ENTRY_POINT_GROUP, FILE_LOADERS, STYLES, apply_overrides, names, register,
                       register_entry_points, resolve_style)
from .thesis import THESIS_LIGHT, Thesis

register(Thesis())
register(Diffuse())

from .toml import register_presets, style_class  # noqa: E402  (after the built-ins: files may name them as base)
from .toon import Toon  # noqa: E402

#: the thesis's figures as its shipped shader drew them (MVP-transformed normals, light (6, 4, -7))
register(style_class(Thesis, "thesis-original",
                     "the thesis's shipped shader as it was: normals through the MVP matrix, "
                     "light (6, 4, -7) untransformed; redraws its figures")(
    original_normals=True, light=THESIS_LIGHT))

register_presets()
register_entry_points()              # styles of other packages, after toonshade's own

__all__ = ["Diffuse", "ENTRY_POINT_GROUP", "FILE_LOADERS", "GPU", "Pipeline", "STYLES", "Scene", "Style", "StyleError", "Target",
           "Thesis", "Toon", "apply_overrides", "bind_base_color", "names", "parse_color", "parse_vector", "register", "register_entry_points",
           "resolve_style"]
