"""Every option of `toonshade render`, reusable by other commands
(`toonshade turntable`): ``@render_options`` adds them to a click command,
``render_kwargs(options)`` turns the parsed values into ``Renderer.render``
keyword arguments, ``load_model(options)`` loads MODEL or ``--example``.

    @click.command()
    @click.argument("model", required=False)
    @render_options
    def command(model, **options):
        mesh = load_model(model, options)
        kwargs = render_kwargs(options)          # style, shaders, size, yaw, ...
        with Renderer(*kwargs.pop("size")) as r:
            img = r.render(mesh, **kwargs)
"""
from __future__ import annotations

from pathlib import Path

import click

from ..mesh.limits import MAX_TRIANGLES
from ..mesh.load import NORMALS
from ..mesh.orient import UP_AXES
from ..render import DEFAULT_STYLE


OPTION_NAMES = ("example", "style", "settings", "size", "yaw", "pitch", "camera", "view", "vertex_shader",
                "fragment_shader", "light", "color", "background", "transparent", "ssaa", "max_triangles",
                "normals", "crease_angle", "up", "strict")


def converting(convert, errors: tuple[type[Exception], ...] = (ValueError,)):
    """A click callback: ``convert(value)``, its ``errors`` as click's BadParameter (None passes)."""
    def callback(ctx, param, value):
        if value is None:
            return None
        try:
            return convert(value)
        except errors as exc:
            raise click.BadParameter(str(exc)) from None
    return callback


def _parse_size(value):
    from ..render import parse_size
    return parse_size(value)


_size = converting(_parse_size)               # (RenderError is a ValueError)


def _vector(ctx, param, value):
    if value is None:
        return None
    from ..styles.base import StyleError, parse_vector
    try:
        return parse_vector(value, param.name)
    except StyleError as exc:
        raise click.BadParameter(str(exc)) from None


def _color(ctx, param, value):
    if value is None:
        return None
    from ..styles.base import StyleError, parse_color
    try:
        return parse_color(value, param.name)
    except StyleError as exc:
        raise click.BadParameter(str(exc)) from None


def png_level_option(command):
    """``--png-level 0-9``: the zlib level of the PNGs a command writes (``png_level``; None: the default)."""
    from ..image import PNG_LEVEL
    return click.option("--png-level", "png_level", type=click.IntRange(0, 9), default=None, metavar="0-9",
                        help=f"zlib level of the PNGs: {PNG_LEVEL} (the default) is the fast one, 9 the "
                             "smallest and slowest; the pixels are the same.")(command)


# -- options of loading a model (every command that loads one takes them: @load_options) --

def max_triangles_option(default: int = MAX_TRIANGLES):
    """``--max-triangles N`` (``toonshade.load(max_triangles=)``) with this default (the studio's is lower)."""
    return click.option("--max-triangles", "max_triangles", type=click.IntRange(1), default=default,
                        show_default=f"{default:,}", metavar="N",
                        help="Refuse a model that would expand to more triangles (checked from the counts "
                             "the file declares, before it is built).")


LOAD_OPTIONS = [
    max_triangles_option(),
    click.option("--normals", type=click.Choice(NORMALS), default=None,
                 help="auto: the file's normals, or smooth ones split at --crease-angle where it has none; "
                      "file: as stored (flat where none); smooth; flat. [default: auto; file for the thesis style]"),
    click.option("--crease-angle", "crease_angle", type=click.FloatRange(0, 180), default=None, metavar="DEG",
                 help="Where normals are smoothed, edges sharper than this stay sharp. "
                      "[default: 40 for auto, 180 for smooth]"),
    click.option("--up", type=click.Choice(UP_AXES, case_sensitive=False), default=None,
                 help="The model's up axis; it is turned to point up on screen. [default: what the format "
                      "states (glTF, three.js: Y; 3MF: Z), else the axis of the flat base the model rests on, "
                      "else Z for STL and Y for the rest; `toonshade info` says which and why]"),
    click.option("--strict", is_flag=True, default=False,
                 help="Refuse a file with faults that can be left out (an OBJ face with fewer than 3 corners) "
                      "instead of dropping them with a warning."),
]


