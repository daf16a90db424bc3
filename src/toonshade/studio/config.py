"""How a studio server is set up (the `toonshade studio` options)."""
from __future__ import annotations

import ipaddress
from dataclasses import dataclass
from pathlib import Path

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
DEFAULT_MAX_UPLOAD = 200 * 10**6
#: the most triangles a model may expand to in the studio (the CLI allows more)
DEFAULT_MAX_TRIANGLES = 2_000_000


@dataclass
class StudioConfig:
    workspace: Path
    model: Path | None = None                  # MODEL given on the command line (a server path, never a client's)
    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT
    show: bool = True                          # open the browser
    watch: tuple[Path, Path] | None = None     # --watch VERT FRAG
    max_upload: int = DEFAULT_MAX_UPLOAD
    frame_format: str = "jpeg"                 # jpeg | png (measured in bench/studio.py)
    transport: str = "data"                    # data | route (measured in bench/studio.py)
    watchdog_s: float = 5.0
    default_example: str = "spot"
    max_triangles: int = DEFAULT_MAX_TRIANGLES
    connect_timeout_s: float = 30.0            # a page whose browser never connects is closed after this
    token: str | None = None                   # required of every request when set (--token; generated beyond loopback)
    allowed_hosts: tuple[str, ...] = ()        # Host names accepted besides loopback and --host (a proxy's)

    def __post_init__(self) -> None:
        if self.frame_format not in ("jpeg", "png"):
            raise ValueError(f"frame format must be jpeg or png, not {self.frame_format!r}")
        if self.transport not in ("data", "route"):
            raise ValueError(f"transport must be data or route, not {self.transport!r}")


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def workspace_root(config: "StudioConfig") -> Path:
    """Where Save writes: the --workspace directory, or with a token its own folder in it (so that
    holders of one token never overwrite the workspace another's browsers open)."""
    if config.token is None:
        return Path(config.workspace)
    import hashlib
    return Path(config.workspace) / "tokens" / hashlib.sha256(config.token.encode("utf-8")).hexdigest()[:16]


def exposure_warning(host: str, port: int) -> str | None:
    """The warning printed when the studio listens beyond this machine."""
    if is_loopback(host):
        return None
    return (f"warning: the studio listens on {host}:{port}: anyone who can reach this address can run "
            f"shaders on this machine's GPU/CPU and upload models to it. Use --host 127.0.0.1 to keep it local.")
