"""`toonshade batch SOURCE... -o OUTDIR`: a collection of models in many styles and views."""
from __future__ import annotations

from pathlib import Path

import click

from .options import LOAD_OPTIONS, _size, png_level_option


def _list(ctx, param, value):
    if value is None:
        return None
    return tuple(v.strip() for v in value.split(",") if v.strip())


def _ray(ctx, param, value):
    if value is None or value in ("auto", "local") or ":" in value:
        return value
    raise click.BadParameter(f"{value!r} is not auto or a Ray address HOST:PORT (a bare --ray takes the next "
                             "word: write --ray auto, or put --ray after the sources)")


@click.command("batch")
@click.argument("sources", nargs=-1, required=True, metavar="SOURCE...")
@click.option("--output", "-o", "outdir", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Output folder: OUTDIR/<model>/<style>/<view>.png and OUTDIR/manifest.jsonl.")
@click.option("--styles", callback=_list, default="cel", show_default=True, metavar="NAME,...",
              help="Style presets or style files, split by commas.")
@click.option("--set", "settings", multiple=True, metavar="KEY=VALUE", help="Override a parameter of every style.")
@click.option("--views", type=click.IntRange(1, 3600), default=4, show_default=True, metavar="N",
              help="N views, azimuths evenly spaced from the front, each framed by the fit camera.")
@click.option("--elevation", type=click.FloatRange(-89.9, 89.9), default=20.0, show_default=True, metavar="DEG",
              help="Elevation of the --views.")
@click.option("--cameras", type=click.Path(exists=True, dir_okay=False, path_type=Path), default=None,
              metavar="FILE", help="Camera records (JSON list, name -> record, or JSONL; `render --save-camera` "
                                   "writes one) instead of --views.")
@click.option("--size", default="512x512", show_default=True, callback=_size, metavar="WxH")
@click.option("--formats", callback=_list, default="png", show_default=True, metavar="png[,svg]",
              help="png: the image; svg: its lines as vectors.")
@click.option("--aov", callback=_list, default=None, metavar="depth,normal,mask",
              help="Also write <view>.depth.png (16-bit, depth along the view axis: value / depth_scale "
                   "metres, 0 = nothing; depth_scale in the manifest, 1000 unless far > 65 m), "
                   "<view>.normal.png (camera-space normals, OpenGL axes, (n+1)/2*255) and <view>.mask.png.")
@png_level_option
@click.option("--workers", "-j", type=click.IntRange(0), default=None, metavar="N",
              help="Worker processes (Ray actors with --ray). [default: the cores]")
@click.option("--resume", is_flag=True, help="Skip images whose files exist and whose model hash and "
                                             "parameters match the manifest's.")
@click.option("--ray", "ray", default=None, is_flag=False, flag_value="auto", callback=_ray, metavar="[ADDRESS|auto]",
              help="Run the workers as Ray actors: auto starts a local Ray; ADDRESS joins a cluster "
                   "(`ray start --head`). Needs pip install 'toonshade[ray]'.")
@click.option("--gpus-per-worker", "gpus", type=click.FloatRange(0), default=0.0, metavar="N",
              help="With --ray: GPUs each actor asks for (it then draws with that GPU's EGL device).")
@click.option("--progress/--no-progress", default=None, help="The progress bar. [default: on a terminal]")
def command(sources, outdir, styles, settings, views, elevation, cameras, size, formats, aov, png_level, workers, resume,
            ray, gpus, progress, **load):
    """Render every SOURCE (model files, folders searched recursively, globs,
    or JSONL/CSV manifests with a 'model' column and per-row style, styles,
    views, elevation, up, normals, crease_angle, name) in every style and view;
    prints the manifest's path. Exit 1 with a summary line when any image failed."""
    import sys
    import warnings
    from ..batching import batch, summary
    from ..batching.run import counts, warned
    stats: list[dict] = []
    rows = batch(list(sources), outdir, styles=styles, views=views, elevation=elevation, cameras=cameras,
                 size=size, formats=formats, aov=aov or (), workers=workers, resume=resume, ray=ray,
                 gpus_per_worker=gpus, settings=settings, normals=load.get("normals"),
                 crease_angle=load.get("crease_angle"), up=load.get("up"), max_triangles=load.get("max_triangles"),
                 strict=bool(load.get("strict")), progress=progress, png_level=png_level, stats=stats)
    for message in warned(rows):                   # the workers' warnings, one line each, once per model
        warnings.warn(message, stacklevel=1)
    click.echo(str(outdir / "manifest.jsonl"))
    click.echo(f"toonshade: batch: {counts(rows, stats)}", err=True)
    line = summary(rows)
    if line is not None:
        click.echo(f"toonshade: batch: {line}", err=True)
        sys.exit(1)


for _option in reversed(LOAD_OPTIONS):
    command = _option(command)
