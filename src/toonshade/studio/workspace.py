"""The studio's workspace: both shaders, the model and the style, on disk.

A workspace is saved as one JSON document written atomically (temporary file in
the same directory, fsync, ``os.replace``), so a reader never sees half of a
save and two tabs saving at once leave one complete save, never a mixture.
Each browser has its own saved workspace (``sessions/<browser id>.json``); the
newest save of any browser is also the directory's ``workspace.json`` (with the
shaders beside it as ``vertex.glsl`` / ``fragment.glsl`` for your own editor),
which is what a browser with nothing saved yet starts from.

Those three are one unit: each save writes them into a new folder
``saves/<id>/`` and then swaps one symbolic link, ``current -> saves/<id>``,
with a single rename; ``workspace.json``, ``vertex.glsl`` and ``fragment.glsl``
are fixed links through ``current``. A save killed at any point leaves the
previous three or the new three, never a mixture; what a killed save left
behind (``.*.tmp`` files, a ``saves/`` folder no link names) is swept when the
directory is next opened.

Models too large to keep as text (or binary formats) are stored once by content
hash under ``models/``; the workspace names them by hash only, so neither the
client nor a saved file ever names a server path. An upload no save names is
removed when the directory is next opened, once UNSAVED_MODEL_S has passed
(a tab of another studio process on the directory may still be showing it).
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import shutil
import tempfile
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Iterator

from ..errors import ToonshadeError, write_atomic
from .model_options import ModelOptionError, ModelOptions

FORMAT_VERSION = 1
_HASH = re.compile(r"^[0-9a-f]{64}$")
_SESSION = re.compile(r"^[A-Za-z0-9_-]{1,64}$")
_EXT = re.compile(r"^\.[a-z0-9]{1,8}$")
#: how long an uploaded model no save names is kept (for the tabs showing it)
UNSAVED_MODEL_S = 24 * 3600.0


class WorkspaceError(ToonshadeError):
    """A workspace file or directory could not be read or written."""


@dataclass
class Workspace:
    """Everything the user edits: what Save stores and reopening restores."""

    vertex: str
    fragment: str
    model_name: str = "model.json"        # display name; its extension picks the reader
    model_text: str | None = None         # the editable model text (three.js JSON, OBJ...)
    model_hash: str | None = None         # or a stored model's content hash (big / binary models)
    style: str = "editor"                 # "editor" (the editors' shaders) or a preset style's name
    params: dict[str, Any] = field(default_factory=dict)
    saved_at: float = 0.0
    #: the Model tab's normals / crease angle / up (``toonshade.load``'s); older workspaces have none
    model_options: ModelOptions = field(default_factory=ModelOptions)

    def to_json(self) -> dict[str, Any]:
        data = asdict(self)
        data["model_options"] = self.model_options.to_json()
        data["version"] = FORMAT_VERSION
        return data

    @classmethod
    def from_json(cls, data: Any, where: str) -> "Workspace":
        """Validate untrusted workspace data (a file, or a browser's local storage)."""
        if not isinstance(data, dict):
            raise WorkspaceError(f"{where}: expected a JSON object, got {type(data).__name__}")
        out: dict[str, Any] = {}
        for key in ("vertex", "fragment"):
            value = data.get(key)
            if not isinstance(value, str):
                raise WorkspaceError(f"{where}: '{key}' must be the shader's text")
            out[key] = value
        name = data.get("model_name", "model.json")
        if not isinstance(name, str) or not name:
            raise WorkspaceError(f"{where}: 'model_name' must be a non-empty string")
        out["model_name"] = safe_model_name(name)
        text, digest = data.get("model_text"), data.get("model_hash")
        if text is not None and not isinstance(text, str):
            raise WorkspaceError(f"{where}: 'model_text' must be text or null")
        if digest is not None and (not isinstance(digest, str) or not _HASH.match(digest)):
            raise WorkspaceError(f"{where}: 'model_hash' must be a sha256 hex digest or null")
        if text is None and digest is None:
            raise WorkspaceError(f"{where}: needs 'model_text' or 'model_hash'")
        out["model_text"], out["model_hash"] = text, digest
        style = data.get("style", "editor")
        if not isinstance(style, str):
            raise WorkspaceError(f"{where}: 'style' must be a style name")
        out["style"] = style
        params = data.get("params", {})
        if not isinstance(params, dict):
            raise WorkspaceError(f"{where}: 'params' must be an object")
        out["params"] = params
        saved = data.get("saved_at", 0.0)
        try:
            out["saved_at"] = float(saved) if isinstance(saved, (int, float)) else 0.0
        except OverflowError:                # an integer past a float's range
            out["saved_at"] = 0.0
        try:
            out["model_options"] = ModelOptions.from_json(data.get("model_options"))
        except ModelOptionError as exc:
            raise WorkspaceError(f"{where}: {exc}") from None
        return cls(**out)


def safe_model_name(name: str) -> str:
    """The last path component of a client-given file name, printable, short."""
    base = re.split(r"[\\/]", name)[-1].strip()
    base = re.sub(r"[^\w.\- ]", "_", base)[:120].lstrip(".")
    return base or "model"


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` so that readers see the old or the new file, never a part:
    flushed to the disk, private to this user (a workspace holds the cookie secret)."""
    write_atomic(path, lambda f: f.write(data), WorkspaceError, fsync=True, mode=0o600)


class WorkspaceStore:
    """A workspace directory: per-browser saves, the shared latest save, stored models."""

    def __init__(self, root: str | os.PathLike):
        self.root = Path(root).expanduser().resolve()
        try:
            (self.root / "sessions").mkdir(parents=True, exist_ok=True)
            (self.root / "models").mkdir(exist_ok=True)
        except OSError as exc:
            raise WorkspaceError(f"{self.root}: cannot create the workspace directory: {exc.strerror or exc}") from None
        self._lock = threading.Lock()
        self.sweep()

    # -- locking: one save at a time, also across studio processes sharing the directory
    @contextlib.contextmanager
    def _locked(self) -> Iterator[None]:
        with self._lock:
            with open(self.root / ".lock", "a+b") as fh:
                try:
                    import fcntl
                    fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
                except ImportError:          # Windows: the in-process lock still serialises this server
                    pass
                yield

    def _session_file(self, session: str) -> Path:
        if not _SESSION.match(session):
            raise WorkspaceError(f"invalid session id {session!r}")
        return self.root / "sessions" / f"{session}.json"

    def sweep(self) -> None:
        """Remove what interrupted writes left: ``.*.tmp`` files and save folders no link names."""
        with self._locked():
            for folder in (self.root, self.root / "sessions", self.root / "models", self.root / "saves"):
                try:
                    entries = list(folder.iterdir())
                except OSError:
                    continue
                for entry in entries:
                    if entry.name.startswith(".") and entry.name.endswith(".tmp") and \
                            (entry.is_symlink() or not entry.is_dir()):
                        with contextlib.suppress(OSError):
                            entry.unlink()
            self._drop_old_saves()
            self._drop_unsaved_models()

    def _named_models(self) -> set[str]:
        """The model hashes the saves name (every browser's and the directory's latest)."""
        named = set()
        for path in [*self.root.joinpath("sessions").glob("*.json"), self.root / "workspace.json"]:
            try:
                digest = json.loads(path.read_text("utf-8")).get("model_hash")
            except (OSError, UnicodeDecodeError, ValueError, AttributeError):
                continue
            if isinstance(digest, str):
                named.add(digest)
        return named

    def _drop_unsaved_models(self, now: float | None = None) -> None:
        now = time.time() if now is None else now
        named = None
        for entry in (self.root / "models").iterdir():
            digest = entry.name.split(".", 1)[0]
            if not _HASH.match(digest) or entry.is_dir():
                continue
            with contextlib.suppress(OSError):
                if now - entry.stat(follow_symlinks=False).st_mtime < UNSAVED_MODEL_S:
                    continue
                named = self._named_models() if named is None else named
                if digest not in named:
                    entry.unlink()

    def _drop_old_saves(self) -> None:
        saves = self.root / "saves"
        try:
            keep = os.readlink(self.root / "current")
        except OSError:
            keep = None
        keep_name = Path(keep).name if keep else None
        try:
            entries = list(saves.iterdir())
        except OSError:
            return
        for entry in entries:
            if entry.is_dir() and not entry.is_symlink() and entry.name != keep_name:
                shutil.rmtree(entry, ignore_errors=True)

    # -- models stored by content
    def store_model(self, data: bytes, name: str) -> str:
        digest = hashlib.sha256(data).hexdigest()
        path = self.model_path(digest, name)
        if not path.exists():
            with self._locked():             # (the sweep of another process never takes its temporary file)
                atomic_write(path, data)
        return digest

    def model_path(self, digest: str, name: str) -> Path:
        if not _HASH.match(digest):
            raise WorkspaceError(f"invalid model hash {digest!r}")
        ext = Path(safe_model_name(name)).suffix.lower()
        return self.root / "models" / (digest + (ext if _EXT.match(ext or "") else ".bin"))

    def read_model(self, digest: str, name: str) -> bytes:
        path = self.model_path(digest, name)
        try:
            data = path.read_bytes()
        except OSError:
            raise WorkspaceError(f"workspace model {digest[:12]}… ({safe_model_name(name)}) is missing from {self.root / 'models'}") from None
        if hashlib.sha256(data).hexdigest() != digest:
            raise WorkspaceError(f"{path}: content does not match its hash (file changed on disk)")
        return data

    # -- saves
    def save(self, workspace: Workspace, session: str) -> Workspace:
        workspace.saved_at = time.time()
        blob = json.dumps(workspace.to_json(), indent=1).encode("utf-8")
        files = {"workspace.json": blob, "vertex.glsl": workspace.vertex.encode("utf-8"),
                 "fragment.glsl": workspace.fragment.encode("utf-8")}
        with self._locked():
            atomic_write(self._session_file(session), blob)     # this browser's own save: one file
            self._publish(files)
        return workspace

    def _publish(self, files: dict[str, bytes]) -> None:
        """Make ``files`` the directory's latest save, all of them with one rename."""
        saves = self.root / "saves"
        saves.mkdir(exist_ok=True)
        folder = Path(tempfile.mkdtemp(prefix=f"{time.time_ns():020d}-", dir=saves))
        for name, data in files.items():
            with open(folder / name, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        _fsync_dir(folder)
        link = self.root / f".current.{os.getpid()}.{threading.get_ident()}.tmp"
        with contextlib.suppress(FileNotFoundError):
            link.unlink()
        try:
            os.symlink(os.path.join("saves", folder.name), link)
        except (OSError, NotImplementedError):      # no symbolic links here: file by file, as before
            shutil.rmtree(folder, ignore_errors=True)
            for name, data in files.items():
                atomic_write(self.root / name, data)
            return
        os.replace(link, self.root / "current")     # the one step that publishes the save
        _fsync_dir(self.root)
        for name in files:                          # fixed links through `current` (made once)
            top = self.root / name
            if top.is_symlink() and os.readlink(top) == os.path.join("current", name):
                continue
            tmp = self.root / f".{name}.{os.getpid()}.link.tmp"
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
            os.symlink(os.path.join("current", name), tmp)
            os.replace(tmp, top)
        self._drop_old_saves()

    def load(self, session: str | None) -> Workspace | None:
        """This browser's last save, else the directory's latest save, else None."""
        candidates = [self._session_file(session)] if session else []
        candidates.append(self.root / "workspace.json")
        for path in candidates:
            if not path.exists():
                continue
            try:
                data = json.loads(path.read_text("utf-8"))
            except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
                raise WorkspaceError(f"{path}: not a readable workspace: {exc}") from None
            return Workspace.from_json(data, str(path))
        return None

    def secret(self) -> str:
        """A per-workspace secret for signing browser cookies, kept across restarts."""
        path = self.root / ".storage_secret"
        with self._locked():
            if path.exists():
                value = path.read_text("ascii").strip()
                if len(value) >= 32:
                    return value
            value = os.urandom(32).hex()
            atomic_write(path, value.encode("ascii"))
            os.chmod(path, 0o600)
            return value
