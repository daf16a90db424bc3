"""A directory of numbered PNG frames (frame_00000.png, ...), written into a
hidden temporary directory beside the target and renamed when complete."""
from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from ..errors import publish_mode
from .base import ExportError, Writer


def frame_name(index: int) -> str:
    return f"frame_{index:05d}.png"


class PngDirWriter(Writer):
    suffix = ""
    writes_png = True

    def __init__(self, target, fps, transparent=False, png_level: int | None = None):
        super().__init__(target, fps, transparent)
        self.png_level = png_level
        if self.target.exists():
            if not self.target.is_dir():
                raise ExportError(f"cannot write frames to {self.target}: it is a file")
            if any(self.target.iterdir()):
                raise ExportError(f"cannot write frames to {self.target}: directory is not empty")

    def _start(self, frame):
        try:
            self._temp = Path(tempfile.mkdtemp(dir=self._parent, prefix=f".{self.target.name}.part-{os.getpid()}-"))
        except OSError as exc:
            raise ExportError(f"cannot write {self.target}: {exc.strerror}") from None
        publish_mode(self._temp, directory=True)

    def _encode(self, frame):
        from ..image import png_bytes
        (self._temp / frame_name(self.count)).write_bytes(png_bytes(frame, self.png_level))

    def _finish(self):
        if self.target.is_dir():
            if any(self.target.iterdir()):
                raise ExportError(f"cannot write frames to {self.target}: directory is not empty")
            self.target.rmdir()

    def _remove_temp(self):
        if self._temp is not None and self._temp.exists():
            shutil.rmtree(self._temp)
