"""GPU resources one Renderer shares between its pipelines, in bounded caches.

:class:`GPU` holds the context, the shader library, compiled programs,
scratch render targets and a full-screen draw. Programs and targets live in
:class:`LRU` caches with a stated bound (like pygfx's GPU caches): a studio
session that drags sliders for an hour, or a batch over many styles, keeps at
most :data:`PROGRAM_CACHE_SIZE` programs and :data:`TARGET_CACHE_SIZE` scratch
targets; what falls out is ``release()``\\d, and with it what was built on it
(vertex arrays: see :func:`on_release`). A pipeline therefore asks
``gpu.program(...)`` for its programs when it draws (a cache hit is one dict
look-up) rather than keeping them: a kept one may have been released.
"""
from __future__ import annotations

from collections import OrderedDict
from typing import TYPE_CHECKING, Any, Callable, Generic, Hashable, Sequence, TypeVar

if TYPE_CHECKING:                         # pragma: no cover
    import moderngl

    from .meshbuffers import MeshBuffers
    from .program import ShaderLibrary

#: the most compiled programs one Renderer keeps (least recently used go first)
PROGRAM_CACHE_SIZE = 32
#: the most named scratch render targets one Renderer keeps
TARGET_CACHE_SIZE = 16

K = TypeVar("K", bound=Hashable)
V = TypeVar("V")


class LRU(Generic[K, V]):
    """A mapping of at most ``bound`` entries; putting one more drops the least
    recently used, and ``release(value)`` is called for what is dropped."""

    def __init__(self, bound: int, release: Callable[[V], None]):
        if bound < 1:
            raise ValueError("an LRU cache holds at least one entry")
        self.bound = bound
        self._release = release
        self._entries: OrderedDict[K, V] = OrderedDict()

    def get(self, key: K) -> V | None:
        value = self._entries.get(key)
        if value is not None:
            self._entries.move_to_end(key)
        return value

    def put(self, key: K, value: V) -> V:
        old = self._entries.pop(key, None)
        if old is not None and old is not value:
            self._release(old)
        self._entries[key] = value
        while len(self._entries) > self.bound:
            _, dropped = self._entries.popitem(last=False)
            self._release(dropped)
        return value

    def pop(self, key: K) -> V | None:
        return self._entries.pop(key, None)

    def values(self) -> list[V]:
        return list(self._entries.values())

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, key: object) -> bool:
        return key in self._entries

    def clear(self) -> None:
        """Release every entry."""
        entries, self._entries = list(self._entries.values()), OrderedDict()
        for value in entries:
            self._release(value)


def per_context(ctx: "moderngl.Context", key: Hashable, make: Callable[["moderngl.Context"], V]) -> V:
    """The one object of kind ``key`` for ``ctx`` (``make(ctx)`` on first use): helpers
    that draw with a context outside a Renderer (the line engine's depth pass, its ribbons)
    keep their GL objects in the context's own ``extra``, so they live exactly as long as
    the context object (a cache keyed by the context would keep it alive: its values hold it)."""
    extra = ctx.extra if isinstance(ctx.extra, dict) else {}
    ctx.extra = extra
    kept = extra.setdefault("toonshade.per_context", {})
    value = kept.get(key)
    if value is None:
        value = kept[key] = make(ctx)
    return value


def on_release(program: "moderngl.Program", callback: Callable[["moderngl.Program"], None]) -> None:
    """Have ``callback(program)`` run just before :func:`release_program` frees
    ``program``: what was built on it (a vertex array) is freed with it."""
    extra = program.extra if isinstance(program.extra, dict) else {}
    extra.setdefault("on_release", []).append(callback)
    program.extra = extra


def release_program(program: "moderngl.Program") -> None:
    """Free a program and, first, what :func:`on_release` tied to it."""
    extra = program.extra if isinstance(program.extra, dict) else {}
    for callback in extra.pop("on_release", ()):
        callback(program)
    program.release()


