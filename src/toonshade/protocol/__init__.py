"""User shaders in the thesis's protocol (three passes, three.js r73 dialect)."""
from .passes import (FRAGMENT_PREFIX, VERTEX_PREFIX, ProtocolRunner, compile_user_program, default_shaders,
                     plane_mesh, plane_matrices)
from .style import ProtocolPipeline, ProtocolStyle

__all__ = ["FRAGMENT_PREFIX", "VERTEX_PREFIX", "ProtocolPipeline", "ProtocolRunner", "ProtocolStyle", "compile_user_program", "default_shaders",
           "plane_mesh", "plane_matrices"]
