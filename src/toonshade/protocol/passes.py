"""The thesis application's shader protocol (thesis.md, "The user shader
protocol of the original").

One vertex and one fragment shader, GLSL ES 1.00 as three.js r73's
``ShaderMaterial`` sees it, serve three passes:

1. ``pass = 1``: the model into an RGBA8 target the size of the output
   (linear filtering, clamp to edge), cleared to the background;
2. ``pass = 2``: the same into a second target;
3. ``pass = 3``: a plane of the output's size (uv 0..1 across it) seen by an
   orthographic camera (left/right = -w/2, w/2, top/bottom = h/2, -h/2, near 1,
   far 10000, at z = 1), onto the output; ``tNormal`` is pass 1's image,
   ``tToon`` pass 2's.

Uniforms: ``pass`` (int), ``tNormal``/``tToon`` (sampler2D; in passes 1 and
2 a 1x1 transparent black dummy), ``aspect`` (vec2, target size in pixels),
and three.js's built-ins (:data:`VERTEX_PREFIX`, :data:`FRAGMENT_PREFIX`).
Drawn like a default r73 ShaderMaterial: back faces culled (counter-clockwise
is front), depth test less-or-equal with writes, no blending. An attribute the
mesh lacks reads 0, as in WebGL.

Passes 1 and 2 run a second build of the same text: there every sampler
the program can read is the 1x1 transparent black dummy (``tNormal`` and
``tToon`` are bound to it on units 0 and 1, and a user's own sampler2D,
never set, reads unit 0), so any ``texture2D*`` lookup returns exactly
vec4(0). The second build's preamble (:data:`ZERO_SAMPLING`) maps the
``texture2D*`` names onto functions returning vec4(0) instead of sampling:
the user's text is untouched and the pixels are the same, but llvmpipe,
which runs every branch of the shader under a mask, no longer pays pass 3's
texture fetches in the two mesh passes (monkey, 800x700: about 10 -> 5 ms a
pass). Should that build fail to compile, the ordinary program serves all
three passes.

The plane of pass 3 lies exactly on the orthographic camera's near plane
(z = -1 in view space), where float rounding can clip it; depth clamping is
on for that pass so it is never lost (the matrices stay the original's).
"""
from __future__ import annotations

from collections import OrderedDict
from importlib import resources

import moderngl
import numpy as np

from ..camera import orthographic, translation
from ..gl.dialect import translate
from ..gl.preprocess import check_user_source
from ..gl import state as gl_state
from ..gl.program import compile_program, write_matrix
from ..gl.resources import release_program
from ..gl.program import set_uniform_if_declared as set_uniform   # the r73 built-ins a user shader may omit
from ..mesh.mesh import Mesh
from ..styles.base import GPU, Scene, Target

#: What three.js r73 puts in front of a ShaderMaterial's vertex shader.
VERTEX_PREFIX = "\n".join([
    "precision highp float;",
    "precision highp int;",
    "uniform mat4 modelMatrix;",
    "uniform mat4 modelViewMatrix;",
    "uniform mat4 projectionMatrix;",
    "uniform mat4 viewMatrix;",
    "uniform mat3 normalMatrix;",
    "uniform vec3 cameraPosition;",
    "attribute vec3 position;",
    "attribute vec3 normal;",
    "attribute vec2 uv;",
]) + "\n"

#: ... and in front of its fragment shader.
FRAGMENT_PREFIX = "\n".join([
    "precision highp float;",
    "precision highp int;",
    "uniform mat4 viewMatrix;",
    "uniform vec3 cameraPosition;",
]) + "\n"

#: Fragment preamble of the pass-1/2 build: every 2D lookup is vec4(0),
#: what sampling the dummy gives (cube lookups keep their meaning).
ZERO_SAMPLING = "\n".join([
    "#undef texture2D",
    "#undef texture2DProj",
    "#undef texture2DLod",
    "#undef texture2DProjLod",
    "vec4 toonshade_zero2D(sampler2D s, vec2 c) { return vec4(0.0); }",
    "vec4 toonshade_zero2D(sampler2D s, vec2 c, float b) { return vec4(0.0); }",
    "vec4 toonshade_zero2DProj(sampler2D s, vec3 c) { return vec4(0.0); }",
    "vec4 toonshade_zero2DProj(sampler2D s, vec3 c, float b) { return vec4(0.0); }",
    "vec4 toonshade_zero2DProj(sampler2D s, vec4 c) { return vec4(0.0); }",
    "vec4 toonshade_zero2DProj(sampler2D s, vec4 c, float b) { return vec4(0.0); }",
    "#define texture2D toonshade_zero2D",
    "#define texture2DProj toonshade_zero2DProj",
    "#define texture2DLod toonshade_zero2D",
    "#define texture2DProjLod toonshade_zero2DProj",
]) + "\n"

