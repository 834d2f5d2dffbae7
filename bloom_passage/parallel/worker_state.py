"""What a process keeps between tasks: its compiled Renderer and Pipeline for given defines
(renderer_for, pipeline_for: made once per process, so a worker compiles each program once
and renders many tasks with it), the defines as a hashable tuple (define_items), and the
digest of the code a process renders with (code_digest: a worker's must be the driver's).

Uses renderer.Renderer, pipeline.Pipeline and resources.shader_dir, imported when first
needed (a Ray worker imports this module before it has a GL context)."""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent.parent  # bloom_passage/: its Python files are in the digest


def define_items(defines) -> tuple:
    """A defines mapping (or None) as a sorted tuple of (name, value): a task's field, and a
    cache key."""
    return tuple(sorted(dict(defines or {}).items()))


@functools.lru_cache(maxsize=16)
def _renderer(items: tuple):
    from ..renderer import Renderer

    return Renderer(defines=dict(items))


def renderer_for(defines=None):
    """This process's Renderer for these defines (made, and its programs compiled, once)."""
    return _renderer(define_items(defines))


@functools.lru_cache(maxsize=4)
def _pipeline(name: str, items: tuple, shutter_angle: float):
    from ..pipeline import Pipeline

    return Pipeline(name, dict(items), shutter_angle=shutter_angle)


def pipeline_for(name: str, defines=None, shutter_angle: float | None = None):
    """This process's Pipeline of that name and defines (its history reset by the caller)."""
    from ..pipeline import DEFAULT_SHUTTER_ANGLE

    return _pipeline(
        name, define_items(defines), DEFAULT_SHUTTER_ANGLE if shutter_angle is None else float(shutter_angle)
    )


def code_digest() -> str:
    """sha256 of the shader folder's files and the package's Python files (names and bytes):
    a worker whose digest differs from the driver's would render other frames."""
    from ..resources import shader_dir

    digest = hashlib.sha256()
    for root, pattern in ((shader_dir(), "*"), (PACKAGE_DIR, "*.py")):
        for path in sorted(p for p in root.rglob(pattern) if p.is_file() and "__pycache__" not in p.parts):
            digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]
