"""The Renderer: one headless GL context, its resources reused across frames.

>>> r = Renderer(800, 700)
>>> img = r.render(mesh, style="thesis", yaw=30)       # (700, 800, 4) uint8, row 0 = top; angles in degrees

Threads: a Renderer belongs to one thread at a time. It makes its context
current for each call, so it may be created in one thread and then used only
from another (the studio owns one in a worker thread); never call it from two
threads at once.
"""
from __future__ import annotations

import math
import weakref
from contextlib import contextmanager
from dataclasses import replace as _replace
from importlib import resources
from typing import Any

import moderngl
import numpy as np

from .camera import CAMERAS, Camera, rotation_x, rotation_y, rotation_z, translation
from .gl import state as gl_state
from .gl.context import create_context, current, describe, max_size
from .gl.meshbuffers import MeshCache
from .gl.program import ShaderLibrary
from .image import downsample
from .errors import ToonshadeError, one_line
from .mesh.mesh import Mesh
from .styles import GPU, Scene, Style, StyleError, Target, parse_color, parse_vector, resolve_style


class RenderError(ToonshadeError, ValueError):
    """A render option is out of range (size beyond the GL limit, bad ssaa...)."""


SSAA = (1, 2, 3, 4)
#: the style of ``render()``, the CLI and the studio when none is named
DEFAULT_STYLE = "cel"


def parse_size(value: Any) -> tuple[int, int]:
    """'800x700' or (800, 700) -> (800, 700)."""
    if isinstance(value, str):
        parts = value.lower().replace(",", "x").split("x")
        try:
            w, h = (int(p) for p in parts)
        except ValueError:
            raise RenderError(f"size {value!r} is not WIDTHxHEIGHT (e.g. 800x700)") from None
    else:
        try:
            w, h = (int(v) for v in value)
        except (TypeError, ValueError):
            raise RenderError(f"size {value!r} is not (width, height)") from None
    if w < 1 or h < 1:
        raise RenderError(f"size {w}x{h}: width and height must be at least 1 pixel")
    return w, h


def _style(style) -> Style:
    """The Style to draw with: a Style as given (drawing reads it and changes
    nothing, so no copy: a deep copy of a preset costs ~1 ms a frame), else
    :func:`~toonshade.styles.resolve_style` of a name or file."""
    return style if isinstance(style, Style) else resolve_style(style)


def _dolly(cam: Camera, zoom) -> Camera:
    """``cam`` moved towards its target by ``zoom`` (1: unchanged); near and far
    shift with the eye (never past it), so whatever ``cam`` saw is still in range."""
    try:
        zoom = float(zoom)
    except (TypeError, ValueError):
        raise RenderError(f"zoom must be a number, not {zoom!r}") from None
    if not (np.isfinite(zoom) and zoom > 0):
        raise RenderError(f"zoom must be a finite number above 0, not {zoom}")
    if zoom == 1.0:
        return cam
    target = np.asarray(cam.target, dtype=np.float64)
    offset = np.asarray(cam.position, dtype=np.float64) - target
    distance = float(np.linalg.norm(offset))
    moved = distance - distance / zoom              # > 0 closer, < 0 farther
    near = max(cam.near - moved, distance / zoom * 1e-4)
    far = max(cam.far - moved, near * 2)
    return _replace(cam, position=tuple(target + offset / zoom), near=near, far=far)