GL_DEPTH_CLAMP = 0x864F
CACHE_SIZE = 8


SHADER_SETS = ("thesis", "thesis_original")


def default_shaders(name: str = "thesis") -> tuple[str, str]:
    """(vertex, fragment) text of a shader pair shipped in ``toonshade/shaders``.

    ``thesis``: toonshade's own thesis-protocol shaders, written from
    thesis.md (normal matrix, a light in front): the studio's first contents.
    ``thesis_original``: the thesis application's shipped shader as its
    figures show it (normals through the MVP matrix, light (6, 4, -7)
    untransformed). Being user-protocol texts they are standalone GLSL ES
    (three.js has no #include), so the two share their text by copy."""
    if name not in SHADER_SETS:
        raise ValueError(f"no shipped shaders named {name!r} (known: {', '.join(SHADER_SETS)})")
    base = resources.files("toonshade") / "shaders"
    return (base / f"{name}.vert").read_text("utf-8"), (base / f"{name}.frag").read_text("utf-8")


def compile_user_program(ctx: moderngl.Context, vertex_shader: str, fragment_shader: str,
                         vertex_name: str | None = None, fragment_name: str | None = None) -> moderngl.Program:
    """Compile user shaders in the r73 dialect; errors are :class:`ShaderError`
    with lines in the user's text."""
    if not isinstance(vertex_shader, str) or not isinstance(fragment_shader, str):
        raise TypeError("vertex_shader and fragment_shader are GLSL source text (str)")
    check_user_source(vertex_shader, "vertex", vertex_name)
    check_user_source(fragment_shader, "fragment", fragment_name)
    vs, v_off = translate(vertex_shader, "vertex", VERTEX_PREFIX)
    fs, f_off = translate(fragment_shader, "fragment", FRAGMENT_PREFIX)
    return compile_program(ctx, vs, fs, vertex_offset=v_off, fragment_offset=f_off,
                           vertex_lines=vertex_shader.count("\n") + 1,
                           fragment_lines=fragment_shader.count("\n") + 1,
                           vertex_name=vertex_name, fragment_name=fragment_name)


def compile_mesh_pass_program(ctx: moderngl.Context, vertex_shader: str,
                              fragment_shader: str) -> moderngl.Program | None:
    """The build of a user program for passes 1 and 2 (see the module
    docstring), or None when it does not compile (the shaders of a program
    :func:`compile_user_program` made, already measured there)."""
    vs, _ = translate(vertex_shader, "vertex", VERTEX_PREFIX)
    fs, _ = translate(fragment_shader, "fragment", FRAGMENT_PREFIX + ZERO_SAMPLING)
    try:
        return ctx.program(vertex_shader=vs, fragment_shader=fs)
    except moderngl.Error:
        return None


def plane_mesh(width: int, height: int) -> Mesh:
    """three.js r73 ``PlaneGeometry(width, height)``: four vertices, uv 0..1,
    normal +z, triangles (0, 2, 1) and (2, 3, 1), counter-clockwise."""
    hw, hh = width / 2.0, height / 2.0
    positions = [(-hw, hh, 0.0), (hw, hh, 0.0), (-hw, -hh, 0.0), (hw, -hh, 0.0)]
    uvs = [(0.0, 1.0), (1.0, 1.0), (0.0, 0.0), (1.0, 0.0)]
    return Mesh(positions=np.array(positions), indices=np.array([[0, 2, 1], [2, 3, 1]]),
                normals=np.tile([0.0, 0.0, 1.0], (4, 1)), uv_layers=[np.array(uvs)], name="pass-3 plane")


