"""A Mesh on the GPU: one vertex buffer per attribute, an index buffer, its
materials' colours and textures, and vertex arrays per program.

Attribute names every style's vertex shader may declare (each optional):

=============== ======= ===================================================
``position``    vec3    model space
``normal``      vec3    model space, unit (flat face normals when the mesh has none)
``uv``          vec2    first UV layer (absent: reads (0, 0))
``color``       vec3    vertex colour 0..1 (absent: reads (0, 0, 0); see ``has_color``)
``material_id`` int     index into ``materials`` (vertices are split where
                        faces of different materials meet)
=============== ======= ===================================================

:class:`MeshCache` keeps one :class:`MeshBuffers` per live Mesh object, so a
mesh drawn 1,000 times is uploaded once; it is rebuilt when one of the
mesh's arrays is replaced, and freed after the Mesh is garbage-collected.
Call :meth:`MeshCache.invalidate` after changing an array in place.
"""
from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import moderngl
import numpy as np

from ..mesh.build import flat_arrays
from ..mesh.mesh import Material, Mesh
from .raw import mipmapped_texture
from .resources import on_release

ATTRIBUTES = {"position": "3f", "normal": "3f", "uv": "2f", "color": "3f", "material_id": "1i"}


@dataclass
class VertexData:
    """The arrays as uploaded (vertices split where needed)."""

    position: np.ndarray
    normal: np.ndarray
    uv: np.ndarray | None
    color: np.ndarray | None
    material_id: np.ndarray
    indices: np.ndarray


def vertex_data(mesh: Mesh) -> VertexData:
    """Per-vertex arrays ready for upload: flat normals when the mesh has no
    normals, vertices duplicated where faces of different materials share them."""
    pos, idx = mesh.positions, mesh.indices
    nrm, uv, col = mesh.normals, mesh.uvs, mesh.colors
    mids = mesh.material_ids if mesh.material_ids is not None else np.zeros(len(idx), np.int32)
    if len(idx) and int(idx.max()) >= len(pos):
        from ..mesh.errors import ModelError
        raise ModelError(mesh.name or "<mesh>", "indices", f"vertex index {int(idx.max())} out of range "
                         f"({len(pos)} vertices)")
    if nrm is None:
        flat = flat_arrays(pos, idx, [uv] if uv is not None else [], col)
        pos, nrm, idx, col = flat["positions"], flat["normals"], flat["indices"], flat["colors"]
        uv = flat["uv_layers"][0] if uv is not None else None
        vmat = np.repeat(mids, 3).astype(np.int32)
    elif len(mids) and mids.min() != mids.max():
        corner = idx.reshape(-1).astype(np.int64)
        corner_mat = np.repeat(mids.astype(np.int64), 3)
        span = int(corner_mat.max()) + 1
        uniq, inverse = np.unique(corner * span + corner_mat, return_inverse=True)
        src = uniq // span
        pos, nrm = pos[src], nrm[src]
        uv = uv[src] if uv is not None else None
        col = col[src] if col is not None else None
        vmat = (uniq % span).astype(np.int32)
        idx = inverse.reshape(-1, 3).astype(np.uint32)
    else:
        vmat = np.full(len(pos), int(mids[0]) if len(mids) else 0, dtype=np.int32)
    return VertexData(np.ascontiguousarray(pos, np.float32), np.ascontiguousarray(nrm, np.float32),
                      None if uv is None else np.ascontiguousarray(uv, np.float32),
                      None if col is None else np.ascontiguousarray(col, np.float32),
                      np.ascontiguousarray(vmat), np.ascontiguousarray(idx, np.uint32))