def load_options(command):
    """Add the options of loading a model (``max_triangles``) to a click command."""
    for option in reversed(LOAD_OPTIONS):
        command = option(command)
    return command


def load_kwargs(options: dict, style=None, *, user_shaders: bool = False) -> dict:
    """Parsed load options -> keyword arguments of ``toonshade.load``; the
    normals default to the style's (``mesh.load.normals_for``: r73's for thesis
    and for user shaders)."""
    from ..mesh.load import normals_for
    normals = normals_for(options.get("normals"), style, user_shaders=user_shaders)
    return {"max_triangles": options.get("max_triangles") or MAX_TRIANGLES, "normals": normals,
            "crease_angle": options.get("crease_angle"), "up": options.get("up"),
            "strict": bool(options.get("strict"))}


_OPTIONS = [
    click.option("--example", metavar="NAME", help="Render a shipped example model instead of MODEL "
                 "(see `toonshade info --list-examples`)."),
    click.option("--style", "-s", default=DEFAULT_STYLE, show_default=True, metavar="NAME|FILE",
                 help="A style preset (`toonshade styles`) or a style file."),
    click.option("--set", "settings", multiple=True, metavar="KEY=VALUE",
                 help="Override a style parameter, e.g. --set lines.width=3 (repeatable; `toonshade styles --show NAME` lists them)."),
    click.option("--size", default="800x700", show_default=True, callback=_size, metavar="WxH",
                 help="Output size in pixels."),
    click.option("--yaw", type=float, default=0.0, show_default=True, metavar="DEG",
                 help="Turn the model about its own vertical axis (degrees)."),
    click.option("--pitch", type=float, default=0.0, show_default=True, metavar="DEG",
                 help="Then tilt it about the x axis (degrees)."),
    click.option("--camera", default=None, metavar="fit|thesis|FILE",
                 help="fit: the model fills the view; thesis: the thesis's camera, model as stored; "
                      "FILE: a camera JSON (`render --save-camera`), its turn and size too. [default: the style's]"),
    click.option("--view", default=None, metavar="AZ,EL[,DIST]",
                 help="Look from azimuth AZ and elevation EL (degrees) at the fit target, at distance DIST "
                      "(model units) or the fit distance."),
    click.option("--vertex-shader", type=click.Path(exists=True, dir_okay=False, path_type=Path), default=None,
                 help="Vertex shader in the thesis protocol (three.js r73 GLSL); needs --fragment-shader."),
    click.option("--fragment-shader", type=click.Path(exists=True, dir_okay=False, path_type=Path), default=None,
                 help="Fragment shader in the thesis protocol; needs --vertex-shader."),
    click.option("--light", callback=_vector, default=None, metavar="X,Y,Z",
                 help="Direction towards the light, world space. [default: the style's]"),
    click.option("--color", callback=_color, default=None, metavar="'#RRGGBB'",
                 help="Base colour of the model. [default: the style's]"),
    click.option("--background", callback=_color, default=None, metavar="'#RRGGBB'",
                 help="Background colour. [default: the style's: `toonshade styles --show NAME`]"),
    click.option("--transparent", is_flag=True, help="Transparent background (PNG alpha)."),
    click.option("--ssaa", type=click.IntRange(1, 4), default=1, show_default=True, metavar="N",
                 help="Supersampling anti-aliasing factor, 1-4."),
]


def render_options(command):
    """Add every render option to a click command (keyword names: OPTION_NAMES)."""
    for option in reversed(_OPTIONS):
        command = option(command)
    return load_options(command)


#: click's shared ``ctx.meta`` key of the command's shader files (stage -> path), for errors to name
SHADER_FILES = "toonshade.shader_files"


def _read_shader(path: Path) -> str:
    from ..gl.errors import ShaderError
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        stage = "vertex" if "vert" in path.name else "fragment"
        raise ShaderError(stage, None, None, f"{path}: not UTF-8 text") from None
    except OSError as exc:
        raise click.BadParameter(f"{path}: {exc.strerror or exc}") from None


