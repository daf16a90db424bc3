"""`toonshade animate MODEL -o OUT`: a glTF's animation clip (skins, morph targets, moving
nodes) played in a style, to GIF, MP4, WebM, APNG or a directory of numbered PNGs."""
from __future__ import annotations

from pathlib import Path

import click

from .options import check_file_camera, file_camera_name, png_level_option, render_kwargs, render_options
from .turntable import DEFAULT_FPS, write_drawn

#: the render options that mean nothing to a clip, and why
_NOT_FOR_CLIPS = {
    "example": "the shipped examples do not move: give a glTF / GLB file",
    "normals": "a clip's normals are the file's, posed (smooth ones where it has none)",
    "crease_angle": "a clip's normals are the file's, posed (smooth ones where it has none)",
    "up": "glTF is Y up, as the file's clip moves it",
    "strict": "the glTF reader refuses every fault",
}


@click.command("animate")
@click.argument("model", required=False)
@click.option("--output", "-o", required=True, type=click.Path(path_type=Path),
              help="File to write: .gif (looping), .mp4 (H.264), .webm (VP9, alpha if --transparent), "
                   ".apng, or a directory (numbered PNG frames).")
@click.option("--clip", default=None, metavar="NAME|N",
              help="The clip to play, by name or number. [default: the file's first]")
@click.option("--fps", type=float, default=DEFAULT_FPS, show_default=True, help="Frames per second.")
@click.option("--loop", is_flag=True,
              help="Leave out the clip's last frame (the same pose as its first in a looping clip), "
                   "so the written loop does not stutter.")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar and no summary line.")
@png_level_option
@render_options
def command(model, output, clip, fps, loop, quiet, png_level=None, **options):
    """Play MODEL's animation clip (a glTF / GLB with skins, morph targets or moving
    nodes), frame by frame, into OUT, under one camera that frames the whole clip
    (--yaw and --pitch move that camera round the model), or through a camera the
    file places in its scene (--camera NAME, following its node)."""
    from ..export import make_writer, writer_class
    from ..motion import frames, load_animation
    for key, why in _NOT_FOR_CLIPS.items():
        if options.get(key):
            raise click.UsageError(f"--{key.replace('_', '-')} is not for animate: {why}")
    if model is None:
        raise click.UsageError("give a MODEL file (a glTF / GLB with an animation clip)")
    if png_level is not None and not writer_class(output).writes_png:
        raise click.UsageError("--png-level is for PNG frames and .apng")
    named = file_camera_name(model, options)
    kwargs = render_kwargs({**options, "camera": None} if named else options)
    width, height = kwargs.pop("size")
    anim = load_animation(model)
    if named:                                                   # a camera of the file's, by name
        check_file_camera(anim, named, model)
        kwargs["camera"] = named
    times = anim.times(clip, fps, loop)                         # the clip and the timing checked first
    png = {"png_level": png_level} if png_level is not None else {}
    writer = make_writer(output, fps=fps, transparent=kwargs["transparent"], background="auto", **png)
    write_drawn(writer, len(times), output, quiet, (width, height),
                lambda renderer: frames(renderer, anim, clip=clip, fps=fps, loop=loop, size=(width, height), **kwargs))
    if not quiet:
        name = anim.clip(clip).name
        click.echo(f"{output}: clip {name!r}, {len(times)} frames, {width}x{height}, {fps:g} fps")
