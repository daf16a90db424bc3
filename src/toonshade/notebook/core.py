"""``toonshade.show``: a model (Mesh, path or example name) rendered into a
picture or a turntable that displays itself; one Renderer for the kernel."""
from __future__ import annotations

import os
import threading
from pathlib import Path

from ..errors import ToonshadeError
from ..mesh import Mesh
from .media import Animation, Image

#: default sizes, chosen for a notebook column
STILL_SIZE = (512, 448)
ANIMATION_SIZE = (320, 320)
ANIMATION_FRAMES = 60
LOAD_OPTIONS = ("format", "normals", "crease_angle", "up", "max_triangles")

_lock = threading.RLock()
_renderer = None
_loaded: dict[tuple, Mesh] = {}          # (file, mtime, size, options) -> Mesh, the last few
_LOADED_MAX = 4


class NotebookError(ToonshadeError, ValueError):
    """A notebook call got something it cannot show."""


def shared_renderer():
    """The kernel's one Renderer (created on first use, reused by show(),
    Mesh thumbnails and viewers; made current per call under a lock)."""
    global _renderer
    with _lock:
        if _renderer is None or _renderer._closed:
            from ..render import Renderer
            _renderer = Renderer(*STILL_SIZE)
        return _renderer


def as_mesh(model, style=None, **load_options) -> Mesh:
    """A Mesh as it is; a path (str / PathLike) is loaded with
    :func:`toonshade.load`; a name of :func:`toonshade.examples.names` loads
    that example; bytes are a model file's contents. Loaded with the normals
    ``style`` draws with unless ``normals`` is given (the rule of the CLI and
    the studio, :func:`toonshade.mesh.load.normals_for`)."""
    if isinstance(model, Mesh):
        if load_options:
            raise NotebookError(f"{', '.join(load_options)}: loading options apply to a path or an example "
                                "name, not to a Mesh that is already loaded")
        return model
    from .. import examples
    from ..mesh import load
    from ..mesh.load import normals_for
    load_options = {**load_options, "normals": normals_for(load_options.get("normals"), style)}
    if isinstance(model, (bytes, bytearray, memoryview)):
        return load(bytes(model), **load_options)
    if isinstance(model, (str, os.PathLike)):
        path = Path(model)
        if not path.exists() and isinstance(model, str) and model in examples.names():
            path = examples.path(model)
            name = model
            load_options = examples.load_options(load_options)
        elif not path.exists():
            raise NotebookError(f"{model}: no such file, and not an example model "
                                f"(examples: {', '.join(examples.names())})")
        else:
            name = None
        stat = path.stat()
        key = (str(path.resolve()), stat.st_mtime_ns, stat.st_size, tuple(sorted(load_options.items())))
        with _lock:
            mesh = _loaded.get(key)
        if mesh is None:
            mesh = load(path, **load_options)
            if name:
                mesh.name = name
            with _lock:
                _loaded[key] = mesh
                while len(_loaded) > _LOADED_MAX:
                    _loaded.pop(next(iter(_loaded)))
        return mesh
    raise NotebookError(f"cannot show a {type(model).__name__}: give a toonshade Mesh, a model file's path "
                        "or an example name")


def _text(value) -> str:
    """A Python value as the text of ``--set key=value``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "none"
    if isinstance(value, str):
        return value
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        if any(isinstance(v, (list, tuple)) for v in value) or (value and all(isinstance(v, str) for v in value)):
            return ";".join(_text(v) if not isinstance(v, (list, tuple)) else ",".join(map(_text, v))
                            for v in value)
        return ",".join(_text(v) for v in value)
    return str(value)


def settings_list(settings=None, **kwargs) -> list[str]:
    """``key=value`` strings (``--set``) from a dict, a list of strings, a
    single string, and keyword arguments where ``__`` stands for a dot
    (``lines__width=3`` is ``lines.width=3``)."""
    out: list[str] = []
    if settings is None:
        pass
    elif isinstance(settings, str):
        out.append(settings)
    elif isinstance(settings, dict):
        out += [f"{k}={_text(v)}" for k, v in settings.items()]
    else:
        for item in settings:
            if isinstance(item, (tuple, list)) and len(item) == 2:
                out.append(f"{item[0]}={_text(item[1])}")
            else:
                out.append(str(item))
    out += [f"{k.replace('__', '.')}={_text(v)}" for k, v in kwargs.items()]
    return out


def make_style(style="cel", settings=None):
    """A Style from a preset name, a style file or a Style, with ``settings``
    (see :func:`settings_list`) applied as ``--set`` applies them."""
    from ..styles import apply_overrides, resolve_style
    obj = resolve_style(style)
    items = settings_list(settings)
    return apply_overrides(obj, items) if items else obj


def show(model, style="cel", *, set=None, turns: float | None = None, frames: int | None = None,
         seconds: float | None = None, fps: float = 30, axis: str = "y", format: str = "auto",
         size=None, renderer=None, clip=None, **options):
    """Render ``model`` (a Mesh, a path or an example name) for a notebook.

    Returns an :class:`Image` (``_repr_png_``, ``.save(path)``,
    ``np.asarray``). With ``turns``, ``frames`` or ``seconds`` it returns an
    :class:`Animation`, a seamless turntable (``frames`` frames, 60 unless
    given, ``turns`` turns, 1 unless given, about ``axis``) shown as a looping
    MP4 (or animated WebP: transparent, ``format="webp"``).

    ``style``: a preset name, a style file or a Style; ``set``: parameters as
    ``--set`` takes them (``{"lines.width": 3}`` or ``["lines.width=3"]``).
    ``size``: (w, h), 512x448 for a picture and 320x320 for an animation
    unless given. Other options go to :meth:`Renderer.render` (``yaw`` and
    ``pitch`` in degrees, ``zoom``, ``camera``, ``ssaa``, ``transparent``, ``light``,
    ``background``...) or, for a path or a name, to :func:`toonshade.load`
    (``normals``, ``crease_angle``, ``up``, ``max_triangles``, ``format``).

    ``clip``: play a glTF's animation clip instead (its name or number, or True for the
    file's first; ``model`` a path or a :func:`toonshade.load_animation`), at ``fps``,
    looping, under one camera that frames the whole clip (:func:`toonshade.motion.frames`)."""
    from ..motion import Animation as Clips
    if clip is not None and clip is not False or isinstance(model, Clips):
        from ..motion import load_animation
        anim = model if isinstance(model, Clips) else load_animation(model)
        r = renderer if renderer is not None else shared_renderer()
        with _lock:
            generated = list(r.frames(anim, clip=None if clip is True else clip, fps=fps, loop=True,
                                      style=make_style(style, set), size=size or ANIMATION_SIZE, **options))
        return Animation(generated, fps, transparent=bool(options.get("transparent", False)), format=format)
    load_options = {k: options.pop(k) for k in LOAD_OPTIONS if k in options}
    style_obj = make_style(style, set)
    mesh = as_mesh(model, style_obj, **load_options)
    animated = turns is not None or frames is not None or seconds is not None
    r = renderer if renderer is not None else shared_renderer()
    if not animated:
        with _lock:
            return Image(r.render(mesh, style=style_obj, size=size or STILL_SIZE, **options))
    if frames is None and seconds is None:
        frames = ANIMATION_FRAMES
    if turns is None:
        turns = 1
    transparent = bool(options.get("transparent", False))
    with _lock:
        generated = list(r.frames(mesh, style=style_obj, turns=turns, count=frames, seconds=seconds, fps=fps,
                                  axis=axis, size=size or ANIMATION_SIZE, **options))
    return Animation(generated, fps, transparent=transparent, format=format)
