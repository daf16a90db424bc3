"""The GL layer: headless context, GLSL dialect, programs, mesh buffers, shader errors."""
from .context import create_context, current, describe, max_size
from .errors import GLUnavailableError, ShaderError

__all__ = ["GLUnavailableError", "ShaderError", "create_context", "current", "describe", "max_size"]
