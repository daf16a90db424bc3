"""toonshade: hand-drawn (toon / cel) rendering of 3D models from Python."""
from .errors import ToonshadeError
from .mesh import FORMATS, Material, Mesh, ModelError, load
from .gl.errors import GLUnavailableError, ShaderError
from .image import save_png
from .render import Renderer

__version__ = "0.1.0"

#: the rest of the API, imported on first use (a render, a batch worker, the CLI start without them)
_LAZY = {"save_svg": ("export.svg", "save_svg"), "batch": ("batching", "batch"), "Viewer": ("notebook", "Viewer"),
         "show": ("notebook", "show"), "examples": ("examples", None),
         "load_animation": ("motion", "load_animation"), "Animation": ("motion", "Animation")}

__all__ = ["FORMATS", "GLUnavailableError", "Material", "Mesh", "ModelError", "Renderer", "ShaderError",  # noqa: PLE0604
           "ToonshadeError", "load", "save_png", "__version__", *_LAZY]              # (_LAZY's keys are names)


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'toonshade' has no attribute {name!r}")
    from importlib import import_module
    module, attr = _LAZY[name]
    value = import_module(f".{module}", __name__)
    value = value if attr is None else getattr(value, attr)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
