"""toonshade: hand-drawn (toon / cel) rendering of 3D models from Python."""
from .errors import ToonshadeError
from .mesh import FORMATS, Material, Mesh, ModelError, load
from .gl.errors import GLUnavailableError, ShaderError
from .image import save_png
from .export.svg import save_svg
from .render import Renderer
from . import examples
from .batching import batch
from .notebook import Viewer, show

__version__ = "0.1.0"

__all__ = ["batch", "FORMATS", "GLUnavailableError", "Material", "Mesh", "ModelError", "Renderer", "ShaderError", "ToonshadeError", "Viewer",
           "examples", "load", "save_png", "save_svg", "show", "__version__"]
