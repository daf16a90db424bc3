"""Side files (an OBJ's MTL and textures, three.js and glTF images and buffers) from a lookup, not the disk.

By default the readers open side files next to the model's path. ``load(...,
side_files=lookup)`` instead asks ``lookup(name)`` for each one, by the name the
file gives (``"spot.mtl"``, ``"textures/wood.png"``), and opens nothing itself:
``lookup`` returns the file's bytes or None (not found; the reader warns and
goes on as it does for a missing file). ``side_files=no_side_files`` reads a
model with none at all, whatever it names.

The lookup is active for the duration of one ``load`` call (a context variable:
threads and asyncio tasks each see their own).

:class:`FolderFiles` is a lookup over one folder that serves only relative
names inside it and records what it served; :class:`CapturedFiles` serves
exactly what was recorded, from memory (the studio uses both: a model the
server opened itself keeps the side files its own file named, and edited
text can name only those).
"""
from __future__ import annotations

import contextlib
import contextvars
import os
from pathlib import Path, PurePosixPath
from typing import Callable, Iterator, Optional

Lookup = Callable[[str], Optional[bytes]]

_ACTIVE: contextvars.ContextVar[Optional[Lookup]] = contextvars.ContextVar("toonshade_side_files", default=None)

#: the most side-file bytes one FolderFiles serves (all files together)
MAX_SIDE_BYTES = 256 * 10**6


def no_side_files(name: str) -> None:
    """A lookup that finds nothing: the model is read with no side files."""
    return None


def active() -> Optional[Lookup]:
    """The lookup of the ``load`` call running in this context, or None (read from the disk)."""
    return _ACTIVE.get()


@contextlib.contextmanager
def serving(lookup: Optional[Lookup]) -> Iterator[None]:
    if lookup is None:
        yield
        return
    token = _ACTIVE.set(lookup)
    try:
        yield
    finally:
        _ACTIVE.reset(token)


def lookup(name: str) -> Optional[bytes]:
    """Ask the active lookup for ``name``; bytes or None (never raises for a bad name)."""
    fn = _ACTIVE.get()
    if fn is None:
        raise RuntimeError("no side-file lookup is active")
    data = fn(name)
    return bytes(data) if data is not None else None


def relative_name(name: str) -> Optional[str]:
    """``name`` as a relative POSIX path inside a folder, or None when it would leave it
    (absolute, a drive, ``..``, empty, control characters)."""
    if not isinstance(name, str):
        return None
    text = name.strip().replace("\\", "/")
    if not text or len(text) > 1024 or any(ord(c) < 32 for c in text) or text.startswith("/") or ":" in text:
        return None
    parts = [p for p in PurePosixPath(text).parts if p not in ("", ".")]
    if not parts or ".." in parts:
        return None
    return "/".join(parts)


class FolderFiles:
    """Serve side files from ``folder`` only: relative names that stay inside it (symbolic
    links followed, the target still inside), regular files, at most ``max_bytes`` in all.
    What was served is kept in :attr:`served` (name -> bytes)."""

    def __init__(self, folder: str | os.PathLike, max_bytes: int = MAX_SIDE_BYTES):
        self.folder = Path(folder).resolve()
        self.max_bytes = max_bytes
        self.served: dict[str, bytes] = {}

    def __call__(self, name: str) -> Optional[bytes]:
        rel = relative_name(name)
        if rel is None:
            return None
        if rel in self.served:
            return self.served[rel]
        try:
            target = (self.folder / rel).resolve()
            if not target.is_relative_to(self.folder) or not target.is_file():
                return None
            size = target.stat().st_size
            if size + sum(map(len, self.served.values())) > self.max_bytes:
                return None
            data = target.read_bytes()
        except (OSError, ValueError, RuntimeError):
            return None
        self.served[rel] = data
        return data


class CapturedFiles:
    """Serve exactly the files in ``files`` (name -> bytes), from memory."""

    def __init__(self, files: dict[str, bytes]):
        self.files = dict(files)

    def __call__(self, name: str) -> Optional[bytes]:
        rel = relative_name(name)
        return self.files.get(rel) if rel is not None else None

    def names(self) -> list[str]:
        return sorted(self.files)


def trimesh_resolver(fn: Lookup):
    """A trimesh resolver that asks ``fn`` (glTF buffers and images)."""
    from trimesh.resolvers import Resolver

    class _Resolver(Resolver):
        def __init__(self) -> None:
            pass

        def get(self, key):
            data = fn(str(key))
            if data is None:
                raise FileNotFoundError(f"side file {str(key)[:200]!r} not available")
            return data

        def write(self, name, data):
            raise PermissionError("side files are read-only")

        def namespaced(self, namespace):
            prefix = str(namespace).rstrip("/") + "/"
            outer = self

            class _Sub(_Resolver):
                def get(self, key):
                    return outer.get(prefix + str(key))
            return _Sub()

        def keys(self):
            return iter(())

    return _Resolver()
