"""GL entry points moderngl has no call for, loaded from the context's own
loader (as moderngl loads its own), kept per context; None where a backend
cannot give them (callers then do without, or the slower moderngl way)."""
from __future__ import annotations

import ctypes
import weakref

import moderngl

_KEPT: "weakref.WeakKeyDictionary[moderngl.Context, dict]" = weakref.WeakKeyDictionary()


def gl_function(ctx: moderngl.Context, name: str, *argtypes):
    """The GL function ``name`` (returning nothing, taking ``argtypes``) of
    ``ctx``, or None."""
    kept = _KEPT.setdefault(ctx, {})
    if name not in kept:
        fn = None
        try:
            addr = ctx.mglo._context.load(name)
            if addr:
                fn = ctypes.CFUNCTYPE(None, *argtypes)(addr)
        except Exception:                  # another backend: no such loader
            fn = None
        kept[name] = fn
    return kept[name]


GL_TEXTURE_2D, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE = 0x0DE1, 0x8058, 0x1908, 0x1401


def box_halve(image):
    """An (h, w, c) uint8 image at half size (floor, at least 1x1): each
    texel the rounded mean of its 2x2 block (a row or column left over at an
    odd size is left out; a side of 1 stays 1)."""
    import numpy as np
    h, w = image.shape[:2]
    if h > 1:
        rows = image[:h // 2 * 2].astype(np.uint16)
        image = rows[0::2] + rows[1::2]
        div = 2
    else:
        image, div = image.astype(np.uint16), 1
    if w > 1:
        image = image[:, :w // 2 * 2]
        image = image[:, 0::2] + image[:, 1::2]
        div *= 2
    return ((image + div // 2) // div).astype(np.uint8)


def mipmapped_texture(ctx: moderngl.Context, image) -> moderngl.Texture:
    """An RGBA8 texture of ``image`` ((h, w, 4) uint8, rows as GL stores them)
    with its whole mipmap chain, each level the box-filtered half of the one
    above, made here and uploaded with glTexImage2D: llvmpipe's
    glGenerateMipmap compiles a blit shader on first use, which costs a cold
    command more than the whole chain made on the CPU (bench/render.py's cold
    figures). Where the function cannot be had, moderngl's build_mipmaps."""
    import numpy as np
    h, w = image.shape[:2]
    tex = ctx.texture((w, h), 4, np.ascontiguousarray(image).tobytes())
    upload = gl_function(ctx, "glTexImage2D", ctypes.c_uint, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                         ctypes.c_int, ctypes.c_int, ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p)
    if upload is None:
        tex.build_mipmaps()
        return tex
    tex.use(ctx.default_texture_unit)        # the unit moderngl itself binds to when it writes: no caller's
    ctx.error                                # (reads and clears an error left by earlier work: only ours counts)
    level = image
    k = 0
    while level.shape[0] > 1 or level.shape[1] > 1:
        level = np.ascontiguousarray(box_halve(level))
        k += 1
        upload(GL_TEXTURE_2D, k, GL_RGBA8, level.shape[1], level.shape[0], 0, GL_RGBA, GL_UNSIGNED_BYTE,
               level.ctypes.data)
    if ctx.error != "GL_NO_ERROR":         # (the error is read and cleared)
        tex.build_mipmaps()
    return tex
