"""A depth pass of the line engine's own, reading a depth buffer back, and
:func:`flush` (start the rasteriser on what was drawn, without waiting).

The toon pipeline's geometry pass already has the depth the visibility test
needs (read it with :func:`read_depth`); :class:`DepthPass` draws one for
callers that have none (``Renderer.strokes``, benchmarks, tests): the mesh's
triangles with back faces culled, as the toon pipeline draws them.
"""
from __future__ import annotations

import weakref

import moderngl
import numpy as np

from ..gl import state as gl_state
from ..gl.program import ShaderLibrary, write_matrix
from ..gl.raw import gl_function
from .ribbons import GLSL


def read_depth(fbo: moderngl.Framebuffer, viewport: tuple[int, int, int, int] | None = None,
               dtype: str = "f4"):
    """``(depth (h, w), origin (x, y))``: the window depth of ``fbo`` (rows
    bottom first), all of it or the ``viewport`` (x, y, w, h) box, ``origin``
    being that box's first pixel (for :func:`visibility.classify`). ``dtype``
    "f4": float32 0..1; "u4": uint32 0..2^32-1, as the depth buffer holds it
    (read twice as fast on llvmpipe, no conversion per pixel; ``classify``
    converts only the texels it samples)."""
    if viewport is None:
        viewport = (0, 0, *fbo.size)
    x, y, w, h = (int(v) for v in viewport)
    data = fbo.read(viewport=(x, y, w, h), attachment=-1, dtype=dtype, components=1)
    return np.frombuffer(data, np.uint32 if dtype == "u4" else np.float32).reshape(h, w), (x, y)


def flush(ctx: moderngl.Context) -> None:
    """``glFlush``: start the rasteriser on what was drawn so far and return
    at once, so that Python works while it draws (moderngl has no call for
    it; binding another framebuffer does not do it: Mesa applies a binding
    at the next draw). A no-op where the function cannot be had."""
    fn = gl_function(ctx, "glFlush")
    if fn is not None:
        fn()


class DepthPass:
    """Draws a mesh's depth into a framebuffer of its own and reads it back."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self.prog = ShaderLibrary([GLSL]).program(ctx, "depth.vert.glsl", "depth.frag.glsl")
        self._meshes: dict[int, tuple] = {}          # id(mesh) -> (ref, key, vbo, ibo, vao, count)
        self._fbo: tuple | None = None               # (size, colour rb, depth rb, fbo)

    def _vao(self, mesh):
        if hasattr(mesh, "vao") and hasattr(mesh, "index_count"):     # a MeshBuffers
            return mesh.vao(self.prog), mesh.index_count
        for k in [k for k, v in self._meshes.items() if v[0]() is None]:
            self._free(self._meshes.pop(k))
        key = (id(mesh.positions), mesh.positions.shape, id(mesh.indices), mesh.indices.shape)
        entry = self._meshes.get(id(mesh))
        if entry is None or entry[0]() is not mesh or entry[1] != key:
            if entry is not None:
                self._free(entry)
            pos = np.ascontiguousarray(mesh.positions, np.float32)
            idx = np.ascontiguousarray(mesh.indices, np.uint32).reshape(-1)
            vbo = self.ctx.buffer(pos.tobytes() or bytes(12))
            ibo = self.ctx.buffer(idx.tobytes() or bytes(12))
            vao = self.ctx.vertex_array(self.prog, [(vbo, "3f", "position")], ibo, index_element_size=4)
            entry = (weakref.ref(mesh), key, vbo, ibo, vao, len(idx))
            self._meshes[id(mesh)] = entry
        return entry[4], entry[5]

    def render(self, mesh, mvp: np.ndarray, size: tuple[int, int], cull: bool = True) -> np.ndarray:
        """The window depth (h, w) float32, rows bottom first, of ``mesh`` (a
        Mesh or a MeshBuffers) under ``mvp`` at ``size`` (target pixels)."""
        size = (int(size[0]), int(size[1]))
        if self._fbo is None or self._fbo[0] != size:
            if self._fbo is not None:
                for obj in self._fbo[1:][::-1]:
                    obj.release()
            color = self.ctx.renderbuffer(size, 1)
            depth = self.ctx.depth_renderbuffer(size)
            self._fbo = (size, color, depth, self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth))
        fbo = self._fbo[3]
        ctx = self.ctx
        fbo.use()
        fbo.viewport = (0, 0, *size)
        fbo.clear(depth=1.0)
        gl_state.solid(ctx, "<", cull=cull)
        try:
            write_matrix(self.prog, "uMVP", mvp)
            vao, count = self._vao(mesh)
            if count:
                vao.render(moderngl.TRIANGLES, vertices=count)
        finally:
            gl_state.flat(ctx)
        return read_depth(fbo)[0]

    @staticmethod
    def _free(entry) -> None:
        for obj in entry[4], entry[3], entry[2]:
            obj.release()

    def release(self) -> None:
        for entry in self._meshes.values():
            self._free(entry)
        self._meshes.clear()
        if self._fbo is not None:
            for obj in self._fbo[1:][::-1]:
                obj.release()
            self._fbo = None
        self.prog.release()
