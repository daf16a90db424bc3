"""The `toonshade` command. Each sub-command lives in its own module here and
is registered below; errors meant for the user exit 2 with one line."""
from __future__ import annotations

import sys

import click

from ..mesh.errors import ToonshadeError


class _Group(click.Group):
    """Turns toonshade's own errors and click's usage errors into one clear
    line and exit code 2."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.UsageError as exc:
            where = exc.ctx.command_path if exc.ctx is not None else "toonshade"
            click.echo(f"{where}: {exc.format_message()} (see '{where} --help')", err=True)
            sys.exit(exc.exit_code)
        except click.ClickException as exc:
            click.echo(f"toonshade: {exc.format_message()}", err=True)
            sys.exit(exc.exit_code)
        except click.Abort:
            click.echo("toonshade: aborted", err=True)
            sys.exit(1)
        sys.exit(rv if isinstance(rv, int) else 0)

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except ToonshadeError as exc:
            click.echo(f"toonshade: {exc}", err=True)
            sys.exit(2)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="toonshade", prog_name="toonshade")
def main() -> None:
    """Render 3D models so that they look hand-drawn."""


def _register() -> None:
    import importlib
    for name in ("info", "render", "turntable", "studio", "styles", "gallery"):
        try:
            module = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"{__name__}.{name}":
                continue          # sub-command not built in this checkout
            raise
        main.add_command(module.command)


_register()
