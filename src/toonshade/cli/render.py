"""`toonshade render MODEL -o out.png|drawing.svg`: one still image, or its line drawing as SVG."""
from __future__ import annotations

from pathlib import Path

import click

from .options import (check_file_camera, file_camera_name, load_model, model_stem, png_level_option, render_kwargs,
                      render_options)

FORMATS = ("png", "svg")


def svg_options(command):
    """The options of SVG output (``render`` and ``turntable``): ``--paper``,
    ``--margin``, ``--svg-centerlines``, ``--svg-optimize``, ``--svg-underlay``."""
    for option in reversed([
        click.option("--paper", default=None, metavar="A4|A3|letter|WxHmm",
                     help="SVG: size the drawing to this page in millimetres (centred, within --margin; "
                          "a named paper turns to suit the image). [default: pixels]"),
        click.option("--margin", type=click.FloatRange(0), default=10.0, show_default=True, metavar="MM",
                     help="SVG with --paper: the margin around the drawing, millimetres."),
        click.option("--svg-centerlines", "svg_centerlines", is_flag=True,
                     help="SVG: plain centre lines at each stroke's mean width instead of filled outlines "
                          "for strokes whose width varies (what a plotter needs)."),
        click.option("--svg-optimize/--no-svg-optimize", "svg_optimize", default=None,
                     help="SVG: merge strokes that meet end to end and order them to shorten pen travel "
                          "(prints the travel before and after). [default: on for the plotter style]"),
        click.option("--svg-underlay", "svg_underlay", is_flag=True,
                     help="SVG: embed the style's tone image (lines off, PNG) beneath the lines."),
    ]):
        command = option(command)
    return command


def output_format(output: Path | None, fmt: str | None) -> str:
    """``--format``, else the suffix of ``--output`` (.svg or .png), else png."""
    if fmt is not None:
        return fmt.lower()
    if output is not None and output.suffix.lower() == ".svg":
        return "svg"
    if output is not None and output.suffix.lower() not in ("", ".png"):
        raise click.UsageError(f"{output}: unknown image format {output.suffix!r} (use .png or .svg, or --format)")
    return "png"


def check_svg_options(fmt: str, options: dict) -> None:
    """SVG options are errors with another format; SVG needs a style's lines."""
    if fmt != "svg":
        given = [name for name, flag in (("--paper", options.get("paper") is not None),
                                         ("--svg-centerlines", options.get("svg_centerlines")),
                                         ("--svg-optimize", options.get("svg_optimize") is not None),
                                         ("--svg-underlay", options.get("svg_underlay"))) if flag]
        if given:
            raise click.UsageError(f"{given[0]} applies to SVG output (-o NAME.svg or --format svg)")
        return
    if options.get("vertex_shader") is not None:
        raise click.UsageError("SVG output draws a style's lines; user shaders (--vertex-shader) draw pixels only")
    if options.get("paper") is not None:
        from ..export.svg import parse_paper
        from ..export.base import ExportError
        try:
            parse_paper(options["paper"])
        except ExportError as exc:
            raise click.BadParameter(str(exc), param_hint="--paper") from None


def svg_drawing(renderer, mesh, kwargs: dict, options: dict, size: tuple[int, int], *, yaw=None, pitch=None,
                roll=None):
    """(text, report) of the SVG of one frame: the strokes of ``Renderer.strokes``
    with the style's colours, opacity and hidden mode, the command's SVG options."""
    from ..export.svg import style_svg_options, svg_text
    style = kwargs["style"]
    opts = style_svg_options(style)
    if options.get("svg_centerlines"):
        opts["centerlines"] = True
    if options.get("svg_optimize") is not None:
        opts["optimize"] = bool(options["svg_optimize"])
    angles = {"yaw": kwargs.get("yaw", 0.0) if yaw is None else yaw,
              "pitch": kwargs.get("pitch", 0.0) if pitch is None else pitch}
    if roll is not None:
        angles["roll"] = roll
    strokes = renderer.strokes(mesh, style=style, camera=kwargs.get("camera"), ssaa=kwargs.get("ssaa", 1),
                               size=size, hidden=opts.get("hidden", "off") != "off", **angles)
    underlay = None
    if options.get("svg_underlay"):
        tone = style.without_lines()
        render = {k: v for k, v in kwargs.items() if k not in ("style", "yaw", "pitch", "roll")}
        underlay = renderer.render(mesh, style=tone, size=size, **render, **angles)
    return svg_text(strokes, size, paper=options.get("paper"), margin=options.get("margin", 10.0),
                    underlay=underlay, **opts)


