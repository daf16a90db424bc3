"""gl/raw.py: a texture's mipmap chain made on the CPU and uploaded level by level."""
import ctypes

import numpy as np
import pytest

from toonshade.gl.context import current
from toonshade.gl.raw import box_halve, gl_function, mipmapped_texture


def test_box_halve_rounds_and_keeps_sides_of_one():
    img = np.array([[[0], [1], [9]], [[2], [3], [9]], [[9], [9], [9]]], np.uint8)    # 3x3: the odd row, column out
    assert box_halve(img).tolist() == [[[2]]]                                       # (0+1+2+3+2)//4
    assert box_halve(np.full((1, 4, 4), 7, np.uint8)).shape == (1, 2, 4)
    assert box_halve(np.full((5, 1, 4), 7, np.uint8)).shape == (2, 1, 4)


def _levels(ctx, tex, size):
    get = gl_function(ctx, "glGetTexImage", ctypes.c_uint, ctypes.c_int, ctypes.c_uint, ctypes.c_uint,
                      ctypes.c_void_p)
    if get is None:
        pytest.skip("this GL backend gives no glGetTexImage")
    out, (w, h), k = [], size, 0
    while True:
        buf = np.zeros((h, w, 4), np.uint8)
        tex.use(ctx.default_texture_unit)
        get(0x0DE1, k, 0x1908, 0x1401, buf.ctypes.data)
        out.append(buf)
        if w == 1 and h == 1:
            return out
        w, h, k = max(1, w // 2), max(1, h // 2), k + 1


def test_mipmapped_texture_chain_and_bindings(renderer):
    """Every level down to 1x1 is there and is the box-filtered half of the one above, as
    moderngl's build_mipmaps makes it (within rounding), though an earlier GL error was pending;
    the texture the caller had on unit 0 stays there."""
    ctx = renderer.ctx
    with current(ctx):                  # (the session's tests share contexts: make this one current)
        rng = np.random.default_rng(2)
        img = rng.integers(0, 256, (48, 80, 4), dtype=np.uint8)
        keep = ctx.texture((1, 1), 4, bytes([1, 2, 3, 4]))
        keep.use(0)
        enable = gl_function(ctx, "glEnable", ctypes.c_uint)
        if enable is not None:
            enable(0xFFFF)                          # an error left by earlier work (GL_INVALID_ENUM): not ours
        tex = mipmapped_texture(ctx, img)
        assert ctx.error == "GL_NO_ERROR"
        levels = _levels(ctx, tex, (80, 48))
        assert len(levels) == 7 and levels[-1].shape == (1, 1, 4)
        want = img
        for k, got in enumerate(levels):
            assert np.array_equal(got, want), k
            want = box_halve(want)
        ref = ctx.texture((80, 48), 4, img.tobytes())
        ref.build_mipmaps()
        for k in range(1, 4):
            theirs = np.frombuffer(ref.read(level=k), np.uint8).reshape(levels[k].shape)
            assert np.abs(theirs.astype(int) - levels[k]).max() <= 2, k
        # unit 0 still samples the caller's texture: read it back through a program
        prog = ctx.program(vertex_shader="#version 330\nvoid main(){gl_Position=vec4(0,0,0,1);gl_PointSize=1.0;}",
                           fragment_shader="#version 330\nuniform sampler2D t;out vec4 c;"
                                           "void main(){c=texture(t,vec2(0.5));}")
        fbo = ctx.simple_framebuffer((1, 1))
        fbo.use()
        prog["t"] = 0
        vao = ctx.vertex_array(prog, [])
        vao.render(mode=0, vertices=1)
        assert list(fbo.read(components=4)) == [1, 2, 3, 4]
        # and the chain is in use: the 1x1 level is what a sampler reads at that level of detail
        import moderngl
        lod = ctx.program(vertex_shader="#version 330\nvoid main(){gl_Position=vec4(0,0,0,1);gl_PointSize=1.0;}",
                          fragment_shader="#version 330\nuniform sampler2D t;out vec4 c;"
                                          "void main(){c=textureLod(t,vec2(0.5),6.0);}")
        tex.filter = (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST)
        tex.use(1)
        lod["t"] = 1
        lvao = ctx.vertex_array(lod, [])
        lvao.render(mode=0, vertices=1)
        assert list(fbo.read(components=4)) == levels[6][0, 0].tolist()
        lvao.release()
        lod.release()
        for obj in (vao, fbo, prog, ref, tex, keep):
            obj.release()