def plane_matrices(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """(view, projection) of pass 3's orthographic camera."""
    view = translation(0.0, 0.0, -1.0)
    projection = orthographic(-width / 2.0, width / 2.0, -height / 2.0, height / 2.0, 1.0, 10000.0)
    return view, projection


class ProtocolRunner:
    """Runs user programs through the three passes, for one Renderer."""

    def __init__(self, gpu: GPU, meshes):
        self.gpu = gpu
        self.ctx = gpu.ctx
        self.meshes = meshes                 # a MeshCache for the pass-3 plane
        self._programs: OrderedDict[tuple[str, str], moderngl.Program] = OrderedDict()
        # program glo -> (its pass-1/2 build or None when that failed to compile, its key)
        self._mesh_pass: dict[int, tuple[moderngl.Program | None, tuple[str, str]]] = {}
        self._keys: dict[int, tuple[str, str]] = {}
        self._plane: tuple[tuple[int, int], Mesh] | None = None
        self.dummy = self.ctx.texture((1, 1), 4, bytes(4))

    def program(self, vertex_shader: str, fragment_shader: str) -> moderngl.Program:
        key = (vertex_shader, fragment_shader)
        prog = self._programs.get(key)
        if prog is not None:
            self._programs.move_to_end(key)
            return prog
        prog = compile_user_program(self.ctx, vertex_shader, fragment_shader)
        self._programs[key] = prog
        self._keys[prog.glo] = key
        while len(self._programs) > CACHE_SIZE:
            _, old = self._programs.popitem(last=False)
            self._release(old)
        return prog

    def mesh_pass_program(self, prog: moderngl.Program) -> moderngl.Program:
        """The program passes 1 and 2 draw with: ``prog``'s zero-sampling
        build, compiled on first use (``prog`` itself when that fails or
        ``prog`` is not one of this runner's)."""
        entry = self._mesh_pass.get(prog.glo)
        if entry is None:
            key = self._keys.get(prog.glo)
            if key is None or self._programs.get(key) is not prog:
                return prog
            entry = (compile_mesh_pass_program(self.ctx, *key), key)
            self._mesh_pass[prog.glo] = entry
        return entry[0] if entry[0] is not None else prog

    def _release(self, prog: moderngl.Program) -> None:
        """Free a program and its pass-1/2 build, with the vertex arrays every
        mesh made for them (:func:`toonshade.gl.resources.release_program`)."""
        entry = self._mesh_pass.pop(prog.glo, None)
        self._keys.pop(prog.glo, None)
        if entry is not None and entry[0] is not None:
            release_program(entry[0])
        release_program(prog)

    def _plane_for(self, size: tuple[int, int]) -> Mesh:
        if self._plane is None or self._plane[0] != size:
            self._plane = (size, plane_mesh(*size))
        return self._plane[1]

    def _state(self) -> None:
        gl_state.solid(self.ctx)

    @staticmethod
    def _matrices(prog, model, view, projection, normal, camera_position) -> None:
        """Only three.js r73's built-in names: a user's own uniforms are never touched."""
        write_matrix(prog, "modelMatrix", model)
        write_matrix(prog, "viewMatrix", view)
        write_matrix(prog, "projectionMatrix", projection)
        write_matrix(prog, "modelViewMatrix", view @ model)
        write_matrix(prog, "normalMatrix", normal)
        set_uniform(prog, "cameraPosition", tuple(float(c) for c in camera_position))

    def _uniforms(self, prog, pass_no: int, size, t_normal, t_toon) -> None:
        set_uniform(prog, "pass", pass_no)
        t_normal.use(0)
        t_toon.use(1)
        set_uniform(prog, "tNormal", 0)
        set_uniform(prog, "tToon", 1)
        set_uniform(prog, "aspect", (float(size[0]), float(size[1])))

    def draw(self, scene: Scene, target: Target, prog: moderngl.Program) -> None:
        ctx = self.ctx
        size = target.size
        images = []
        mesh_prog = self.mesh_pass_program(prog)
        for pass_no in (1, 2):
            tex, _, fbo = self.gpu.scratch(f"protocol.pass{pass_no}", size, 4, "f1", depth=True, filter_linear=True)
            fbo.use()
            fbo.viewport = (0, 0, *size)
            ctx.clear(*scene.background, depth=1.0)
            self._state()
            self._matrices(mesh_prog, scene.model, scene.view, scene.projection, scene.normal_matrix,
                           scene.camera_position)
            self._uniforms(mesh_prog, pass_no, size, self.dummy, self.dummy)
            scene.mesh.draw(mesh_prog)
            images.append(tex)
        # pass 3: the plane through the orthographic camera, onto the output
        target.use()
        ctx.clear(*scene.background, depth=1.0)
        self._state()
        view, projection = plane_matrices(*size)
        self._matrices(prog, np.eye(4), view, projection, np.eye(3), (0.0, 0.0, 1.0))
        self._uniforms(prog, 3, size, images[0], images[1])
        ctx.enable_direct(GL_DEPTH_CLAMP)
        try:
            self.meshes.get(self._plane_for(size)).draw(prog)
        finally:
            ctx.disable_direct(GL_DEPTH_CLAMP)

    def release(self) -> None:
        for prog in self._programs.values():
            self._release(prog)
        self._programs.clear()
        self.dummy.release()
