"""MP4 (H.264, yuv420p) and WebM (VP9, with alpha when transparent) through
the ffmpeg that the imageio-ffmpeg wheel ships, fed raw frames on a pipe."""
from __future__ import annotations

import subprocess
import tempfile
from fractions import Fraction

import imageio_ffmpeg
import numpy as np

from .base import ExportError, Writer


def ffmpeg_exe() -> str:
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError as exc:          # no binary for this platform in the wheel
        raise ExportError(f"ffmpeg is not available: {exc}") from None


class FfmpegWriter(Writer):
    """Runs ffmpeg with raw RGB(A) frames on its standard input."""

    container = ""
    in_process = False      # ffmpeg encodes in its own process, overlapping rendering already

    def __init__(self, target, fps, transparent=False, quality: int | None = None):
        super().__init__(target, fps, transparent)
        self.quality = quality
        self._process: subprocess.Popen | None = None
        self._log = None

    def _pixel_format_out(self) -> str:
        raise NotImplementedError

    def _codec_args(self) -> list[str]:
        raise NotImplementedError

    def _command(self, width: int, height: int) -> list[str]:
        rate = Fraction(self.fps).limit_denominator(100000)
        return [ffmpeg_exe(), "-hide_banner", "-nostdin", "-loglevel", "error", "-y",
                "-f", "rawvideo", "-pix_fmt", "rgba" if self.transparent else "rgb24",
                "-s", f"{width}x{height}", "-framerate", str(rate), "-i", "-",
                "-an", *self._codec_args(), "-pix_fmt", self._pixel_format_out(),
                "-f", self.container, str(self._temp)]

    def _start(self, frame):
        self._make_temp()
        width, height = self._padded(frame).shape[1::-1]
        self._log = tempfile.TemporaryFile()
        self._process = subprocess.Popen(self._command(width, height), stdin=subprocess.PIPE,
                                         stdout=subprocess.DEVNULL, stderr=self._log)

    def _padded(self, frame: np.ndarray) -> np.ndarray:
        return frame

    def _ffmpeg_failure(self, what: str) -> ExportError:
        message = ""
        if self._log is not None:
            self._log.seek(0)
            lines = [line.strip() for line in self._log.read().decode("utf-8", "replace").splitlines()]
            lines = [line for line in lines if line]
            message = lines[-1] if lines else ""
        return ExportError(f"{self.target}: ffmpeg {what}" + (f": {message}" if message else ""))

    def _encode(self, frame):
        try:
            self._process.stdin.write(self._padded(frame).data)
        except (BrokenPipeError, OSError):
            self._process.wait()
            raise self._ffmpeg_failure(f"stopped (exit {self._process.returncode})") from None

    def _finish(self):
        try:
            self._process.stdin.close()
        except OSError:
            pass
        code = self._process.wait()
        if code != 0:
            raise self._ffmpeg_failure(f"failed (exit {code})")
        self._close_log()

    def _close_log(self):
        if self._log is not None:
            self._log.close()
            self._log = None

    def _discard(self):
        if self._process is not None and self._process.poll() is None:
            self._process.kill()
            self._process.wait()
        if self._process is not None and self._process.stdin:
            try:
                self._process.stdin.close()
            except OSError:
                pass
        self._close_log()


class Mp4Writer(FfmpegWriter):
    """H.264 in yuv420p, which browsers play; odd sizes are padded to even by
    repeating the last row / column."""

    suffix = ".mp4"
    container = "mp4"

    def __init__(self, target, fps, transparent=False, quality: int | None = None,
                 preset: str = "veryfast"):
        if transparent:
            raise ExportError(f"{target}: MP4 (H.264) cannot store transparency; "
                              "use .webm, .apng, .gif or a directory of PNG frames")
        super().__init__(target, fps, transparent, quality)
        self.preset = preset

    def _pixel_format_out(self):
        return "yuv420p"

    def _codec_args(self):
        crf = 18 if self.quality is None else int(self.quality)
        return ["-c:v", "libx264", "-preset", self.preset, "-crf", str(crf),
                "-movflags", "+faststart"]

    def _padded(self, frame):
        height, width = frame.shape[:2]
        if width % 2 == 0 and height % 2 == 0:
            return frame
        return np.pad(frame, ((0, height % 2), (0, width % 2), (0, 0)), mode="edge")


class WebmWriter(FfmpegWriter):
    """VP9; yuva420p (with alpha) when transparent."""

    suffix = ".webm"
    container = "webm"

    def _pixel_format_out(self):
        return "yuva420p" if self.transparent else "yuv420p"

    def _codec_args(self):
        crf = 30 if self.quality is None else int(self.quality)
        return ["-c:v", "libvpx-vp9", "-b:v", "0", "-crf", str(crf),
                "-deadline", "good", "-cpu-used", "5", "-row-mt", "1"]
