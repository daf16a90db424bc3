"""The headless OpenGL context, kept apart from every pass that draws with it.

By default an EGL context without any window (Mesa llvmpipe on a CPU-only
machine, the vendor's driver where libglvnd finds one: on a machine with
several EGL devices a hardware one is preferred over a software rasteriser).
``TOONSHADE_GL`` forces a backend: ``egl``, ``egl:N`` (EGL device N) or
``x11`` (GLX, needs ``$DISPLAY``).

A context is current in one thread at a time: :func:`current` makes it
current for a block, in whatever thread the block runs.
"""
from __future__ import annotations

import contextlib
import os
import threading

import moderngl

from .errors import GLUnavailableError

MIN_VERSION = 330
ENV = "TOONSHADE_GL"
_SOFTWARE = ("llvmpipe", "softpipe", "swrast", "swiftshader")
_BACKENDS = ("egl", "x11")
_probe_lock = threading.Lock()
_egl_device: int | None = None        # chosen once per process


def _parse(spec: str) -> tuple[str, int | None]:
    spec = spec.strip().lower()
    name, _, index = spec.partition(":")
    if name not in _BACKENDS:
        raise GLUnavailableError(
            f"{ENV}={spec!r} names no OpenGL backend toonshade knows; use one of: egl, egl:N (device N), x11")
    if index:
        if name != "egl" or not index.isdigit():
            raise GLUnavailableError(f"{ENV}={spec!r}: only egl takes a device number, e.g. egl:1")
        return name, int(index)
    return name, None


def _create(backend: str, device: int | None) -> moderngl.Context:
    kwargs = {} if backend == "x11" else {"backend": backend}   # glcontext's default on Linux is GLX
    if device is not None:
        kwargs["device_index"] = device
    ctx = moderngl.create_standalone_context(require=MIN_VERSION, **kwargs)
    return ctx


def _is_software(ctx: moderngl.Context) -> bool:
    renderer = str(ctx.info.get("GL_RENDERER", "")).lower()
    return any(name in renderer for name in _SOFTWARE)


def _egl_preferred() -> moderngl.Context:
    """EGL device 0, or a later device when 0 is a software rasteriser and a
    later one is not. The choice is remembered for the process."""
    global _egl_device
    with _probe_lock:
        if _egl_device is not None:
            return _create("egl", _egl_device)
        ctx = _create("egl", None)
        if _is_software(ctx):
            for index in range(1, 4):
                try:
                    other = _create("egl", index)
                except Exception:
                    break
                if not _is_software(other):
                    ctx.release()
                    _egl_device = index
                    return other
                other.release()
        _egl_device = 0 if _egl_device is None else _egl_device
        return ctx


def create_context() -> moderngl.Context:
    """A new standalone OpenGL >= 3.3 core context, current in this thread.

    Raises :class:`GLUnavailableError` naming every backend tried, why it
    failed, and what to install.
    """
    forced = os.environ.get(ENV, "").strip()
    if forced:
        attempts = [_parse(forced)]
    else:
        attempts = [("egl", None)] + ([("x11", None)] if os.environ.get("DISPLAY") else [])
    failures = []
    for backend, device in attempts:
        try:
            if backend == "egl" and device is None and not forced:
                return _egl_preferred()
            return _create(backend, device)
        except GLUnavailableError:
            raise
        except Exception as exc:  # glcontext raises bare Exception / ValueError / OSError
            message = " ".join(str(exc).split()) or type(exc).__name__
            name = backend if device is None else f"{backend}:{device}"
            failures.append(f"{name} ({message})")
    tried = "; ".join(failures)
    hint = ("install the headless OpenGL libraries (Debian/Ubuntu: "
            "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri, or run scripts/system-deps.sh), "
            f"or set {ENV}=egl|egl:N|x11 to pick another backend")
    raise GLUnavailableError(f"no OpenGL {MIN_VERSION // 100}.{MIN_VERSION % 100 // 10} context could be created; "
                             f"tried {tried}. To fix: {hint}")


_local = threading.local()


@contextlib.contextmanager
def current(ctx: moderngl.Context):
    """Make ``ctx`` current in this thread for the block, then restore what
    was current. Re-entrant: nested blocks on the same context cost nothing."""
    previous = getattr(_local, "ctx", None)
    if previous is ctx:
        yield ctx
        return
    ctx.__enter__()
    _local.ctx = ctx
    try:
        yield ctx
    finally:
        ctx.__exit__(None, None, None)
        _local.ctx = previous


def describe(ctx: moderngl.Context) -> str:
    """'llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6'."""
    info = ctx.info
    return f"{info.get('GL_RENDERER', '?')}, OpenGL {info.get('GL_VERSION', '?')}"


def max_size(ctx: moderngl.Context) -> int:
    """The largest render target side the driver allows, in pixels."""
    info = ctx.info
    dims = info.get("GL_MAX_VIEWPORT_DIMS", (16384, 16384))
    return int(min(info.get("GL_MAX_TEXTURE_SIZE", 16384), info.get("GL_MAX_RENDERBUFFER_SIZE", 16384),
                   dims[0], dims[1]))
