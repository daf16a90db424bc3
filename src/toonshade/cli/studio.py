"""`toonshade studio`: the thesis's shader application in the browser."""
from __future__ import annotations

from pathlib import Path

import click

from ..errors import ToonshadeError
from ..studio.config import DEFAULT_HOST, DEFAULT_MAX_TRIANGLES, DEFAULT_PORT, StudioConfig
from ..studio.upload_limit import parse_size
from .options import converting, max_triangles_option

#: how to get what the studio needs beyond the library (pyproject's `studio` extra)
INSTALL_HINT = "pip install 'toonshade[studio]'"


class StudioUnavailable(ToonshadeError):
    """The studio's extra (NiceGUI, and FastAPI with it) is not installed."""


def require_studio_extra() -> None:
    """One line saying how to get the studio when its packages are missing (the CLI exits 2)."""
    for module in ("nicegui", "fastapi"):
        try:
            __import__(module)
        except ImportError:
            raise StudioUnavailable(f"the studio needs NiceGUI ({module} is not installed): "
                                    f"{INSTALL_HINT}") from None


def _check_token(value: str) -> str:
    from ..studio.guard import check_token
    return check_token(value)


@click.command("studio")
@click.argument("model", required=False, type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option("--host", default=DEFAULT_HOST, show_default=True,
              help="Address to listen on. Anything but a loopback address lets others run shaders here.")
@click.option("--token", default=None, metavar="TOKEN", callback=converting(_check_token),
              help="Require this token (16 characters or more) of every browser (?token=TOKEN once, then a cookie). "
                   "Generated and printed when --host is not a loopback address.")
@click.option("--port", default=DEFAULT_PORT, show_default=True, type=click.IntRange(1, 65535))
@click.option("--no-browser", is_flag=True, help="Do not open a browser.")
@click.option("--workspace", "workspace", type=click.Path(file_okay=False, path_type=Path),
              default=Path("~/.toonshade/studio"), show_default=True,
              help="Directory where Save writes the workspace (created if missing).")
@click.option("--watch", nargs=2, type=click.Path(exists=True, dir_okay=False, path_type=Path),
              metavar="VERT FRAG", help="Reload these shader files when they change on disk.")
@click.option("--max-upload", default="200MB", show_default=True, callback=converting(parse_size),
              help="Largest model upload accepted (e.g. 50MB, 1GB).")
@click.option("--frame-format", type=click.Choice(["jpeg", "png"]), default="jpeg", hidden=True)
@click.option("--transport", type=click.Choice(["data", "route"]), default="data", hidden=True)
@click.option("--watchdog", type=click.FloatRange(0.1), default=5.0, show_default=True,
              help="Seconds a frame may take before the shader is stopped.")
@max_triangles_option(DEFAULT_MAX_TRIANGLES)
def command(model, host, token, port, no_browser, workspace, watch, max_upload, frame_format, transport, watchdog,
            max_triangles):
    """Open the studio: edit shaders, model and style, see the render live.

    MODEL (any format `toonshade info` reads) is shown first; by default a
    shipped example. Frames are rendered by the same renderer as
    `toonshade render --camera fit`. Needs the `studio` extra
    (pip install 'toonshade[studio]').
    """
    require_studio_extra()
    from ..studio import run
    config = StudioConfig(workspace=workspace.expanduser(), model=model, host=host, port=port,
                          show=not no_browser, watch=tuple(watch) if watch else None, max_upload=max_upload,
                          frame_format=frame_format, transport=transport, watchdog_s=watchdog,
                          token=token or None, max_triangles=max_triangles)
    run(config)
