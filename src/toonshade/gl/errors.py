"""Errors of the GL layer: no OpenGL at all, or a shader that does not compile.

:class:`ShaderError` turns a driver's info log into the stage, the line and
column *in the user's own source* (the lines of the preamble we put in front
are subtracted) and the driver's message. Log formats understood:

- Mesa (llvmpipe, radeonsi, iris...): ``0:12(5): error: `vNormall' undeclared``
- NVIDIA: ``0(12) : error C1008: undefined variable "vNormall"``
- ANGLE / glslang / Apple: ``ERROR: 0:12: 'vNormall' : undeclared identifier``
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import ToonshadeError


class GLUnavailableError(ToonshadeError, RuntimeError):
    """No OpenGL 3.3 context could be created; the message says what was tried
    and what to install."""


_MESA = re.compile(r"^\s*(?P<src>\d+):(?P<line>\d+)\((?P<col>\d+)\):\s*(?:preprocessor\s+)?(?P<kind>error|warning)"
                   r"\s*:?\s*(?P<msg>.*)$",
                   re.IGNORECASE)
_NVIDIA = re.compile(r"^\s*(?P<src>\d+)\((?P<line>\d+)\)\s*:\s*(?P<kind>error|warning)\s*(?:[A-Z]\d+)?\s*:\s*(?P<msg>.*)$",
                     re.IGNORECASE)
_ANGLE = re.compile(r"^\s*(?P<kind>ERROR|WARNING):\s*(?P<src>\d+):(?P<line>\d+):\s*(?P<msg>.*)$", re.IGNORECASE)
_FORMATS = (_MESA, _NVIDIA, _ANGLE)


@dataclass
class LogEntry:
    """One diagnostic of a driver log, with the line as the driver numbered it."""

    line: int | None
    column: int | None
    kind: str            # 'error' | 'warning'
    message: str


def _clean(message: str) -> str:
    # Mesa quotes as `name'; show 'name'. ANGLE writes "'x' : undeclared identifier".
    message = re.sub(r"`([^'`]*)'", r"'\1'", message.strip())
    message = re.sub(r"\s+:\s+", ": ", message)
    return message


def parse_log(log: str) -> list[LogEntry]:
    """Every diagnostic in a compiler log, errors and warnings, in order.
    Lines that match no known format are kept as entries without a line."""
    entries: list[LogEntry] = []
    for raw in log.splitlines():
        if not raw.strip():
            continue
        for pattern in _FORMATS:
            m = pattern.match(raw)
            if m:
                col = m.groupdict().get("col")
                entries.append(LogEntry(int(m["line"]), int(col) if col else None,
                                        m["kind"].lower(), _clean(m["msg"])))
                break
        else:
            text = raw.strip()
            kind = "warning" if text.lower().startswith("warning") else "error"
            text = re.sub(r"^(error|warning)\s*:\s*", "", text, flags=re.IGNORECASE)
            entries.append(LogEntry(None, None, kind, _clean(text)))
    return entries


class ShaderError(ToonshadeError, ValueError):
    """A shader did not compile or the program did not link.

    ``stage`` is ``'vertex'`` or ``'fragment'`` (``'link'`` when the two
    stages do not fit together), ``line``/``column`` are 1-based positions in
    the source the user wrote (``column`` is ``None`` where the driver does
    not report one), ``message`` is the driver's own words, ``source`` names
    the file when there is one, ``log`` holds the driver's whole log.
    ``str()`` reads ``fragment shader, line 12: 'vNormall' undeclared``.
    """

    def __init__(self, stage: str, line: int | None, column: int | None, message: str,
                 source: str | None = None, log: str = ""):
        self.stage = stage
        self.line = line
        self.column = column
        self.message = message
        self.source = source
        self.log = log
        super().__init__(self._text())

    def _text(self) -> str:
        where = "program link" if self.stage == "link" else f"{self.stage} shader"
        if self.source:
            where = f"{self.source}: {where}"
        if self.line is not None:
            where += f", line {self.line}"
        return f"{where}: {self.message}"

    @classmethod
    def from_log(cls, stage: str, log: str, prefix_lines: int = 0, source: str | None = None,
                 user_lines: int | None = None) -> "ShaderError":
        """The first error of a driver log, its line moved back by
        ``prefix_lines`` (the preamble in front of the user's text). An error
        the driver places inside the preamble is reported without a line."""
        entries = parse_log(log)
        errors = [e for e in entries if e.kind == "error"] or entries
        if not errors:
            return cls(stage, None, None, log.strip() or "compilation failed", source, log)
        first = errors[0]
        line = first.line
        if line is not None:
            line -= prefix_lines
            if line < 1 or (user_lines is not None and line > user_lines + 1):
                line = None
        return cls(stage, line, first.column if line is not None else None, first.message, source, log)


_MODERNGL_STAGES = {
    "vertex_shader": "vertex", "fragment_shader": "fragment", "geometry_shader": "geometry",
    "tess_control_shader": "tess_control", "tess_evaluation_shader": "tess_evaluation",
    "compute_shader": "compute", "program": "link",
}


def split_moderngl_error(text: str) -> tuple[str, str]:
    """moderngl reports ``GLSL Compiler failed\\n\\nfragment_shader\\n=====\\n<log>``;
    return (stage, log)."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        key = line.strip().lower()
        if key in _MODERNGL_STAGES and i + 1 < len(lines) and set(lines[i + 1].strip()) == {"="}:
            return _MODERNGL_STAGES[key], "\n".join(lines[i + 2:]).strip()
    stage = "link" if "linker" in text.lower() else "fragment"
    return stage, text.strip()
