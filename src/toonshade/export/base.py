"""What every frame writer shares: argument checks, frame checks, and writing
to a temporary file next to the target that is renamed only when complete."""
from __future__ import annotations

import math
import os
import queue
import re
import shutil
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from ..errors import ToonshadeError, publish_mode


class ExportError(ToonshadeError, ValueError):
    """An animation could not be written (bad target, bad frames, encoder failure)."""


def check_fps(fps: float) -> float:
    try:
        value = float(fps)
    except (TypeError, ValueError):
        raise ExportError(f"fps must be a number, not {fps!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise ExportError(f"fps must be a positive number, not {fps}")
    return value


def check_parent(target: Path) -> Path:
    """The directory the target goes in, which must exist and be writable;
    the target itself, where it exists, a plain file (``errors.check_replaceable``)."""
    from ..errors import check_replaceable
    check_replaceable(target, ExportError, directory_ok=True)
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.exists():
        raise ExportError(f"cannot write {target}: directory {parent} does not exist")
    if not parent.is_dir():
        raise ExportError(f"cannot write {target}: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ExportError(f"cannot write {target}: directory {parent} is not writable")
    return parent


#: A temporary file or folder a writer left (a run killed by SIGKILL or a power cut
#: cannot remove its own) is removed by the next writer in that folder once its
#: process is gone, or once nothing has written to it for this long.
STALE_PART_SECONDS = 15 * 60

# ".<target>.<pid>.<random>.part[.ext]": files (GIF, APNG, MP4, WebM) and frame folders;
# names without the pid come from earlier versions and go by age only
_PART = re.compile(r"^\.(?P<target>.+?)\.(?:(?P<pid>\d+)\.)?[A-Za-z0-9_]{8}\.part(?:\.[a-z0-9]+)?$"
                   r"|^\.(?P<dtarget>.+?)\.part-(?:(?P<dpid>\d+)-)?[A-Za-z0-9_]{8}$")


def part_prefix(target: Path) -> str:
    """The start of a temporary name for ``target`` (the writer's pid in it)."""
    return f".{target.name}.{os.getpid()}."


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True                        # another user's live process
    except OverflowError:
        return False
    try:                                   # a killed process its parent has not reaped yet
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rpartition(")")[2].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def sweep_stale_parts(folder: Path, now: float | None = None) -> list[Path]:
    """Remove the temporary files and folders writers left in ``folder``: only
    names of our own pattern, whose process is gone or that nothing has
    touched for STALE_PART_SECONDS. Returns what was removed; never raises."""
    removed = []
    now = time.time() if now is None else now
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        match = _PART.match(entry.name)
        if match is None:
            continue
        try:
            age = now - entry.stat(follow_symlinks=False).st_mtime
            pid = match.group("pid") or match.group("dpid")
            if age < STALE_PART_SECONDS and (pid is None or _pid_alive(int(pid))):
                continue
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path)
            else:
                os.unlink(entry.path)
            removed.append(Path(entry.path))
        except OSError:
            continue
    return removed


class Writer:
    """Base of the frame writers. ``write`` one (H, W, 3|4) uint8 frame at a
    time; ``close`` finishes the file and moves it into place; ``abort``
    removes every trace. Subclasses implement ``_start``, ``_encode``,
    ``_finish`` and ``_discard``."""

    suffix = ""
    in_process = True       # encodes in this process (False: another process, e.g. ffmpeg, does)
    writes_png = False      # its frames are PNGs (it takes ``png_level``, image.png_bytes's zlib level)

    def __init__(self, target: Path, fps: float, transparent: bool = False):
        self.target = Path(target)
        self.fps = check_fps(fps)
        self.transparent = bool(transparent)
        self.count = 0
        self.size: tuple[int, int] | None = None        # (width, height)
        self.encode_seconds = 0.0                         # time spent encoding, for benchmarks
        self._parent = check_parent(self.target)
        self._temp: Path | None = None
        self._done = False
        sweep_stale_parts(self._parent)

    # -- temporary files ----------------------------------------------------
    def _make_temp(self) -> Path:
        try:
            fd, name = tempfile.mkstemp(dir=self._parent, prefix=part_prefix(self.target),
                                        suffix=f".part{self.suffix}")
        except OSError as exc:
            raise ExportError(f"cannot write {self.target}: {exc.strerror}") from None
        os.close(fd)
        self._temp = Path(name)
        publish_mode(self._temp)
        return self._temp

    def _move_into_place(self) -> None:
        try:
            os.replace(self._temp, self.target)
        except OSError as exc:
            raise ExportError(f"cannot write {self.target}: {exc.strerror}") from None

    def _remove_temp(self) -> None:
        if self._temp is not None and self._temp.exists():
            self._temp.unlink()

    # -- frames ---------------------------------------------------------------
    def _check_frame(self, frame) -> np.ndarray:
        array = np.asarray(frame)
        if array.dtype != np.uint8:
            raise ExportError(f"frame {self.count}: expected uint8 pixels, got {array.dtype}")
        if array.ndim != 3 or array.shape[2] not in (3, 4):
            raise ExportError(f"frame {self.count}: expected an (H, W, 3) or (H, W, 4) array, "
                              f"got shape {array.shape}")
        height, width = array.shape[:2]
        if width == 0 or height == 0:
            raise ExportError(f"frame {self.count}: empty frame {width}x{height}")
        if self.size is None:
            self.size = (width, height)
        elif self.size != (width, height):
            raise ExportError(f"frame {self.count} is {width}x{height}, earlier frames were "
                              f"{self.size[0]}x{self.size[1]}")
        channels = 4 if self.transparent else 3
        if array.shape[2] == channels:
            return np.ascontiguousarray(array)
        if channels == 3:
            return np.ascontiguousarray(array[..., :3])
        out = np.empty((height, width, 4), np.uint8)
        out[..., :3] = array
        out[..., 3] = 255
        return out

    def write(self, frame) -> None:
        if self._done:
            raise ExportError(f"{self.target}: writer already closed")
        array = self._check_frame(frame)
        start = time.perf_counter()
        try:
            if self.count == 0:
                self._start(array)
            self._encode(array)
        except OSError as exc:                 # a full disk, a lost permission...
            self.abort()
            raise self._os_error(exc) from None
        self.encode_seconds += time.perf_counter() - start
        self.count += 1

    def _os_error(self, exc: OSError) -> ExportError:
        what = exc.strerror or " ".join(str(exc).split()) or type(exc).__name__
        return ExportError(f"cannot write {self.target}: {what}")

    def close(self) -> None:
        if self._done:
            return
        if self.count == 0:
            self.abort()
            raise ExportError(f"{self.target}: no frames to write")
        start = time.perf_counter()
        try:
            self._finish()
            self._move_into_place()
        except OSError as exc:
            self.abort()
            raise self._os_error(exc) from None
        except BaseException:
            self.abort()
            raise
        self.encode_seconds += time.perf_counter() - start
        self._done = True

    def abort(self) -> None:
        if self._done:
            return
        self._done = True
        try:
            self._discard()
        except OSError:
            pass                               # closing a file on a full disk fails again
        finally:
            try:
                self._remove_temp()
            except OSError:
                pass

    # -- for subclasses -----------------------------------------------------
    def _start(self, frame: np.ndarray) -> None:
        self._make_temp()

    def _encode(self, frame: np.ndarray) -> None:
        raise NotImplementedError

    def _finish(self) -> None:
        pass

    def _discard(self) -> None:
        pass


class StreamWriter(Writer):
    """A writer that streams its own bytes into the temporary file (GIF, APNG)."""

    def __init__(self, target: Path, fps: float, transparent: bool = False):
        super().__init__(target, fps, transparent)
        self._file = None

    def _open(self):
        self._file = open(self._make_temp(), "wb")
        return self._file

    def _close(self) -> None:
        file, self._file = self._file, None
        file.close()                  # on a full disk this raises, and still closes the file

    def _discard(self) -> None:
        if self._file is not None:
            self._close()


class BackgroundWriter:
    """Runs another writer in a thread fed by a bounded queue, so that encoding
    overlaps rendering while at most ``queue_size`` frames wait in memory."""

    _STOP = object()

    def __init__(self, writer: Writer, queue_size: int = 4):
        self.writer = writer
        self._queue: queue.Queue = queue.Queue(maxsize=max(1, int(queue_size)))
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="toonshade-encoder", daemon=True)
        self._thread.start()

    def __getattr__(self, name):            # target, fps, count, size, encode_seconds...
        return getattr(self.writer, name)

    def _run(self) -> None:
        while True:
            frame = self._queue.get()
            if frame is self._STOP:
                return
            if self._error is None:
                try:
                    self.writer.write(frame)
                except BaseException as exc:       # reported to the producer on its next call
                    self._error = exc

    def _raise_error(self) -> None:
        if self._error is not None:
            raise self._error

    def write(self, frame) -> None:
        self._raise_error()
        # the renderer may reuse its buffer: keep a copy of what it gave us
        self._queue.put(np.array(frame, copy=True))

    def _stop(self) -> None:
        if self._thread.is_alive():
            self._queue.put(self._STOP)
            self._thread.join()

    def close(self) -> None:
        self._stop()
        if self._error is not None:
            self.writer.abort()
            self._raise_error()
        self.writer.close()

    def abort(self) -> None:
        self._error = self._error or ExportError("aborted")
        self._stop()
        self.writer.abort()