@click.command("render")
@click.argument("model", required=False)
@click.option("--output", "-o", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="PNG or SVG to write (the format from the suffix). "
                   "[default: MODEL's name with .png (.svg with --format svg), in the current folder]")
@click.option("--format", "fmt", type=click.Choice(FORMATS, case_sensitive=False), default=None,
              help="png: the image; svg: its lines as vectors (the strokes of the style's mesh lines: "
                   "visible ones, hidden ones dashed or faint as lines.hidden says). [default: from --output]")
@click.option("--save-camera", "save_camera", type=click.Path(dir_okay=False, path_type=Path), default=None,
              metavar="FILE", help="Also write the camera of the image as JSON (eye, target, fov, matrices, "
                                   "K, OpenGL and OpenCV; `--camera FILE` draws it again).")
@png_level_option
@svg_options
@render_options
def command(model, output, fmt, save_camera=None, png_level=None, **options):
    """Render MODEL (any format `toonshade info` reads) to a PNG, or its line
    drawing to an SVG; prints its path."""
    from ..image import save_png
    from ..render import Renderer
    fmt = output_format(output, fmt)
    check_svg_options(fmt, options)
    if png_level is not None and fmt != "png":
        raise click.UsageError("--png-level is for PNG output")
    named = file_camera_name(model, options)
    kwargs = render_kwargs({**options, "camera": None} if named else options)
    if named:                          # a camera the glTF places in its scene: the file's own space, as stored
        from ..motion import load_animation
        anim = load_animation(model)
        check_file_camera(anim, named, model)
        kwargs["camera"] = anim.camera_at(named, clip=False)
        options = {**options, "up": options.get("up") or "y"}
    out = output if output is not None else Path(model_stem(model, options) + "." + fmt)
    from ..errors import check_replaceable
    from ..render import RenderError
    for target in (out, save_camera):                  # before any work: never onto the model or a non-file
        if target is not None:
            check_replaceable(target, RenderError, (model,) if model is not None else ())
    mesh = load_model(model, options, kwargs)
    width, height = kwargs.pop("size")
    with Renderer(width, height) as renderer:
        if fmt == "svg":
            from ..export.svg import write_text_atomic
            text, report = svg_drawing(renderer, mesh, kwargs, options, (width, height))
        else:
            img = renderer.render(mesh, **kwargs)
        if save_camera is not None:
            from ..camera_json import camera_record, write_camera
            cam, model_matrix, _ = renderer.scene_camera(
                mesh, kwargs.get("style", "thesis"), yaw=kwargs["yaw"], pitch=kwargs["pitch"],
                roll=kwargs.get("roll", 0.0), camera=kwargs.get("camera"), size=(width, height),
                ssaa=kwargs.get("ssaa", 1), user_shaders="vertex_shader" in kwargs)
            write_camera(camera_record(cam, width, height, model_matrix, yaw=kwargs["yaw"], pitch=kwargs["pitch"],
                                       roll=kwargs.get("roll", 0.0)), save_camera)
    if fmt == "svg":
        path = write_text_atomic(text, out)
        if _optimized(kwargs["style"], options):
            click.echo(f"{path}: {report.travel_line()}", err=True)
        click.echo(str(path))
        return
    click.echo(str(save_png(img, out, png_level)))


def _optimized(style, options) -> bool:
    flag = options.get("svg_optimize")
    return bool(flag) if flag is not None else bool(style.svg_options().get("optimize"))