class Renderer:
    """Renders meshes headlessly into RGBA numpy arrays.

    ``width``/``height`` are the default output size (``size=`` overrides it
    per call). GPU resources (programs, targets, each Mesh's buffers) are
    created once and reused; a mesh is uploaded once however often it is
    drawn (see :class:`toonshade.gl.meshbuffers.MeshCache`).
    """

    def __init__(self, width: int = 800, height: int = 700, *, context=None):
        ctx = context if context is not None else create_context()
        gl = _GLResources(ctx, context is None)
        # from here on the context is freed when the Renderer is closed or garbage-collected
        self._finalizer = weakref.finalize(self, gl.release)
        self._finalizer.atexit = False        # at exit the process frees it; EGL may already be torn down
        self._gl = gl
        self.ctx = ctx
        self.max_size = max_size(self.ctx)
        self._size = self._check_size((width, height), 1)
        glsl = resources.files("toonshade") / "styles" / "glsl"
        self.gpu = gl.gpu = GPU(self.ctx, ShaderLibrary([str(glsl)]))
        self.meshes = gl.meshes = MeshCache(self.ctx)
        self._pipelines: dict[Any, Any] = gl.pipelines

    # what the finaliser frees lives in self._gl (it must not refer to the Renderer itself)
    _target = property(lambda self: self._gl.target, lambda self, value: setattr(self._gl, "target", value))
    _closed = property(lambda self: not self._finalizer.alive)

    # -- size -------------------------------------------------------------
    @property
    def width(self) -> int:
        return self._size[0]

    @property
    def height(self) -> int:
        return self._size[1]

    @property
    def device(self) -> str:
        """The GL renderer and version, e.g. 'llvmpipe (...), OpenGL 4.5 ...'."""
        return describe(self.ctx)

    def resize(self, width: int, height: int) -> None:
        """Change the default output size."""
        self._size = self._check_size((width, height), 1)

    def _check_size(self, size, ssaa: int) -> tuple[int, int]:
        w, h = parse_size(size)
        if w * ssaa > self.max_size or h * ssaa > self.max_size:
            scaled = f" (x ssaa {ssaa} = {w * ssaa}x{h * ssaa})" if ssaa > 1 else ""
            raise RenderError(f"size {w}x{h}{scaled} exceeds this GL driver's limit of "
                              f"{self.max_size} pixels per side")
        return w, h

    # -- rendering --------------------------------------------------------
    def render(self, mesh: Mesh, style: str | Style = DEFAULT_STYLE, *, vertex_shader: str | None = None,
               fragment_shader: str | None = None, yaw: float = 0.0, pitch: float = 0.0, roll: float = 0.0,
               camera: str | Camera | None = None, light=None, color=None, background=None,
               transparent: bool = False, ssaa: int = 1, size=None, zoom: float = 1.0) -> np.ndarray:
        """Render ``mesh``; returns an (H, W, 4) uint8 RGBA array, row 0 = top.

        ``style``: a preset name, a style file or a :class:`Style`.
        ``vertex_shader``/``fragment_shader``: GLSL ES 1.00 text in the
        thesis's three-pass protocol (both or neither); they replace the style.
        ``yaw``/``pitch`` (degrees, as everywhere in toonshade: the CLI,
        batch, camera files) turn the model about its own vertical axis and
        then about x; ``roll`` (degrees) first turns it about its own z
        (three.js Euler order XYZ). ``camera``: ``"fit"`` (the bounding sphere fills the
        view), ``"thesis"`` (the thesis's camera, model as stored), a
        :class:`Camera`, or None for the style's default (thesis for user
        shaders). ``light`` (x, y, z towards the light, world space),
        ``color`` and ``background`` ((r, g, b) in 0..1 or '#rrggbb') override
        the style's (user shaders own their colours and light: only
        ``background``, the clear colour of all three passes, applies to
        them). ``transparent``: background alpha 0 (user shaders: the alpha
        their pass 3 writes is kept; otherwise the output is opaque, as the
        thesis's canvas was). ``ssaa`` 1-4:
        supersampling factor (user shaders see the supersampled size as
        ``aspect``). ``size``: (w, h) for this call only. ``zoom``: a dolly of
        the camera towards its target (2: twice as close, 0.5: twice as far; 1:
        the camera as ``camera`` gives it), e.g. the studio's wheel over the fit
        camera; near and far follow so nothing the camera saw is cut.
        """
        if self._closed:
            raise RenderError("this Renderer is closed")
        if (vertex_shader is None) != (fragment_shader is None):
            raise RenderError("user shaders need both vertex_shader and fragment_shader")
        if not isinstance(mesh, Mesh):
            raise TypeError(f"render() draws a toonshade Mesh, not {type(mesh).__name__}")
        try:
            ssaa = int(ssaa)
        except (TypeError, ValueError):
            raise RenderError(f"ssaa must be one of {SSAA}, not {ssaa!r}") from None
        if ssaa not in SSAA:
            raise RenderError(f"ssaa must be one of {SSAA}, not {ssaa}")
        out_size = self._check_size(size if size is not None else self._size, ssaa)
        if vertex_shader is not None:
            from .protocol import ProtocolStyle
            style_obj = ProtocolStyle(vertex=vertex_shader, fragment=fragment_shader)
        else:
            style_obj = _style(style)

        changes = {}
        if light is not None:
            changes["light"] = parse_vector(light, "light")
        if color is not None:
            changes["color"] = parse_color(color, "color")
        if background is not None:
            changes["background"] = parse_color(background, "background")
        if changes:
            style_obj = _replace(style_obj, **changes)
        target_size = (out_size[0] * ssaa, out_size[1] * ssaa)

        with _out_of_memory(target_size):
            with current(self.ctx):
                buffers = self.meshes.get(mesh)
                scene = self._scene(mesh, buffers, style_obj, camera, yaw, pitch, transparent, target_size, ssaa,
                                    roll, zoom)
                target = self._target_for(target_size)
                target.use()
                self._reset_state()
                self._pipeline(style_obj).draw(scene, target, style_obj)
                data = target.fbo.read(components=4, alignment=1)
            img = np.frombuffer(data, dtype=np.uint8).reshape(target_size[1], target_size[0], 4)[::-1]
            img = downsample(img, ssaa) if ssaa > 1 else np.ascontiguousarray(img)
        return img

    def scene_camera(self, mesh: Mesh, style: str | Style = DEFAULT_STYLE, *, yaw: float = 0.0, pitch: float = 0.0,
                     roll: float = 0.0, camera=None, size=None, ssaa: int = 1, zoom: float = 1.0,
                     user_shaders: bool = False):
        """The camera and model matrix ``render`` (same arguments) uses for a
        frame: ``(Camera, model 4x4, framing)``, the camera as drawn (after
        ``zoom``, its ``framing`` set so that rendering with it draws the same
        pixels); ``toonshade.camera_json.camera_record`` makes it data."""
        if self._closed:
            raise RenderError("this Renderer is closed")
        out_size = self._check_size(size if size is not None else self._size, int(ssaa))
        fitting = None
        if user_shaders:                             # the thesis's scene, as any shaders in the protocol see it
            from .protocol import ProtocolStyle
            from .styles import resolve_style as _resolve
            style_obj, fitting = _resolve("thesis"), ProtocolStyle
        else:
            style_obj = _style(style)
        target_size = (out_size[0] * int(ssaa), out_size[1] * int(ssaa))
        with current(self.ctx):
            buffers = self.meshes.get(mesh)
            scene = self._scene(mesh, buffers, style_obj, camera, yaw, pitch, False, target_size, int(ssaa),
                                roll, zoom, fitting)
        framing = scene.framing if scene.framing in ("fit", "thesis") else None
        return _replace(scene.camera, framing=framing), scene.model, scene.framing

    def strokes(self, mesh: Mesh, style: str | Style = DEFAULT_STYLE, *, yaw: float = 0.0, pitch: float = 0.0,
                roll: float = 0.0, camera: str | Camera | None = None, ssaa: int = 1, size=None,
                zoom: float = 1.0, hidden: bool = False):
        """The line drawing of ``render(mesh, style, ...)`` as data: the
        visible strokes (and with ``hidden``, the hidden ones too) that the
        style's ribbons draw, a :class:`toonshade.lines.Strokes` (polylines
        in output pixels, y down, with kind, width and visibility per point;
        ``strokes.size`` the image size, ``strokes.matrices`` the frame's
        (model, view, projection)). The lines are found as ``lines.method =
        "mesh"`` finds them, whatever the style's method; a style without
        ``lines`` (thesis, diffuse) gets the default line parameters."""
        from . import lines as engine
        if self._closed:
            raise RenderError("this Renderer is closed")
        if not isinstance(mesh, Mesh):
            raise TypeError(f"strokes() takes a toonshade Mesh, not {type(mesh).__name__}")
        if ssaa not in SSAA:
            raise RenderError(f"ssaa must be one of {SSAA}, not {ssaa!r}")
        out_size = self._check_size(size if size is not None else self._size, ssaa)
        style_obj = _style(style)
        params = style_obj.line_params(out_size)
        if hidden and params.hidden == "off":
            params = _replace(params, hidden="dashed")
        elif not hidden:
            params = _replace(params, hidden="off")
        target_size = (out_size[0] * ssaa, out_size[1] * ssaa)
        with current(self.ctx):
            buffers = self.meshes.get(mesh)
            scene = self._scene(mesh, buffers, style_obj, camera, yaw, pitch, False, target_size, ssaa, roll, zoom)
            frame = engine.prepare(mesh, scene.model, scene.view, scene.projection, out_size, params)
            if self._gl.depth is None:
                self._gl.depth = engine.DepthPass(self.ctx)
            depth = self._gl.depth.render(buffers, frame.projector.mvp, target_size)
            self._reset_state()
        out = frame.finish(depth, scale=ssaa)
        out.matrices = (scene.model, scene.view, scene.projection)
        return out

    def frames(self, mesh, **kwargs):
        """Frames rendered one at a time: of a :class:`~toonshade.motion.Animation`, its clip
        (``clip``, ``fps``, ``loop``: see :func:`toonshade.motion.frames`); of a mesh, a
        turntable (the thesis's Animate, :data:`toonshade.animation.DEFAULT_SPEED` degrees
        per second, or ``turns`` seamless turns: see :func:`toonshade.animation.frames`)."""
        from .motion import Animation
        if isinstance(mesh, Animation):
            from .motion import frames as clip_frames
            return clip_frames(self, mesh, **kwargs)
        from .animation import frames
        return frames(self, mesh, **kwargs)

    def _scene(self, mesh, buffers, style: Style, camera, yaw, pitch, transparent, size, ssaa,
               roll=0.0, zoom=1.0, fitting: type[Style] | None = None) -> Scene:
        aspect = size[0] / size[1]
        if camera is None:
            camera = style.default_camera
        if isinstance(camera, str):
            if camera not in CAMERAS:
                raise RenderError(f"unknown camera {camera!r} (use one of: {', '.join(CAMERAS)})")
            name, cam = camera, None
        elif isinstance(camera, Camera):
            name, cam = "custom", camera
        elif callable(camera):           # a factory(mesh, aspect, model) -> Camera that frames it (--view)
            name, cam = "fit", None
        else:
            raise RenderError(f"camera must be one of {', '.join(CAMERAS)} or a Camera, not {camera!r}")
        pitch, yaw, roll = float(pitch), float(yaw), float(roll)
        if not all(np.isfinite((pitch, yaw, roll))):
            raise RenderError(f"yaw, pitch and roll must be finite numbers, not {yaw}, {pitch}, {roll}")
        turn = rotation_x(math.radians(pitch)) @ rotation_y(math.radians(yaw)) @ rotation_z(math.radians(roll))
        if name == "custom" and cam.framing in ("fit", "thesis"):
            name = cam.framing           # a camera read back draws exactly as the named camera that made it
        if name == "thesis":
            model = turn                                       # as stored, about its own origin
        else:
            c = buffers.centre
            model = translation(*c) @ turn @ translation(*(-c))   # about the vertical through its centre
        if cam is None:                  # a named camera frames the model as this frame shows it
            cam = camera(mesh, aspect, model) if callable(camera) else CAMERAS[name](mesh, aspect, model)
            if np.array_equal(np.asarray(cam.position, np.float64), np.asarray(cam.target, np.float64)):
                lo, hi = mesh.bounds()
                raise RenderError(f"{mesh.name or 'the model'}: cannot be framed: it spans "
                                  f"{float(np.linalg.norm(hi - lo)):.3g} at {float(np.abs(lo).max()):.3g} from "
                                  f"the origin, below what floating point tells apart there")
        cam = _dolly(cam, zoom)
        if name in ("fit", "sphere"):
            cam = (fitting or type(style)).fitted_camera(cam)
        if name == "sphere":
            name = "fit"                 # styles see one kind of fitted framing (the thesis's depth remap)
        if name != "fit":
            _warn_about_framing(mesh, cam, model, aspect, name)
        light = np.asarray(style.light, dtype=np.float64)
        light = light / np.linalg.norm(light)
        background = (*style.background, 0.0 if transparent else 1.0)
        return Scene(mesh=buffers, model=model, view=cam.view, projection=cam.projection(aspect), camera=cam,
                     light=light, color=style.color, background=background, transparent=bool(transparent),
                     size=size, ssaa=ssaa, framing=name, source=mesh)

    def _reset_state(self) -> None:
        """Every draw starts from the same GL state, whatever the previous
        style left: no blending, no depth test, no culling, no scissor."""
        gl_state.reset(self.ctx)

    def _target_for(self, size) -> Target:
        if self._target is None or self._target.size != size:
            if self._target is not None:
                self._target.release()
                self._target = None
            try:
                self._target = Target(self.ctx, size)
            except moderngl.Error as exc:
                raise RenderError(f"cannot allocate a {size[0]}x{size[1]} render target: {exc}") from None
        return self._target

    def _pipeline(self, style: Style):
        key = style.pipeline_key()
        pipe = self._pipelines.get(key)
        if pipe is None:
            if not isinstance(style, Style):
                raise StyleError(f"{style!r} is not a Style")
            pipe = style.pipeline(self.gpu, style)
            self._pipelines[key] = pipe
        return pipe

    def compile(self, vertex_shader: str, fragment_shader: str) -> None:
        """Compile user shaders without drawing (raises ShaderError); the
        program is kept for the next render with them."""
        from .protocol import ProtocolStyle
        style = ProtocolStyle(vertex=vertex_shader, fragment=fragment_shader)
        with current(self.ctx):
            self._pipeline(style).program(style)

    def invalidate(self, mesh: Mesh) -> None:
        """Forget a mesh's GPU buffers (call after changing its arrays in place)."""
        with current(self.ctx):
            self.meshes.invalidate(mesh)

    # -- lifetime ---------------------------------------------------------
    def close(self) -> None:
        """Free every GPU resource and the context. Idempotent; also done when
        the Renderer is garbage-collected (``with Renderer() as r:`` frees them
        at the end of the block)."""
        self._finalizer()

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Renderer({self.width}x{self.height}, {'closed' if self._closed else self.device})"