class GPU:
    """Resources one Renderer shares between its pipelines: the context, the
    shader library, compiled programs, scratch targets, a full-screen draw."""

    def __init__(self, ctx: "moderngl.Context", library: "ShaderLibrary"):
        self.ctx = ctx
        self.library = library
        self._programs: LRU[Hashable, "moderngl.Program"] = LRU(PROGRAM_CACHE_SIZE, release_program)
        self._scratch: LRU[str, tuple] = LRU(TARGET_CACHE_SIZE, self._release_entry)
        self._empty_vaos: dict[int, Any] = {}
        self.white = ctx.texture((1, 1), 4, b"\xff\xff\xff\xff")

    @property
    def program_count(self) -> int:
        """How many compiled programs are held (at most PROGRAM_CACHE_SIZE)."""
        return len(self._programs)

    def program(self, vertex: str, fragment: str, defines: dict | None = None,
                sources: dict[str, str] | None = None) -> "moderngl.Program":
        """A program composed from library files, compiled once per (files,
        defines, generated sources: ``#include`` names -> text, see
        :mod:`toonshade.gl.params`) and kept while it is among the
        PROGRAM_CACHE_SIZE most recently used."""
        key = (vertex, fragment, tuple(sorted((defines or {}).items())), tuple(sorted((sources or {}).items())))
        prog = self._programs.get(key)
        if prog is None:
            prog = self.library.program(self.ctx, vertex, fragment, defines, sources)
            on_release(prog, self._forget_vao)
            self._programs.put(key, prog)
        return prog

    def _forget_vao(self, program: "moderngl.Program") -> None:
        vao = self._empty_vaos.pop(program.glo, None)
        if vao is not None:
            vao.release()

    def fullscreen(self, program: "moderngl.Program") -> None:
        """Draw one triangle covering the viewport; the vertex shader places
        it from ``gl_VertexID`` (see ``fullscreen.vert.glsl``)."""
        import moderngl
        vao = self._empty_vaos.get(program.glo)
        if vao is None:
            vao = self.ctx.vertex_array(program, [])
            self._empty_vaos[program.glo] = vao
            if not any(cb == self._forget_vao for cb in (program.extra or {}).get("on_release", ())):
                on_release(program, self._forget_vao)
        vao.render(moderngl.TRIANGLES, vertices=3)

    def scratch(self, name: str, size: tuple[int, int], components: int = 4, dtype: str = "f1",
                depth: bool = False, filter_linear: bool = False):
        """A named (texture, depth texture or None, framebuffer), kept between
        frames (among the TARGET_CACHE_SIZE most recently used) and
        reallocated when the size or format changes."""
        import moderngl
        entry = self._scratch.get(name)
        spec = (tuple(size), components, dtype, depth, filter_linear)
        if entry is not None and entry[0] == spec:
            return entry[1]
        tex = self.ctx.texture(size, components, dtype=dtype)
        f = moderngl.LINEAR if filter_linear else moderngl.NEAREST
        tex.filter = (f, f)
        tex.repeat_x = tex.repeat_y = False
        dep = self.ctx.depth_texture(size) if depth else None
        fbo = self.ctx.framebuffer(color_attachments=[tex], depth_attachment=dep)
        self._scratch.put(name, (spec, (tex, dep, fbo)))
        return tex, dep, fbo

    def gbuffer(self, name: str, size: tuple[int, int], formats: Sequence[tuple[int, str]], depth: bool = True):
        """A named multiple-render-target framebuffer: one texture per
        (components, dtype) in ``formats`` (e.g. ``[(4, "f1"), (1, "f2")]``),
        nearest filtering, clamped; plus a depth texture. Returns (textures,
        depth texture or None, framebuffer); kept and resized like scratch().
        In GLSL write ``layout(location = i) out ...`` for texture i."""
        import moderngl
        key = f"gbuffer:{name}"
        spec = (tuple(size), tuple((int(c), str(d)) for c, d in formats), depth)
        entry = self._scratch.get(key)
        if entry is not None and entry[0] == spec:
            return entry[1]
        textures = []
        for components, dtype in spec[1]:
            tex = self.ctx.texture(size, components, dtype=dtype)
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            tex.repeat_x = tex.repeat_y = False
            textures.append(tex)
        dep = self.ctx.depth_texture(size) if depth else None
        if dep is not None:
            dep.repeat_x = dep.repeat_y = False
        fbo = self.ctx.framebuffer(color_attachments=textures, depth_attachment=dep)
        self._scratch.put(key, (spec, (textures, dep, fbo)))
        return textures, dep, fbo

    @staticmethod
    def _release_entry(entry) -> None:
        for obj in reversed(entry[1]):                   # the framebuffer before its attachments
            for item in (obj if isinstance(obj, list) else [obj]):
                if item is not None:
                    item.release()

    def material_colors(self, mesh: "MeshBuffers"):
        """(M x 1) RGBA float texture of a mesh's material colours."""
        return mesh.material_colors_texture()

    def release(self) -> None:
        self._programs.clear()
        for vao in self._empty_vaos.values():
            vao.release()
        self._empty_vaos.clear()
        self._scratch.clear()
        self.white.release()


__all__ = ["GPU", "LRU", "PROGRAM_CACHE_SIZE", "TARGET_CACHE_SIZE", "on_release", "release_program"]
