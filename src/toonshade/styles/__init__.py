"""Styles: how a mesh is drawn. See :mod:`toonshade.styles.base` for how to add one."""
from .base import GPU, Pipeline, Scene, Style, StyleError, Target, bind_base_color, parse_color, parse_vector
from .diffuse import Diffuse
from .presets import FILE_LOADERS, STYLES, names, register, resolve_style
from .thesis import Thesis

register(Thesis())
register(Diffuse())

__all__ = ["Diffuse", "FILE_LOADERS", "GPU", "Pipeline", "STYLES", "Scene", "Style", "StyleError", "Target",
           "Thesis", "bind_base_color", "names", "parse_color", "parse_vector", "register", "resolve_style"]