#: what drivers say when an image's buffers do not fit (llvmpipe: the attachment it could not allocate)
_NO_MEMORY = ("out of memory", "not complete", "cannot allocate")


@contextmanager
def _out_of_memory(size):
    """A frame too large for the memory here: a RenderError saying so, not an internal error."""
    try:
        yield
    except MemoryError:
        raise RenderError(f"a {size[0]}x{size[1]} frame does not fit in memory here: "
                          f"use a smaller --size or --ssaa") from None
    except moderngl.Error as exc:
        if not any(words in str(exc).lower() for words in _NO_MEMORY):
            raise
        raise RenderError(f"a {size[0]}x{size[1]} frame does not fit in this GL driver's memory "
                          f"({one_line(str(exc), 120)}): use a smaller --size or --ssaa") from None


def _warn_about_framing(mesh, cam: Camera, model, aspect: float, name: str) -> None:
    """A :class:`~toonshade.camera.FramingWarning` when a camera that does not
    frame the model (thesis, custom) shows nothing or hardly anything of it."""
    from .camera import FRAMING_ADVICE, FramingWarning, framing_problem
    problem = framing_problem(mesh.hull_points(), cam.projection(aspect) @ cam.view @ model)
    if problem is not None:
        import warnings
        what = FRAMING_ADVICE[problem].format(camera="thesis" if name == "thesis" else "given")
        where = f"{mesh.name}: " if mesh.name else ""
        warnings.warn(FramingWarning(f"{where}{what} (the fit camera frames it: --camera fit)"),
                      stacklevel=4)


class _GLResources:
    """The GL objects of one Renderer, apart from it so that ``weakref.finalize``
    can free them when the Renderer is garbage-collected (a Renderer never
    closed kept its EGL context, ~7-10 MB on llvmpipe, for the life of the process)."""

    def __init__(self, ctx, owns_context: bool):
        self.ctx = ctx
        self.owns_context = owns_context
        self.gpu = None
        self.meshes = None
        self.pipelines: dict[Any, Any] = {}
        self.target: Target | None = None
        self.depth = None                    # the line engine's depth pass (Renderer.strokes)

    def release(self) -> None:
        """Free everything, then the context if the Renderer created it (called once)."""
        try:
            with current(self.ctx):
                for pipe in self.pipelines.values():
                    pipe.release()
                self.pipelines.clear()
                for part in (self.depth, self.meshes, self.target, self.gpu):
                    if part is not None:
                        part.release()
                self.target = self.depth = None
        finally:
            if self.owns_context:
                self.ctx.release()
