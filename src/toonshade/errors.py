"""The root of toonshade's errors: every error it raises on purpose is a
:class:`ToonshadeError` (the CLI prints it as one line and exits 2). Each
part has its own subclass beside its code: ``mesh.errors.ModelError``,
``gl.errors.ShaderError``, ``styles.StyleError``, ``render.RenderError``,
``camera.CameraError``, ``animation.AnimationError``, ``export.ExportError``."""
from __future__ import annotations


class ToonshadeError(Exception):
    """Base class of every error toonshade raises on purpose."""


__all__ = ["ToonshadeError"]
