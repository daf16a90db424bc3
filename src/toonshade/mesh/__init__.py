"""Meshes and the readers that produce them."""
from .errors import ModelError, ToonshadeError
from .load import FORMATS, load
from .mesh import Material, Mesh

__all__ = ["FORMATS", "Material", "Mesh", "ModelError", "ToonshadeError", "load"]
