"""What a user's shader becomes after the GLSL preprocessor, measured before
the driver sees it.

A few hundred bytes of nested ``#define``\\s expand to millions of
statements, and a driver's compiler then takes gigabytes and minutes. The
size of the expansion is counted here without expanding anything: every
macro's cost (tokens it becomes) is computed once per argument costs, every
line's tokens summed, all ``#if`` branches counted (an upper bound), and
the count saturates at the limit. ``#include`` is refused: the thesis's
dialect (GLSL ES 1.00, three.js r73) has none, and the driver would look
names up on its own.
"""
from __future__ import annotations

import re

from ..mesh.limits import MAX_SHADER_TOKENS
from .errors import ShaderError

_TOKEN = re.compile(r"[A-Za-z_]\w*|\d[\w.]*|\.\d[\w.]*|##|\S")
_DIRECTIVE = re.compile(r"\s*#\s*(\w*)\s*(.*)\Z", re.S)
_DEFINE = re.compile(r"([A-Za-z_]\w*)(\(([^)]*)\))?\s*(.*)\Z", re.S)


class _Macro:
    __slots__ = ("params", "body")

    def __init__(self, params: tuple[str, ...] | None, body: list[str]):
        self.params, self.body = params, body


def _logical_lines(source: str):
    """(line number of its start, text) with backslash-newline continuations joined, comments blanked."""
    source = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group().count("\n") if "\n" in m.group() else " ", source, flags=re.S)
    number, pending, start = 0, "", 1
    for number, line in enumerate(source.split("\n"), 1):
        line = line.split("//", 1)[0]
        if line.endswith("\\"):
            if not pending:
                start = number
            pending += line[:-1] + " "
            continue
        yield (start if pending else number), pending + line
        pending = ""
    if pending:
        yield start, pending


class _Counter:
    def __init__(self, limit: int):
        self.limit = limit
        self.macros: dict[str, _Macro] = {}
        self.memo: dict[tuple, int] = {}

    def cost(self, tokens: list[str], env: dict[str, int], active: frozenset[str]) -> int:
        """Tokens that ``tokens`` become (``env``: parameter -> its argument's cost)."""
        total, i = 0, 0
        while i < len(tokens) and total <= self.limit:
            t = tokens[i]
            i += 1
            if t in env:
                total += env[t]
                continue
            macro = self.macros.get(t)
            if macro is None or t in active:
                total += 1
                continue
            if macro.params is None:
                total += self._expand(t, macro, (), active)
                continue
            if i >= len(tokens) or tokens[i] != "(":
                total += 1                                  # a function-like name without arguments stays
                continue
            args, i = self._arguments(tokens, i)
            costs = tuple(self.cost(a, env, active) for a in args)
            total += self._expand(t, macro, costs, active)
        return min(total, self.limit + 1)

    def _expand(self, name: str, macro: _Macro, costs: tuple[int, ...], active: frozenset[str]) -> int:
        key = (name, id(macro), costs, active)
        cached = self.memo.get(key)
        if cached is None:
            env = dict(zip(macro.params or (), costs))
            for p in (macro.params or ())[len(costs):]:
                env[p] = 0
            cached = self.memo[key] = self.cost(macro.body, env, active | {name})
        return cached

    @staticmethod
    def _arguments(tokens: list[str], i: int) -> tuple[list[list[str]], int]:
        depth, args, current = 0, [], []
        for j in range(i, len(tokens)):
            t = tokens[j]
            if t == "(":
                depth += 1
                if depth == 1:
                    continue
            elif t == ")":
                depth -= 1
                if depth == 0:
                    args.append(current)
                    return args, j + 1
            elif t == "," and depth == 1:
                args.append(current)
                current = []
                continue
            current.append(t)
        args.append(current)
        return args, len(tokens)


def check_user_source(source: str, stage: str, name: str | None = None, limit: int | None = None) -> None:
    """Refuse a user shader whose preprocessed text would pass :data:`MAX_SHADER_TOKENS`
    tokens, or that asks for ``#include``, as a :class:`ShaderError` naming the line."""
    limit = MAX_SHADER_TOKENS if limit is None else limit
    counter = _Counter(limit)
    total = 0
    for number, line in _logical_lines(source):
        directive = _DIRECTIVE.match(line)
        if directive is None:
            total += counter.cost(_TOKEN.findall(line), {}, frozenset())
        else:
            word, rest = directive.groups()
            if word == "include":
                raise ShaderError(stage, number, None, "#include is not available in GLSL ES 1.00 "
                                                       "(the thesis protocol): put the code in the file", name)
            if word == "define":
                match = _DEFINE.match(rest)
                if match is not None:
                    params = tuple(p.strip() for p in match.group(3).split(",")) if match.group(2) else None
                    counter.macros[match.group(1)] = _Macro(params, _TOKEN.findall(match.group(4)))
                total += 1
            elif word == "undef":
                counter.macros.pop(rest.strip(), None)
            elif word in ("if", "elif"):
                total += counter.cost(_TOKEN.findall(rest), {}, frozenset())
        if total > limit:
            raise ShaderError(stage, number, None, f"the preprocessor would expand the shader past "
                                                   f"{limit:,} tokens (its macros nest too deep)", name)
