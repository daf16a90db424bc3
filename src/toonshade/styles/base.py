"""The style plug-in interface: how a look is described and drawn.

How to add a style
==================

A style is two things:

1. a **dataclass of typed parameters**, subclass of :class:`Style`
   (``color``, ``background`` and ``light`` are inherited). Declare each of
   your fields once, with its doc and a descriptor from
   :mod:`toonshade.styles.fields`: ``strength: float = param(0.5, "how
   strong", Range(0.0, 4.0, slider=(0.0, 1.0)))``, ``Int``, ``Flag``,
   ``Choice("a", "b")``, ``Color()``, ``Numbers(3)``, ``Colors()``,
   ``ServerPath()`` (a file only style files and the command line name; the
   studio never takes one from the browser). Validation (``Style``'s
   ``__post_init__``; add cross-field checks in your own, after
   ``super().__post_init__()``), ``--set``, TOML files, ``toonshade styles
   --show`` and the studio's controls all follow the descriptor; a nested
   dataclass of such fields is a parameter group (``[lines]``; validate it
   with ``check_fields(self, "lines.")``). Class attributes ``name``, ``description``,
   ``default_camera`` (``"fit"`` unless you mimic the thesis) and ``pipeline``
   (the class below) complete it. Override :meth:`Style.pipeline_key` when a
   parameter changes the *compiled* program (e.g. a ``#define``); the default
   key is the class, so one pipeline serves every parameter value.
2. a **pipeline**, subclass of :class:`Pipeline`: built once per Renderer and
   key, then ``draw(scene, target, style)`` is called for every frame. Ask
   ``self.gpu.program(...)`` for a program when you draw (a cache hit is a
   dict look-up): programs live in a bounded LRU cache
   (:mod:`toonshade.gl.resources`) and one kept from ``__init__`` may have been
   released. It draws into
   ``target`` (already bound, viewport set, NOT cleared: clear it to
   ``scene.background``). Use ``scene.mesh.draw(program)`` for the geometry
   (attributes ``position normal uv color material_id``, see
   :mod:`toonshade.gl.meshbuffers`), ``scene.set_matrices(program)`` for the
   three.js-named matrix uniforms and the light, ``self.gpu.fullscreen(program)``
   for a full-screen pass, ``self.gpu.scratch(name, size, ...)`` for
   intermediate render targets (kept between frames, resized as needed),
   ``bind_base_color(program, scene, unit, self.gpu)`` for the model's own
   colours (``material.glsl``). ``target.depth`` is a depth texture a later
   pass may sample while drawing into ``target.color_fbo`` (colour only, no
   feedback loop); ``scene.pixel_bounds()`` is the model's projected box,
   to scissor full-screen passes. ``scene.ssaa`` > 1 means the target is
   supersampled (scale pixel widths by it); ``scene.framing`` says whether
   the camera is the thesis's, fitted, or the caller's.

Shaders live in ``.glsl`` files in ``toonshade/styles/glsl`` (or a folder you
add to ``gpu.library.dirs``): ``self.gpu.program("mesh.vert.glsl",
"my.frag.glsl", defines={"LINES": 1})`` composes ``#include "x.glsl"`` and
``#define``\\s (see :mod:`toonshade.gl.program`). ``common.glsl`` and
``material.glsl`` hold helpers. Shader parameters are declared once in a
:class:`~toonshade.gl.params.ParamTable` (GLSL name, type, value from the
style): the shader ``#include "my.params.glsl"``\\s it; ``table.set(program,
table.values(frame))`` sets the uniforms, and ``sources=table.sources(values)``
compiles the same shader with the values as constants instead (faster on
llvmpipe; ``toon_pipeline.TONE`` and ``LINES`` are examples). A uniform set by
name that no shader declares raises under ``TOONSHADE_DEBUG=1``.

Strokes (lines found on the mesh): a pipeline that wants ink lines asks the
line engine (:mod:`toonshade.lines`) for them, as ``ToonPipeline`` does for
``lines.method = "mesh"``. Right after the geometry draw, bind another
framebuffer (llvmpipe then rasterises while Python works) and call
``frame = lines.prepare(scene.source, scene.model, scene.view,
scene.projection, output_size, params)`` (``scene.source`` is the
:class:`~toonshade.mesh.mesh.Mesh`; ``output_size`` the target size over
``scene.ssaa``; ``params`` a :class:`~toonshade.lines.LineParams`, e.g.
``style.line_params(output_size)``), read the depth of
the geometry pass in the model's box, ``depth, origin =
lines.read_depth(fbo, viewport=box)``, finish with ``strokes =
frame.finish(depth, scale=scene.ssaa, origin=origin)`` and draw them with
``lines.draw_strokes(self.ctx, target.color_fbo, strokes, colors,
opacity=, scale=scene.ssaa, hidden=)``. ``Renderer.strokes`` returns the
same strokes as data (for SVG).

Then register it: ``toonshade.styles.register(MyStyle())``, or, from another
package, with an entry point that toonshade loads at import::

    [project.entry-points."toonshade.styles"]
    my-style = "my_package.styles:MyStyle"

(a Style instance, a Style subclass or a callable returning Styles; see
:mod:`toonshade.styles.registry`; ``tests/test_style_plugin.py`` installs such
a package and renders with it). The registry is a dict name -> Style
(:data:`toonshade.styles.STYLES`), ``resolve_style`` turns a name, a Style or
a style file (loaders per suffix in ``FILE_LOADERS``) into a fresh Style.
Example, the whole ``diffuse`` style: ``styles/diffuse.py``.

A Renderer (and so every pipeline) is used from one thread; the GL context is
current while ``draw`` runs.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, Hashable

import numpy as np

from ..gl.params import ParamTable, ShaderParam
from ..gl.resources import GPU
from ..errors import ToonshadeError
from .fields import Color as RGB
from .fields import Direction, check_fields, param, parse_color, parse_vector

if TYPE_CHECKING:                         # pragma: no cover
    import moderngl

    from ..camera import Camera
    from ..gl.meshbuffers import MeshBuffers
    from ..mesh.mesh import Mesh

Color = tuple[float, float, float]

#: The thesis application's clear colour #eeeefa.
THESIS_BACKGROUND: Color = (0xEE / 255, 0xEE / 255, 0xFA / 255)
#: The base colour of the thesis's shader.
THESIS_COLOR: Color = (0.0, 0.6, 0.5)
#: Default light direction (towards the light, world space): upper left, to the side and
#: front of the model, so the model reads well. The thesis used (6, 4, -7),
#: which lights the model from behind.
DEFAULT_LIGHT: tuple[float, float, float] = (-2.0, 1.5, 1.0)


class StyleError(ToonshadeError, ValueError):
    """A style name, file or parameter value is not valid."""


class Target:
    """The framebuffer a style draws its final image into: an RGBA8 colour
    texture and a depth texture of ``size`` pixels (width, height)."""

    def __init__(self, ctx: "moderngl.Context", size: tuple[int, int]):
        self.size = size
        self.color = ctx.texture(size, 4)
        self.depth = ctx.depth_texture(size)
        self.fbo = ctx.framebuffer(color_attachments=[self.color], depth_attachment=self.depth)
        #: the colour texture alone, for a pass that samples ``depth`` while drawing over ``color``
        self.color_fbo = ctx.framebuffer(color_attachments=[self.color])

    def use(self) -> None:
        self.fbo.use()
        self.fbo.viewport = (0, 0, *self.size)

    def release(self) -> None:
        self.fbo.release()
        self.color_fbo.release()
        self.color.release()
        self.depth.release()


@dataclass
class Scene:
    """Everything a pipeline needs to draw one frame. Matrices are numpy
    float64 for column vectors (see :mod:`toonshade.camera`)."""

    mesh: "MeshBuffers"
    model: np.ndarray
    view: np.ndarray
    projection: np.ndarray
    camera: "Camera"
    light: np.ndarray                       # unit, towards the light, world space
    color: Color | None                     # base colour; None = the model's own
    background: tuple[float, float, float, float]   # alpha 0 when transparent
    transparent: bool
    size: tuple[int, int]                   # target pixels (after supersampling)
    ssaa: int = 1
    framing: str = "custom"                 # 'thesis' | 'fit' | 'custom': how the camera was chosen
    source: "Mesh | None" = None            # the Mesh itself (``mesh`` is its GPU buffers): for mesh-space lines

    @property
    def model_view(self) -> np.ndarray:
        return self.view @ self.model

    @property
    def normal_matrix(self) -> np.ndarray:
        from ..camera import normal_matrix
        return normal_matrix(self.model_view)

    @property
    def light_view(self) -> np.ndarray:
        """The light direction in view space (unit)."""
        v = self.view[:3, :3] @ self.light
        return v / np.linalg.norm(v)

    def pixel_bounds(self, margin: int = 2) -> tuple[int, int, int, int] | None:
        """(x, y, width, height) in target pixels (y up, as GL's scissor) of
        the mesh's projected convex hull (its box without ``source``; see
        :func:`toonshade.camera.screen_bounds`), grown by ``margin`` pixels and
        clipped to the target; None when it may reach behind the camera (use
        the whole target). Full-screen passes can be scissored to it."""
        from ..camera import project, screen_bounds
        if self.source is not None:
            points = self.source.hull_points()
        else:
            lo, hi = self.mesh.bounds
            points = [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        return screen_bounds(project(points, self.projection @ self.view @ self.model), self.size, margin)

    @property
    def camera_position(self) -> np.ndarray:
        return np.asarray(self.camera.position, dtype=np.float64)

    def set_matrices(self, program: "moderngl.Program") -> None:
        """Set the uniforms a program declares among: modelMatrix, viewMatrix,
        projectionMatrix, modelViewMatrix, normalMatrix, cameraPosition (the
        three.js names), lightDirection (view space, unit), viewport (pixels)."""
        from ..gl.program import set_uniform_if_declared, write_matrix
        write_matrix(program, "modelMatrix", self.model)
        write_matrix(program, "viewMatrix", self.view)
        write_matrix(program, "projectionMatrix", self.projection)
        write_matrix(program, "modelViewMatrix", self.model_view)
        write_matrix(program, "normalMatrix", self.normal_matrix)
        set_uniform_if_declared(program, "cameraPosition", tuple(self.camera_position))
        set_uniform_if_declared(program, "lightDirection", tuple(self.light_view))
        set_uniform_if_declared(program, "viewport", tuple(float(s) for s in self.size))


def material_values(scene: Scene) -> dict:
    """The values of the :data:`MATERIAL` parameters for a scene: a fixed
    colour when ``scene.color`` is set, else the model's own."""
    mesh = scene.mesh
    if scene.color is not None:
        return {"uColorMode": 0, "uHasVertexColor": False, "uTexturedMaterial": -1}
    textured = next((i for i in range(len(mesh.materials)) if mesh.materials[i].texture is not None), -1)
    if not mesh.has_uv:
        textured = -1
    return {"uColorMode": 1, "uHasVertexColor": bool(mesh.has_color), "uTexturedMaterial": textured}


