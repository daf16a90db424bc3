"""The GPU caches are bounded (issue 12): programs and scratch targets live in
LRU caches of a stated size, released as they fall out, and a strict
set_uniform catches misspelt names."""
from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest

from toonshade import Renderer
from toonshade.gl.program import UnknownUniformError, set_uniform
from toonshade.gl.resources import LRU, PROGRAM_CACHE_SIZE, TARGET_CACHE_SIZE
from toonshade.styles import resolve_style
from toonshade.styles.toon_pipeline import ToonPipeline

from test_styles_lines import sphere_mesh


def resident_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def test_lru_releases_what_falls_out():
    released = []
    cache = LRU(2, released.append)
    cache.put("a", 1)
    cache.put("b", 2)
    assert cache.get("a") == 1                     # now "b" is the least recently used
    cache.put("c", 3)
    assert released == [2] and "b" not in cache and len(cache) == 2
    cache.put("a", 4)                              # a replaced value is released too
    assert released == [2, 1]
    cache.clear()
    assert sorted(released) == [1, 2, 3, 4] and len(cache) == 0


def test_a_thousand_parameter_sets_keep_programs_and_memory_bounded(monkeypatch):
    """Every set a new tone.rim (and one of ten lines.width), drawn with the
    constants build (a geometry program per set, a line program per width):
    the program count stays at the bound, resident memory flat, and a set
    drawn again after its programs were evicted gives the same pixels."""
    monkeypatch.setattr(ToonPipeline, "constants", "constants")
    mesh = sphere_mesh(24, 12)
    cel = resolve_style("cel")

    def style(i: int):
        return cel.replace(tone=dataclasses.replace(cel.tone, rim=0.05 + i * 0.0009),
                           lines=dataclasses.replace(cel.lines, width=0.5 + (i % 10) * 0.25))

    with Renderer(64, 64) as r:
        first = r.render(mesh, style=style(0))
        start = resident_mb()
        most = 0
        for i in range(1, 1000):
            r.render(mesh, style=style(i))
            most = max(most, r.gpu.program_count)
            if i == 500:
                half = resident_mb()
        grown, late = resident_mb() - start, resident_mb() - half
        again = r.render(mesh, style=style(0))
    assert most <= PROGRAM_CACHE_SIZE
    assert most >= PROGRAM_CACHE_SIZE - 1, "the sets should have filled the cache"
    assert grown < 150, f"resident memory grew by {grown:.0f} MB over 1,000 parameter sets"
    assert late < 30, f"resident memory grew by {late:.0f} MB over the last 500 sets (the cache was full)"
    assert np.array_equal(first, again), "a set drawn again after eviction gives the same pixels"


def test_scratch_targets_are_bounded_and_released():
    with Renderer(16, 16) as r:
        gpu = r.gpu
        first = gpu.scratch("t0", (4, 4))
        for i in range(1, TARGET_CACHE_SIZE + 5):
            gpu.scratch(f"t{i}", (4, 4))
        assert len(gpu._scratch) == TARGET_CACHE_SIZE and "t0" not in gpu._scratch
        again = gpu.scratch("t0", (4, 4))
        assert again[2] is not first[2], "an evicted target is made afresh"


def test_misspelt_uniform_names_raise_in_debug_only(monkeypatch):
    with Renderer(16, 16) as r:
        prog = r.gpu.program("mesh.vert.glsl", "diffuse.frag.glsl")
        monkeypatch.setenv("TOONSHADE_DEBUG", "1")
        set_uniform(prog, "uAmbient", 0.5)                # declared and used
        set_uniform(prog, "uBaseColor", (1.0, 0.0, 0.0))  # declared (material.glsl)
        with pytest.raises(UnknownUniformError, match="uAmbeint"):
            set_uniform(prog, "uAmbeint", 0.5)
        monkeypatch.setenv("TOONSHADE_DEBUG", "0")
        set_uniform(prog, "uAmbeint", 0.5)                # silent for users


def test_an_optimised_away_uniform_is_not_a_misspelling(monkeypatch):
    """Declared but unused (the compiler removes it): silent even in debug, as
    for a user's protocol shader."""
    from toonshade.gl.program import compile_program
    vs = "#version 330\nin vec3 position;\nvoid main() { gl_Position = vec4(position, 1.0); }\n"
    fs = ("#version 330\nuniform float unused;\nuniform vec4 tint;\nout vec4 c;\n"
          "void main() { c = tint; }\n")
    monkeypatch.setenv("TOONSHADE_DEBUG", "1")
    with Renderer(16, 16) as r:
        prog = compile_program(r.ctx, vs, fs)
        assert prog.get("unused", None) is None
        set_uniform(prog, "unused", 1.0)
        set_uniform(prog, "tint", (1.0, 1.0, 1.0, 1.0))
        with pytest.raises(UnknownUniformError):
            set_uniform(prog, "tnit", (1.0, 1.0, 1.0, 1.0))


def test_per_context_objects_go_with_their_context():
    """The line engine's helpers outside a Renderer (depth pass, ribbons) are kept per context
    object, made once, and freed with it (no id(ctx) key holding a released context)."""
    import gc
    import weakref

    from toonshade.gl.context import create_context, current
    from toonshade.gl.resources import per_context
    from toonshade.lines import DepthPass
    from toonshade.lines.ribbons import RibbonRenderer, ribbon_renderer
    ctx = create_context()
    with current(ctx):
        made = []
        first = per_context(ctx, "probe", lambda c: made.append(1) or object())
        assert per_context(ctx, "probe", lambda c: made.append(1) or object()) is first and len(made) == 1
        ribbons = ribbon_renderer(ctx)
        assert ribbon_renderer(ctx) is ribbons and isinstance(ribbons, RibbonRenderer)
        depth = per_context(ctx, DepthPass, DepthPass)
    kept = weakref.ref(depth)
    ctx.release()
    del ctx, first, ribbons, depth
    for _ in range(3):
        gc.collect()
    assert kept() is None
