"""`toonshade render MODEL -o out.png`: one still image."""
from __future__ import annotations

from pathlib import Path

import click

from .options import load_model, model_stem, render_kwargs, render_options


@click.command("render")
@click.argument("model", required=False)
@click.option("--output", "-o", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="PNG to write. [default: MODEL's name with .png, in the current folder]")
@render_options
def command(model, output, **options):
    """Render MODEL (any format `toonshade info` reads) to a PNG; prints its path."""
    from ..image import save_png
    from ..render import Renderer
    kwargs = render_kwargs(options)
    mesh = load_model(model, options, kwargs)
    out = output if output is not None else Path(model_stem(model, options) + ".png")
    width, height = kwargs.pop("size")
    with Renderer(width, height) as renderer:
        img = renderer.render(mesh, **kwargs)
    click.echo(str(save_png(img, out)))