#: ``material.glsl``'s parameters (uniforms, or constants in a style's constants build)
MATERIAL = ParamTable("material.params.glsl", [
    ShaderParam("uColorMode", "int", lambda v: v["uColorMode"], doc="0: uBaseColor, 1: the model's own"),
    ShaderParam("uHasVertexColor", "bool", lambda v: v["uHasVertexColor"]),
    ShaderParam("uTexturedMaterial", "int", lambda v: v["uTexturedMaterial"], doc="-1: no texture"),
])


def bind_base_color(program: "moderngl.Program", scene: Scene, texture_unit: int, gpu: "GPU",
                    values: dict | None = None) -> None:
    """Set the uniforms of ``material.glsl``: a fixed colour when
    ``scene.color`` is set, else the model's own (material colours, the base
    colour texture, vertex colours). Uses texture units ``texture_unit`` and
    ``texture_unit + 1``. ``values``: :func:`material_values` of the scene,
    when the caller has them already."""
    from ..gl.program import set_uniform
    values = material_values(scene) if values is None else values
    MATERIAL.set(program, values)
    if scene.color is not None:
        set_uniform(program, "uBaseColor", tuple(scene.color))
        return
    mesh = scene.mesh
    gpu.material_colors(mesh).use(texture_unit)
    set_uniform(program, "uMaterialColors", texture_unit)
    textured = values["uTexturedMaterial"]
    if textured >= 0:
        mesh.texture(textured).use(texture_unit + 1)
    else:
        gpu.white.use(texture_unit + 1)
    set_uniform(program, "uMaterialTexture", texture_unit + 1)


