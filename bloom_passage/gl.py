"""The one place a GL context is created (headless EGL on Mesa, or any EGL driver)."""

from __future__ import annotations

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
