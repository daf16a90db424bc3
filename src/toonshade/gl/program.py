"""Building GL programs: composing toonshade's own ``.glsl`` files, and
compiling any source into a program with errors as :class:`ShaderError`.

Composition of built-in shaders: a file may contain ``#include "name.glsl"``
lines (resolved in the same search path, each file included once; a name
ending ``.params.glsl`` is a generated parameter table, see
:mod:`toonshade.gl.params`, or text the caller passes in ``sources``), and
:meth:`ShaderLibrary.program` puts ``#version 330 core`` and one
``#define NAME VALUE`` per entry of ``defines`` in front, so variants of one
shader are chosen with ``#ifdef`` instead of copies. Errors in composed text
are reported in the file and line they come from.
"""
from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Iterable, Mapping

import moderngl
import numpy as np

from .dialect import VERSION
from .errors import ShaderError, split_moderngl_error

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$')
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def source_names(*sources: str) -> frozenset[str]:
    """Every identifier in shader source text (what a uniform name may be)."""
    return frozenset(name for text in sources for name in _IDENTIFIER.findall(text))


def debug() -> bool:
    """``TOONSHADE_DEBUG=1`` (the test suite sets it): misspelt uniform names raise."""
    return os.environ.get("TOONSHADE_DEBUG", "") not in ("", "0")


def compile_program(ctx: moderngl.Context, vertex: str, fragment: str, *,
                    vertex_offset: int = 0, fragment_offset: int = 0,
                    vertex_lines: int | None = None, fragment_lines: int | None = None,
                    vertex_name: str | None = None, fragment_name: str | None = None,
                    line_maps: Mapping[str, list[tuple[str, int]]] | None = None) -> moderngl.Program:
    """``ctx.program(...)``, with a compile or link failure raised as
    :class:`ShaderError`. ``*_offset`` is the number of preamble lines in front
    of the user's line 1; ``line_maps`` (stage -> per-line (file, line)) maps
    composed text back to its files instead."""
    try:
        prog = ctx.program(vertex_shader=vertex, fragment_shader=fragment)
        prog.extra = {"names": source_names(vertex, fragment)}     # for set_uniform's check
        return prog
    except moderngl.Error as exc:
        stage, log = split_moderngl_error(str(exc))
        if stage == "link":
            err = ShaderError.from_log("link", log)
            names = f"{vertex_name} + {fragment_name}" if vertex_name and fragment_name else None
            raise ShaderError("link", None, None, err.message, names, log) from None
        offset, count, name = ((vertex_offset, vertex_lines, vertex_name) if stage == "vertex"
                               else (fragment_offset, fragment_lines, fragment_name))
        err = ShaderError.from_log(stage, log, offset, name, count)
        if line_maps and stage in line_maps:
            first = ShaderError.from_log(stage, log, 0)
            if first.line is not None and 0 < first.line <= len(line_maps[stage]):
                file, line = line_maps[stage][first.line - 1]
                err = ShaderError(stage, line, first.column, first.message, file, log)
        raise err from None


class ShaderLibrary:
    """toonshade's own shader files, found in ``dirs`` (first match wins)."""

    def __init__(self, dirs: Iterable[str | Path]):
        self.dirs = [Path(d) for d in dirs]

    def find(self, name: str) -> Path:
        for d in self.dirs:
            path = Path(d) / name
            if path.is_file():
                return path
        raise FileNotFoundError(f"shader file {name!r} not found in {', '.join(map(str, self.dirs))}")

    def compose(self, name: str, defines: Mapping[str, object] | None = None,
                sources: Mapping[str, str] | None = None) -> tuple[str, list[tuple[str, int]]]:
        """(text, line map): version line, defines, then the file with its
        includes expanded. ``line_map[i]`` is the (file, line) of line i+1.
        ``sources`` (include name -> text) are included instead of files; a
        parameter table's include not among them is its uniform build."""
        from .params import uniform_source
        out: list[str] = [VERSION]
        where: list[tuple[str, int]] = [("<preamble>", 1)]
        for key, value in (defines or {}).items():
            if value is False or value is None:
                continue
            out.append(f"#define {key}" if value is True else f"#define {key} {value}")
            where.append(("<preamble>", len(out)))
        seen: set[str] = set()

        def expand(include: str) -> None:
            text = (sources or {}).get(include)
            if text is None and include.endswith(".params.glsl"):
                text = uniform_source(include)
            if text is None:
                path = self.find(include)
                key, label, text = str(path), path.name, None
            else:
                key, label = include, include
            if key in seen:
                return
            seen.add(key)
            if text is None:
                text = path.read_text()
            for number, line in enumerate(text.splitlines(), start=1):
                m = _INCLUDE.match(line)
                if m:
                    expand(m.group(1))
                else:
                    out.append(line)
                    where.append((label, number))

        expand(name)
        return "\n".join(out) + "\n", where

    def program(self, ctx: moderngl.Context, vertex: str, fragment: str,
                defines: Mapping[str, object] | None = None,
                sources: Mapping[str, str] | None = None) -> moderngl.Program:
        vs, vmap = self.compose(vertex, defines, sources)
        fs, fmap = self.compose(fragment, defines, sources)
        return compile_program(ctx, vs, fs, vertex_name=vertex, fragment_name=fragment,
                               line_maps={"vertex": vmap, "fragment": fmap})


class UnknownUniformError(KeyError):
    """A uniform name the program's source never mentions (a misspelling)."""


def set_uniform(program: moderngl.Program, name: str, value) -> None:
    """Set a uniform if the program uses it (unused ones are optimised away).
    With ``TOONSHADE_DEBUG=1`` a name the program's source does not contain
    at all raises :class:`UnknownUniformError` (one the compiler optimised away
    does not); use :func:`set_uniform_if_declared` for a uniform that only
    some programs declare."""
    member = program.get(name, None)
    if member is not None:
        member.value = value
    elif debug():
        _check_declared(program, name)


def set_uniform_if_declared(program: moderngl.Program, name: str, value) -> None:
    """Set a uniform if the program has it; never raise (shared set-up code
    that serves programs declaring different subsets)."""
    member = program.get(name, None)
    if member is not None:
        member.value = value


def _check_declared(program: moderngl.Program, name: str) -> None:
    names = program.extra.get("names") if isinstance(program.extra, dict) else None
    if names is not None and name.split("[", 1)[0] not in names:
        raise UnknownUniformError(f"uniform {name!r}: the program's source declares no such name")


def write_matrix(program: moderngl.Program, name: str, matrix) -> None:
    """Upload a numpy matrix (row-major, column vectors) as a GLSL matN, if
    the program has it (shared set-up code: the matrix uniforms a program
    declares among the three.js names)."""
    member = program.get(name, None)
    if member is None:
        return
    member.write(np.ascontiguousarray(np.asarray(matrix, dtype=np.float32).T).tobytes())
