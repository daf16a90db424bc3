"""toonshade: hand-drawn (toon / cel) rendering of 3D models from Python."""
from .mesh import FORMATS, Material, Mesh, ModelError, ToonshadeError, load

__version__ = "0.1.0"

__all__ = ["FORMATS", "Material", "Mesh", "ModelError", "ToonshadeError", "load", "__version__"]