def _camera(options: dict, turn: dict):
    """--camera fit|thesis|FILE and --view -> the ``camera`` of Renderer.render; a file's
    turn and size go to ``turn`` (overriding --yaw/--pitch/--size)."""
    name, view = options.get("camera"), options.get("view")
    if view is not None:
        if name is not None:
            raise click.UsageError("--view and --camera go one at a time")
        from ..camera_json import parse_view
        try:
            return parse_view(view)
        except ValueError as exc:
            raise click.BadParameter(str(exc), param_hint="--view") from None
    if name is None or name in ("fit", "thesis"):
        return name
    if not Path(name).is_file():
        raise click.BadParameter(f"{name!r} is not fit, thesis or a camera file", param_hint="--camera")
    from ..camera_json import read_camera
    cam, extras = read_camera(name)
    turn["yaw"], turn["pitch"], turn["roll"] = extras["turn"]
    if extras["size"] is not None:
        turn["size"] = extras["size"]
    return cam


def file_camera_name(model, options: dict) -> str | None:
    """The ``--camera`` value when it names a camera of the glTF ``model`` (not fit, thesis or
    a camera file); None otherwise."""
    named = options.get("camera")
    if model is None or named in (None, "fit", "thesis") or Path(named).is_file():
        return None
    return named if Path(str(model)).suffix.lower() in (".gltf", ".glb") else None


def check_file_camera(anim, named: str, model) -> None:
    """Refuse, in one line listing them, a camera name the file does not have."""
    if named not in anim.cameras:
        have = ", ".join(repr(n) for n in anim.cameras) or "none"
        raise click.BadParameter(f"{named!r} is not fit, thesis, a camera file or a camera of "
                                 f"{Path(str(model)).name} (it has: {have})", param_hint="--camera")


def render_kwargs(options: dict) -> dict:
    """Parsed options -> keyword arguments of ``Renderer.render`` (with
    ``size`` as (w, h); the style already resolved, ``--set`` applied)."""
    from ..styles import apply_overrides, resolve_style
    vs_path, fs_path = options.get("vertex_shader"), options.get("fragment_shader")
    if (vs_path is None) != (fs_path is None):
        raise click.UsageError("--vertex-shader and --fragment-shader go together")
    kwargs: dict = {
        "size": options.get("size") or (800, 700),
        "yaw": float(options.get("yaw") or 0.0),
        "pitch": float(options.get("pitch") or 0.0),
        "camera": _camera(options, kwargs_turn := {}),
        "light": options.get("light"),
        "color": options.get("color"),
        "background": options.get("background"),
        "transparent": bool(options.get("transparent")),
        "ssaa": int(options.get("ssaa") or 1),
    }
    kwargs.update(kwargs_turn)
    if vs_path is not None:
        click.get_current_context().meta[SHADER_FILES] = {"vertex": vs_path, "fragment": fs_path}
        kwargs["vertex_shader"] = _read_shader(vs_path)
        kwargs["fragment_shader"] = _read_shader(fs_path)
    else:
        style = resolve_style(options.get("style") or DEFAULT_STYLE)
        kwargs["style"] = apply_overrides(style, options.get("settings"))
    return kwargs


def load_model(model: str | None, options: dict, render: dict | None = None):
    """MODEL path or ``--example NAME`` (exactly one) -> Mesh, loaded the way
    the style of ``render`` (the ``render_kwargs``) wants: user shaders and the
    thesis style see r73's normals."""
    style = render.get("style") if render is not None else None
    how = load_kwargs(options, style, user_shaders=render is not None and "vertex_shader" in render)
    example = options.get("example")
    if (model is None) == (example is None):
        raise click.UsageError("give a MODEL file or --example NAME (one of the two)")
    if example is not None:
        from .. import examples
        return examples.load(example, **how)
    from ..camera import check_extent
    from ..mesh.load import load
    mesh = load(model, **how)
    check_extent(mesh, str(model))          # before any GL work: say which file cannot be framed
    return mesh


def model_stem(model: str | None, options: dict) -> str:
    """The default output name's stem: the model file's, or the example's."""
    return Path(model).stem if model is not None else str(options.get("example"))


__all__ = ["LOAD_OPTIONS", "OPTION_NAMES", "load_kwargs", "load_model", "load_options", "max_triangles_option", "model_stem",
           "render_kwargs", "render_options"]
