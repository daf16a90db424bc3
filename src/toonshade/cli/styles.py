"""`toonshade styles`: the style presets, one line each; `--show NAME` prints one as TOML."""
from __future__ import annotations

import click


@click.command("styles")
@click.option("--show", metavar="NAME|FILE", default=None,
              help="Print a preset (or style file) as TOML, every parameter with its meaning; "
                   "save it, edit it and pass it to --style.")
@click.option("--set", "settings", multiple=True, metavar="KEY=VALUE",
              help="With --show: override parameters first, e.g. --set lines.width=3 (repeatable).")
@click.option("--no-comments", is_flag=True, help="With --show: values only.")
def command(show, settings, no_comments):
    """List the style presets, or print one as TOML (--show)."""
    from ..styles import STYLES, apply_overrides, resolve_style
    from ..styles.toml import dump
    if show is None:
        if settings:
            raise click.UsageError("--set goes with --show")
        width = max(len(n) for n in STYLES)
        for name, style in STYLES.items():
            click.echo(f"{name:<{width}}  {style.description}")
        return
    style = apply_overrides(resolve_style(show), settings)
    click.echo(dump(style, comments=not no_comments), nl=False)
