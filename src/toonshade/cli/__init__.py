"""The `toonshade` command. Each sub-command lives in its own module here and
is registered below.

Exit codes: 0 done; 2 bad input, a bad option, or a file that cannot be
written (a full disk, no permission), with one line naming the file and the
place; 70 an internal error (a bug: one line, or the traceback with
``--debug``); 1 interrupted.
"""
from __future__ import annotations

import errno
import signal
import sys
import threading
import traceback
import warnings

import click

from ..errors import ToonshadeError, one_line
from ..gl.errors import ShaderError
from .options import SHADER_FILES

#: exit status of an unexpected exception (EX_SOFTWARE of sysexits.h)
INTERNAL_ERROR = 70
#: errors of the file system that are the user's to fix, not ours
_USER_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EACCES, errno.EPERM, errno.EROFS, errno.EFBIG,
                errno.ENOENT, errno.ENOTDIR, errno.EISDIR, errno.ENAMETOOLONG, errno.EEXIST}


def _os_error_line(exc: OSError) -> str:
    names = [n for n in (exc.filename, exc.filename2) if n is not None]
    where = f"{' -> '.join(map(str, names))}: " if names else ""
    return one_line(f"toonshade: {where}{exc.strerror or exc}")


class _Group(click.Group):
    """Turns toonshade's own errors, click's usage errors and file-system errors
    into one clear line and exit code 2, anything else into one line and exit
    70 (``--debug`` anywhere on the command line: the traceback)."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except ShaderError as exc:                 # the driver knows no file names: the command's shader files
            path = ctx.meta.get(SHADER_FILES, {}).get(exc.stage)
            if exc.source is not None or path is None:
                raise
            raise ShaderError(exc.stage, exc.line, exc.column, exc.message, str(path), exc.log) from None

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        args = list(sys.argv[1:] if args is None else args)
        warnings.showwarning = _show_warning
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGTERM, _terminated)
        debug = "--debug" in args[:args.index("--")] if "--" in args else "--debug" in args
        if debug:
            args.remove("--debug")
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.UsageError as exc:
            where = exc.ctx.command_path if exc.ctx is not None else "toonshade"
            click.echo(one_line(f"{where}: {exc.format_message()} (see '{where} --help')"), err=True)
            sys.exit(exc.exit_code)
        except click.ClickException as exc:
            click.echo(one_line(f"toonshade: {exc.format_message()}"), err=True)
            sys.exit(exc.exit_code)
        except click.Abort:
            click.echo("toonshade: aborted", err=True)
            sys.exit(1)
        except ToonshadeError as exc:
            click.echo(one_line(f"toonshade: {exc}"), err=True)
            sys.exit(2)
        except OSError as exc:
            if exc.errno not in _USER_ERRNOS and not debug:
                click.echo(_internal_line(exc), err=True)
                sys.exit(INTERNAL_ERROR)
            if debug:
                traceback.print_exc()
            click.echo(_os_error_line(exc), err=True)
            sys.exit(2 if exc.errno in _USER_ERRNOS else INTERNAL_ERROR)
        except (SystemExit, KeyboardInterrupt):
            raise
        except BaseException as exc:           # a bug: say so in one line, no traceback unless asked
            if debug:
                traceback.print_exc()
            click.echo(_internal_line(exc), err=True)
            sys.exit(INTERNAL_ERROR)
        sys.exit(rv if isinstance(rv, int) else 0)


def _terminated(signum, frame) -> None:
    """SIGTERM ends the command as an exception would: writers remove their unfinished files."""
    raise SystemExit(128 + signum)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings (a missing texture, a camera that cannot see the model) are one
    line on stderr with the same prefix as errors."""
    click.echo(one_line(f"toonshade: warning: {message}"), err=True)


def _internal_line(exc: BaseException) -> str:
    message = one_line(f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__, 300)
    return f"toonshade: internal error: {message} (run with --debug for the traceback)"


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="toonshade", prog_name="toonshade")
@click.option("--debug", is_flag=True, expose_value=False,
              help="Print the traceback of an internal error (also accepted after the sub-command).")
def main() -> None:
    """Render 3D models so that they look hand-drawn."""


def _register() -> None:
    import importlib
    for name in ("info", "render", "turntable", "animate", "studio", "styles", "gallery", "batch"):
        try:
            module = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"{__name__}.{name}":
                continue          # sub-command not built in this checkout
            raise
        main.add_command(module.command)


_register()
