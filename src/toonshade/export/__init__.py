"""Writing animations: looping GIF, MP4 (H.264), WebM (VP9, alpha), APNG and
directories of numbered PNGs. Frames are encoded as they arrive, into a
temporary file beside the target that is renamed when complete and removed
on error, so memory stays flat and no half-written file is left behind.

    with open_writer("spin.gif", fps=30) as writer:
        for frame in frames:
            writer.write(frame)
"""
from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path
from typing import Iterable, Iterator

from .apng import ApngWriter
from .base import BackgroundWriter, ExportError, Writer, check_fps, check_parent
from .gif import GifWriter
from .pngdir import PngDirWriter, frame_name
from .video import Mp4Writer, WebmWriter

WRITERS = {".gif": GifWriter, ".mp4": Mp4Writer, ".webm": WebmWriter, ".apng": ApngWriter}
FORMATS = tuple(WRITERS) + ("directory",)


def writer_class(path) -> type[Writer]:
    """The writer for a target: its extension, or a directory of PNG frames
    for an existing directory or a name without extension."""
    path = Path(path)
    if path.is_dir() or path.suffix == "":
        return PngDirWriter
    suffix = path.suffix.lower()
    if suffix in WRITERS:
        return WRITERS[suffix]
    hint = " (use .apng for an animated PNG, or a directory for PNG frames)" if suffix == ".png" else ""
    raise ExportError(f"{path}: unknown animation format {path.suffix!r}; expected "
                      f"{', '.join(WRITERS)} or a directory{hint}")


def make_writer(path, fps: float = 30, transparent: bool = False, *, background: bool | str = False,
                queue_size: int = 4, **options):
    """A writer for ``path`` (checked now: format, fps, directory, transparency).
    ``background=True`` encodes in a thread fed by a queue of ``queue_size``
    frames; ``"auto"`` does so only where encoding would otherwise run in this
    thread (GIF, APNG, PNG frames; ffmpeg already encodes in its own process).
    ``options`` go to the format's writer (``loop``, ``quality``, ``png_level``...)."""
    writer = writer_class(path)(Path(path), fps, transparent, **options)
    if background == "auto":
        background = writer.in_process
    return BackgroundWriter(writer, queue_size) if background else writer


@contextmanager
def open_writer(path, fps: float = 30, transparent: bool = False, **options) -> Iterator[Writer]:
    """Context manager around :func:`make_writer`: the file is moved into
    place when the block ends, and removed if the block raises."""
    writer = make_writer(path, fps, transparent, **options)
    try:
        yield writer
    except BaseException:
        writer.abort()
        raise
    writer.close()


def write_frames(path, frames: Iterable, fps: float = 30, transparent: bool = False,
                 **options) -> int:
    """Write every frame of an iterable; returns how many were written."""
    with open_writer(path, fps, transparent, **options) as writer:
        for frame in frames:
            writer.write(frame)
    return writer.count


__all__ = ["ExportError", "FORMATS", "Writer", "BackgroundWriter", "GifWriter", "Mp4Writer",
           "WebmWriter", "ApngWriter", "PngDirWriter", "frame_name", "writer_class",
           "make_writer", "open_writer", "write_frames", "check_fps", "check_parent"]
