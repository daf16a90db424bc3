"""Styles: how a mesh is drawn. See :mod:`toonshade.styles.base` for how to add one."""
from .base import GPU, Pipeline, Scene, Style, StyleError, Target, bind_base_color, parse_color, parse_vector
from .diffuse import Diffuse
from .presets import FILE_LOADERS, STYLES, apply_overrides, names, register, resolve_style
from .thesis import THESIS_LIGHT, Thesis

register(Thesis())
register(Diffuse())
#: the thesis's figures as its shipped shader drew them (MVP-transformed normals, light (6, 4, -7))
register(Thesis(original_normals=True, light=THESIS_LIGHT), "thesis-original")

from .toml import register_presets  # noqa: E402  (after the built-ins: files may name them as base)
from .toon import Toon  # noqa: E402

register_presets()

__all__ = ["Diffuse", "FILE_LOADERS", "GPU", "Pipeline", "STYLES", "Scene", "Style", "StyleError", "Target",
           "Thesis", "Toon", "apply_overrides", "bind_base_color", "names", "parse_color", "parse_vector", "register", "resolve_style"]
