"""The one place a GL context is created (headless EGL on Mesa, or any EGL driver), and the
GL fences (ctypes through eglGetProcAddress: moderngl has none) that let a wait be interrupted."""

from __future__ import annotations

import ctypes
import ctypes.util
import functools


class GLUnavailable(RuntimeError):
    """No headless OpenGL: the message names what is missing."""


def _missing_library() -> str | None:
    for lib, package in (("EGL", "libegl1 (and libegl-mesa0)"), ("GL", "libgl1 / libopengl0"), ("gbm", "libgbm1")):
        if ctypes.util.find_library(lib) is None:
            return f"lib{lib}.so ({package})"
    return None


@functools.lru_cache(maxsize=1)
def get_context():
    """A standalone EGL context, shared by the renderer and the probe within a process."""
    return create_context()


def create_context():
    import moderngl

    missing = _missing_library()
    if missing:
        raise GLUnavailable(
            f"no headless OpenGL: system library {missing} is not installed "
            "(Debian: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri)"
        )
    try:
        ctx = moderngl.create_context(standalone=True, backend="egl", require=330)
    except Exception as exc:  # noqa: BLE001 - moderngl raises plain Exception for EGL failures
        raise GLUnavailable(
            f"no headless OpenGL: EGL context creation failed ({exc}); "
            "install Mesa's EGL driver (libegl-mesa0, libgl1-mesa-dri)"
        ) from None
    return ctx


def renderer_string() -> str:
    ctx = get_context()
    return f"{ctx.info.get('GL_RENDERER', '?')} / {ctx.info.get('GL_VERSION', '?')}"


# A fence is polled every FENCE_POLL_NS (finish_interruptibly), so Ctrl-C lands within a poll
# even while a draw runs (the renderer's tiles, renderer.draw_tiled).
FENCE_POLL_NS = 50_000_000
_GL_SYNC_GPU_COMMANDS_COMPLETE, _GL_SYNC_FLUSH_COMMANDS_BIT = 0x9117, 0x1
_GL_TIMEOUT_EXPIRED, _GL_WAIT_FAILED = 0x911B, 0x911D


@functools.lru_cache(maxsize=1)
def _sync_functions():
    """glFenceSync, glClientWaitSync and glDeleteSync of the current EGL context (ctypes,
    through eglGetProcAddress; moderngl has no fences), or None where EGL lacks them."""
    try:
        egl = ctypes.CDLL(ctypes.util.find_library("EGL") or "libEGL.so.1")
        lookup = egl.eglGetProcAddress
    except (OSError, AttributeError):
        return None
    lookup.restype, lookup.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
    types = {
        b"glFenceSync": ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_uint, ctypes.c_uint),
        b"glClientWaitSync": ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_void_p, ctypes.c_uint, ctypes.c_uint64),
        b"glDeleteSync": ctypes.CFUNCTYPE(None, ctypes.c_void_p),
    }
    addresses = {name: lookup(name) for name in types}
    if not all(addresses.values()):
        return None
    return tuple(types[name](addresses[name]) for name in types)


def finish_interruptibly(ctx) -> None:
    """Wait until the GL commands issued so far are done, as ctx.finish() does, but on a
    fence polled every FENCE_POLL_NS, so Python can raise KeyboardInterrupt between polls
    (glFinish holds the interpreter until the work is done). Falls back to ctx.finish()."""
    functions = _sync_functions()
    fence = functions[0](_GL_SYNC_GPU_COMMANDS_COMPLETE, 0) if functions else None
    if not fence:
        ctx.finish()
        return
    _, wait, delete = functions
    try:
        while True:
            status = wait(fence, _GL_SYNC_FLUSH_COMMANDS_BIT, FENCE_POLL_NS)
            if status == _GL_WAIT_FAILED:
                ctx.finish()
            if status != _GL_TIMEOUT_EXPIRED:
                return
    finally:
        delete(fence)
