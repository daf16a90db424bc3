"""`toonshade turntable MODEL -o OUT`: the model turning, to GIF, MP4, WebM,
APNG or a directory of numbered PNGs, encoded as it is rendered; or
(``--format svg``) a directory of numbered SVG line drawings, one per frame."""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

import click

from ..animation import DEFAULT_SPEED, frame_count
from .options import load_model, png_level_option, render_kwargs, render_options

DEFAULT_FPS = 30.0
from .render import check_svg_options, svg_options


def progress_bar(total: int, label: str, quiet: bool, stream=None):
    """tqdm bar (frame count, rate, ETA) on a terminal; nothing otherwise or when quiet."""
    from tqdm import tqdm
    stream = sys.stderr if stream is None else stream
    shown = not quiet and hasattr(stream, "isatty") and stream.isatty()
    # a terminal that reports its size as 0x0 (some pseudo-terminals) would hide the bar
    sized = shown and min(shutil.get_terminal_size((0, 0))) > 0
    return tqdm(total=total, desc=label, unit="frame", file=stream, disable=not shown,
                dynamic_ncols=sized, ncols=None if sized else 80, nrows=None if sized else 24,
                leave=True)


@click.command("turntable")
@click.argument("model", required=False)
@click.option("--output", "-o", required=True, type=click.Path(path_type=Path),
              help="File to write: .gif (looping), .mp4 (H.264), .webm (VP9, alpha if --transparent), "
                   ".apng, or a directory (numbered PNG frames).")
@click.option("--frames", "count", type=int, default=None, metavar="N",
              help=f"Number of frames. [default: one turn at {DEFAULT_SPEED:.3g} degrees/s: "
                   f"{frame_count(fps=DEFAULT_FPS)} at {DEFAULT_FPS:g} fps]")
@click.option("--seconds", type=float, default=None, metavar="S", help="Length in seconds (frames = S x fps).")
@click.option("--fps", type=float, default=DEFAULT_FPS, show_default=True, help="Frames per second.")
@click.option("--speed", type=float, default=None, metavar="DEG/S",
              help=f"Turn at this speed in degrees per second (the thesis's Animate, 1 rad/s: "
                   f"{DEFAULT_SPEED:.3g}) instead of "
                   "one seamless turn over --frames / --seconds.")
@click.option("--turns", type=float, default=None, metavar="T",
              help="Exactly T full turns spread over the frames, so the loop is seamless. "
                   "[default: 1 turn over the frames, unless --speed is given]")
@click.option("--axis", type=click.Choice(["x", "y", "z"], case_sensitive=False), default="y",
              show_default=True, help="The model's own axis it turns about.")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar and no summary line.")
@click.option("--format", "fmt", type=click.Choice(["png", "svg"], case_sensitive=False), default=None,
              help="With a directory: png (numbered PNG frames, the default) or svg (each frame's line "
                   "drawing, frame_00000.svg ..., as `toonshade render -o X.svg` writes it).")
@png_level_option
@svg_options
@render_options
def command(model, output, count, seconds, fps, speed, turns, axis, quiet, fmt, png_level=None, **options):
    """Render MODEL turning about its own axis, frame by frame, into OUT."""
    from ..animation import frame_count
    from ..export import make_writer, writer_class

    # every argument is checked before anything is loaded, rendered or written
    n = frame_count(fps=fps, seconds=seconds, speed=speed, turns=turns, count=count)
    given, fmt = fmt is not None, (fmt or "png").lower()
    check_svg_options(fmt, options)
    if given and fmt == "png" and output.suffix and not output.is_dir():
        raise click.UsageError("--format png writes PNG frames into a directory (a name without a suffix)")
    if png_level is not None and (fmt == "svg" or not writer_class(output).writes_png):
        raise click.UsageError("--png-level is for PNG frames and .apng")
    kwargs = render_kwargs(options)
    width, height = kwargs.pop("size")
    if fmt == "svg":
        _svg_frames(model, output, n, (seconds, count), fps, speed, turns, axis, quiet, kwargs, options,
                    (width, height))
        return
    png = {"png_level": png_level} if png_level is not None else {}
    writer = make_writer(output, fps=fps, transparent=kwargs["transparent"], background="auto", **png)
    _write_frames(writer, n, output, quiet, model, options, kwargs, (width, height),
                  lambda renderer, mesh: renderer.frames(mesh, count=n, fps=fps, speed=speed, turns=turns,
                                                         axis=axis, **kwargs))
    if not quiet:
        click.echo(f"{output}: {n} frames, {width}x{height}, {fps:g} fps")


def _write_frames(writer, n, output, quiet, model, options, kwargs, size, frames_of) -> None:
    """Load the model and draw its ``n`` frames (``frames_of(renderer, mesh)``) into ``writer``."""
    write_drawn(writer, n, output, quiet, size,
                lambda renderer: frames_of(renderer, load_model(model, options, kwargs)))


def write_drawn(writer, n, output, quiet, size, frames_of) -> None:
    """Draw ``n`` frames (``frames_of(renderer)``) into ``writer`` with a progress bar; the
    writer is closed when every frame is in, aborted (nothing half-written) on any failure,
    the loading of what is drawn included."""
    from ..render import Renderer
    try:
        with Renderer(*size) as renderer:
            with progress_bar(n, output.name, quiet) as bar:
                for frame in frames_of(renderer):
                    writer.write(frame)
                    bar.update(1)
        writer.close()
    except BaseException:
        writer.abort()
        raise


def _svg_frames(model, output, n, length, fps, speed, turns, axis, quiet, kwargs, options, size) -> None:
    """A folder of SVG line drawings, frame k at the angle ``Renderer.frames`` gives it."""
    from ..animation import frame_settings
    from ..export.svg import SvgDirWriter
    from .render import svg_drawing
    writer = SvgDirWriter(output)
    angles = {k: v for k, v in kwargs.items() if k in ("yaw", "pitch", "roll", "camera")}
    settings = frame_settings(kwargs.get("style"), length[0], fps, speed, axis, turns, length[1], **angles)
    _write_frames(writer, n, output, quiet, model, options, kwargs, size,
                  lambda renderer, mesh: (svg_drawing(renderer, mesh, {**kwargs, **setting}, options, size,
                                                      roll=setting.get("roll"))[0] for setting in settings))
    if not quiet:
        click.echo(f"{output}: {n} SVG frames, {size[0]}x{size[1]}")
