"""The GL state a pass draws with, set in one place.

Every frame starts from :func:`reset` (the Renderer calls it before a style
draws); a pass then says what it is: :func:`solid` for geometry (depth test,
back faces culled, counter-clockwise front as in three.js), :func:`flat` for
full-screen and 2D passes, :func:`over` for alpha blending onto what is there.
"""
from __future__ import annotations

import moderngl

#: source over destination, alpha included (straight alpha): lines and overlays
OVER = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)


def reset(ctx: "moderngl.Context") -> None:
    """No blending, no depth test, no culling, no scissor, default blend function."""
    ctx.disable(moderngl.BLEND | moderngl.DEPTH_TEST | moderngl.CULL_FACE)
    ctx.blend_func = moderngl.DEFAULT_BLENDING
    ctx.scissor = None


def solid(ctx: "moderngl.Context", depth_func: str = "<=", cull: bool = True) -> None:
    """Opaque geometry: depth test with ``depth_func``, back faces culled
    (front = counter-clockwise) unless ``cull`` is False, no blending."""
    ctx.disable(moderngl.BLEND)
    ctx.enable(moderngl.DEPTH_TEST)
    ctx.depth_func = depth_func
    if cull:
        ctx.enable(moderngl.CULL_FACE)
        ctx.front_face = "ccw"
        ctx.cull_face = "back"
    else:
        ctx.disable(moderngl.CULL_FACE)


def flat(ctx: "moderngl.Context") -> None:
    """A full-screen or 2D pass: no depth test, no culling, no blending."""
    ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)


def over(ctx: "moderngl.Context") -> None:
    """Blend what is drawn over what is there (:data:`OVER`), no depth test."""
    ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
    ctx.enable(moderngl.BLEND)
    ctx.blend_func = OVER


__all__ = ["OVER", "flat", "over", "reset", "solid"]
