"""The root of toonshade's errors: every error it raises on purpose is a
:class:`ToonshadeError` (the CLI prints it as one line and exits 2). Each
part has its own subclass beside its code: ``mesh.errors.ModelError``,
``gl.errors.ShaderError``, ``styles.StyleError``, ``render.RenderError``,
``camera.CameraError``, ``animation.AnimationError``, ``export.ExportError``."""
from __future__ import annotations


class ToonshadeError(Exception):
    """Base class of every error toonshade raises on purpose."""


def one_line(text: object, limit: int = 400) -> str:
    """A message on one line, at most ``limit`` characters."""
    line = " ".join(str(text).split())
    return line if len(line) <= limit else line[:limit - 3] + "..."


def read_text(path, error: type[Exception]) -> str:
    """The text of a UTF-8 file the user named, or ``error`` with one line
    naming it: "<path>: not UTF-8 text" or "<path>: cannot read: <reason>"."""
    reason = not_a_file(path)
    if reason:
        raise error(f"{path}: {reason}")
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise error(f"{path}: not UTF-8 text") from None
    except OSError as exc:
        raise error(f"{path}: cannot read: {exc.strerror or exc}") from None


def check_replaceable(path, error: type[Exception], inputs=(), directory_ok: bool = False) -> None:
    """Refuse to write ``path`` (by renaming a finished file onto it) where
    that would replace what is not a plain file of the user's: a FIFO, a
    device, a socket, a directory or a symbolic link (the link itself would
    go), or one of ``inputs`` (the model being drawn). ``error`` with one line
    naming it; a path that does not exist yet is fine, and a directory where
    ``directory_ok`` (a writer of frame folders says what it takes)."""
    import os
    import stat
    try:
        st = os.lstat(path)
    except OSError:
        return
    kind = ("a symbolic link" if stat.S_ISLNK(st.st_mode)
            else None if stat.S_ISREG(st.st_mode) or (directory_ok and stat.S_ISDIR(st.st_mode))
            else "a directory" if stat.S_ISDIR(st.st_mode) else "a FIFO, device or socket, not a file")
    if kind is not None:
        raise error(f"{path}: is {kind}: not replaced (write to a plain file)")
    for other in inputs:
        try:
            if other is not None and os.path.samefile(path, other):
                raise error(f"{path}: is the model being drawn: not replaced (give another output)")
        except OSError:
            pass


def not_a_file(path) -> str | None:
    """Why ``path`` must not be read, or None: a FIFO would be waited on, a
    device read for ever (a path that cannot be stat'ed: the read says why)."""
    import os
    import stat
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    if stat.S_ISREG(mode) or stat.S_ISDIR(mode):
        return None
    return "is a FIFO, device or socket, not a file: not read"


def current_umask() -> int:
    """The process umask (read without changing it where /proc allows)."""
    import os
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except OSError:
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def publish_mode(path, directory: bool = False) -> None:
    """Give a temporary file (created 0600 / 0700) the mode a plain open() would have."""
    import os
    os.chmod(path, (0o777 if directory else 0o666) & ~current_umask())


def write_atomic(path, write, error: type[Exception], *, inputs=(), fsync: bool = False, mode: int | None = None,
                 prefix: str | None = None, suffix: str = ".tmp"):
    """The one way toonshade writes a file: ``write(f)`` into a temporary file
    (binary) beside ``path``, then one rename onto it, so a reader sees the
    old file or the new one. Never onto what :func:`check_replaceable`
    refuses; the folder made where missing; the file gets the mode a plain
    open() gives (or ``mode``); ``fsync`` flushes it to the disk first. Any
    failure removes the temporary file; an OSError is ``error`` with one
    line, "cannot write PATH: reason". Returns the path."""
    import os
    import tempfile
    from pathlib import Path
    path = Path(path)
    check_replaceable(path, error, inputs)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(dir=path.parent, prefix=prefix or f".{path.name}.{os.getpid()}.", suffix=suffix)
        tmp = name
        with os.fdopen(fd, "wb") as f:
            write(f)
            if fsync:
                f.flush()
                os.fsync(f.fileno())
        if mode is None:
            publish_mode(tmp)
        else:
            os.chmod(tmp, mode)
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        reason = exc.strerror or " ".join(str(exc).split()) or type(exc).__name__
        raise error(f"cannot write {path}: {reason}") from None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
    return path


__all__ = ["ToonshadeError", "check_replaceable", "current_umask", "not_a_file", "one_line", "publish_mode",
           "read_text", "write_atomic"]