class Pipeline:
    """Draws a style. Built once per Renderer and ``style.pipeline_key()``."""

    def __init__(self, gpu: GPU, style: "Style"):
        self.gpu = gpu
        self.ctx = gpu.ctx

    def draw(self, scene: Scene, target: Target, style: "Style") -> None:   # pragma: no cover - abstract
        raise NotImplementedError

    def clear(self, scene: Scene) -> None:
        """Clear the bound framebuffer to the background, depth to 1."""
        self.ctx.clear(*scene.background, depth=1.0)

    def release(self) -> None:
        """Free what the pipeline allocated itself (programs and scratch
        targets from ``gpu`` are freed with the Renderer)."""


@dataclass
class Style:
    """Parameters every style has. Subclasses add their own fields."""

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    default_camera: ClassVar[str] = "fit"
    #: how the CLI and the studio load a model's normals for this style (``toonshade.load(normals=)``)
    default_normals: ClassVar[str] = "auto"
    pipeline: ClassVar[type[Pipeline]] = Pipeline

    #: base colour, or None for the model's own colours (materials, texture, vertex colours)
    color: Color | None = param(None, "", RGB(optional=True))
    #: background colour (the image is opaque unless rendered with transparent=True)
    background: Color = param(THESIS_BACKGROUND, "", RGB())
    #: direction towards the light, world space (need not be unit)
    light: tuple[float, float, float] = param(DEFAULT_LIGHT, "", Direction())

    def __post_init__(self) -> None:
        check_fields(self, f"{self.name or 'style'}.")

    def pipeline_key(self) -> Hashable:
        """Styles with equal keys share one compiled pipeline."""
        return type(self)

    def replace(self, **changes: Any) -> "Style":
        """A copy with some parameters changed (values are validated)."""
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(changes) - names)
        if unknown:
            raise StyleError(f"style {self.name!r} has no parameter {unknown[0]!r} "
                             f"(it has: {', '.join(sorted(names))})")
        return dataclasses.replace(self, **changes)

    def parameters(self) -> dict[str, Any]:
        """Field name -> value."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    # -- what a style answers for itself (no caller tests a style's name) --

    def line_params(self, output_size: tuple[int, int]):
        """The line engine's parameters for an image of ``output_size``
        (``Renderer.strokes``, SVG): a style without lines of its own gets
        the default lines'."""
        from .toon import Lines
        return Lines().line_params(output_size, 0)

    def svg_options(self) -> dict[str, Any]:
        """:func:`toonshade.export.svg.svg_text` options this style implies
        (colours, opacity, hidden lines, centre lines, pen-travel order)."""
        return {}

    def without_lines(self) -> "Style":
        """This style with its lines off (an SVG's tone underlay)."""
        return self

    @classmethod
    def fitted_camera(cls, camera):
        """The camera a fitted framing (``fit``, ``sphere``) gives this kind
        of style: as fitted (user shaders want the thesis's depth range)."""
        return camera


def field_doc(default: Any, doc: str, **kwargs: Any):
    """An untyped dataclass field carrying its documentation in
    ``metadata['doc']`` (prefer :func:`~toonshade.styles.fields.param` with a
    descriptor: then validation, ``--set``, TOML and the studio know its type)."""
    return field(default=default, metadata={"doc": doc, **kwargs.pop("metadata", {})}, **kwargs)


__all__ = ["Color", "DEFAULT_LIGHT", "GPU", "MATERIAL", "Pipeline", "Scene", "Style", "StyleError", "Target",
           "THESIS_BACKGROUND", "THESIS_COLOR", "bind_base_color", "field_doc", "material_values", "parse_color", "parse_vector"]