@dataclass(eq=False)
class MeshBuffers:
    """GPU buffers of one mesh. ``vao(program)`` binds the attributes the
    program declares; any it declares that the mesh lacks read 0."""

    ctx: moderngl.Context
    buffers: dict[str, moderngl.Buffer]
    index_buffer: moderngl.Buffer
    index_count: int
    materials: list[Material]
    material_colors: np.ndarray                      # (M, 3) float32, at least one row
    centre: np.ndarray
    radius: float
    bounds: np.ndarray                               # (2, 3) min and max corner, model space
    _vaos: dict[int, moderngl.VertexArray] = field(default_factory=dict)
    _textures: dict[int, moderngl.Texture] = field(default_factory=dict)

    @property
    def has_uv(self) -> bool:
        return "uv" in self.buffers

    @property
    def has_color(self) -> bool:
        return "color" in self.buffers

    def vao(self, program: moderngl.Program) -> moderngl.VertexArray:
        key = program.glo
        vao = self._vaos.get(key)
        if vao is None:
            content = [(self.buffers[name], ATTRIBUTES[name], name) for name in ATTRIBUTES
                       if name in self.buffers and isinstance(program.get(name, None), moderngl.Attribute)]
            vao = self.ctx.vertex_array(program, content, self.index_buffer, index_element_size=4)
            self._vaos[key] = vao
            mesh = weakref.ref(self)                 # freed with the program (gl.resources.release_program)
            on_release(program, lambda prog: (m := mesh()) is not None and m.forget_program(prog))
        return vao

    def draw(self, program: moderngl.Program) -> None:
        """Draw every triangle with ``program`` into the bound framebuffer."""
        if self.index_count:
            self.vao(program).render(moderngl.TRIANGLES, vertices=self.index_count)

    def texture(self, material_index: int) -> moderngl.Texture | None:
        """The base-colour texture of a material (uploaded on first use,
        row 0 of the image at v = 1 as in glTF/OBJ conventions), or None."""
        if not 0 <= material_index < len(self.materials):
            return None
        image = self.materials[material_index].texture
        if image is None:
            return None
        tex = self._textures.get(material_index)
        if tex is None:
            image = np.ascontiguousarray(np.asarray(image, dtype=np.uint8)[::-1])
            if image.ndim == 2:
                image = np.repeat(image[:, :, None], 4, axis=2)
            if image.shape[2] == 3:
                image = np.concatenate([image, np.full(image.shape[:2] + (1,), 255, np.uint8)], axis=2)
            tex = mipmapped_texture(self.ctx, image)
            tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = True
            self._textures[material_index] = tex
        return tex

    def material_colors_texture(self) -> moderngl.Texture:
        """(M x 1) RGBA float texture of the material colours (texel m =
        material m), uploaded on first use, freed with the buffers."""
        tex = self._textures.get(-1)
        if tex is None:
            colors = np.concatenate([self.material_colors, np.ones((len(self.material_colors), 1), np.float32)],
                                    axis=1).astype(np.float32)
            tex = self.ctx.texture((len(colors), 1), 4, colors.tobytes(), dtype="f4")
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._textures[-1] = tex
        return tex

    def forget_program(self, program: moderngl.Program) -> None:
        vao = self._vaos.pop(program.glo, None)
        if vao is not None:
            vao.release()

    def release(self) -> None:
        for vao in self._vaos.values():
            vao.release()
        for tex in self._textures.values():
            tex.release()
        for buf in self.buffers.values():
            buf.release()
        self.index_buffer.release()
        self._vaos.clear()
        self._textures.clear()
        self.buffers.clear()


def _buffer(ctx: moderngl.Context, array: np.ndarray) -> moderngl.Buffer:
    # GL buffers cannot be empty: an empty mesh gets one zero element (never drawn)
    return ctx.buffer(array.tobytes() if array.size else np.zeros(4, np.float32).tobytes())


def upload(ctx: moderngl.Context, mesh: Mesh) -> MeshBuffers:
    data = vertex_data(mesh)
    if not np.isfinite(data.position).all():
        from ..mesh.errors import ModelError
        bad = int(np.flatnonzero(~np.isfinite(data.position).all(axis=1))[0])
        raise ModelError(mesh.name or "<mesh>", f"vertex {bad}", "position is not a finite number")
    buffers = {"position": _buffer(ctx, data.position),
               "normal": _buffer(ctx, data.normal),
               "material_id": _buffer(ctx, data.material_id)}
    if data.uv is not None:
        buffers["uv"] = _buffer(ctx, data.uv)
    if data.color is not None:
        buffers["color"] = _buffer(ctx, data.color)
    indices = data.indices.reshape(-1)
    ibo = ctx.buffer(indices.tobytes() if len(indices) else np.zeros(3, np.uint32).tobytes())
    materials = list(mesh.materials)
    colors = np.array([m.color for m in materials] or [(1.0, 1.0, 1.0)], dtype=np.float32).reshape(-1, 3)
    centre, radius = mesh.bounding_sphere()
    bounds = np.asarray(mesh.bounds(), dtype=np.float64)
    return MeshBuffers(ctx, buffers, ibo, len(indices), materials, colors, np.asarray(centre), float(radius),
                       bounds)


def _fingerprint(mesh: Mesh) -> tuple:
    arrays = (mesh.positions, mesh.indices, mesh.normals, mesh.uvs, mesh.colors, mesh.material_ids)
    return tuple((id(a), None if a is None else a.shape) for a in arrays) + (len(mesh.materials),)


class MeshCache:
    """Mesh object -> MeshBuffers, for one context (use from its thread)."""

    def __init__(self, ctx: moderngl.Context):
        self.ctx = ctx
        self._entries: dict[int, tuple[weakref.ref, tuple, MeshBuffers]] = {}

    def get(self, mesh: Mesh) -> MeshBuffers:
        self.sweep()
        key = id(mesh)
        entry = self._entries.get(key)
        fingerprint = _fingerprint(mesh)
        if entry is not None:
            ref, old, buffers = entry
            if ref() is mesh and old == fingerprint:
                return buffers
            buffers.release()
            del self._entries[key]
        buffers = upload(self.ctx, mesh)
        self._entries[key] = (weakref.ref(mesh), fingerprint, buffers)
        return buffers

    def invalidate(self, mesh: Mesh) -> None:
        entry = self._entries.pop(id(mesh), None)
        if entry is not None:
            entry[2].release()

    def forget_program(self, program: moderngl.Program) -> None:
        for _, _, buffers in self._entries.values():
            buffers.forget_program(program)

    def sweep(self) -> None:
        """Free the buffers of meshes that no longer exist."""
        dead = [k for k, (ref, _, _) in self._entries.items() if ref() is None]
        for k in dead:
            self._entries.pop(k)[2].release()

    def __len__(self) -> int:
        return len(self._entries)

    def release(self) -> None:
        for _, _, buffers in self._entries.values():
            buffers.release()
        self._entries.clear()
