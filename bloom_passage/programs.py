"""Compiling the manifest's programs on the shared context, with errors mapped to file:line."""

from __future__ import annotations

import functools
from collections.abc import Mapping
from pathlib import Path

from .assembly import ShaderCompileError, assemble_program
from .gl import get_context
from .resources import shader_dir


def _explain(exc: Exception, vertex, fragment) -> str:
    log = str(exc)
    lower = log.lower()
    if "fragment_shader" in lower:
        return fragment.explain(log.split("fragment_shader", 1)[1], "fragment")
    if "vertex_shader" in lower:
        return vertex.explain(log.split("vertex_shader", 1)[1], "vertex")
    return f"link: {log.strip()}"


@functools.lru_cache(maxsize=32)
def _compile(program: str, define_items: tuple, directory: Path):
    import moderngl

    ctx = get_context()
    vertex, fragment = assemble_program(program, dict(define_items), directory)
    try:
        return ctx.program(vertex_shader=vertex.text, fragment_shader=fragment.text)
    except moderngl.Error as exc:
        raise ShaderCompileError(_explain(exc, vertex, fragment)) from None


def get_program(program: str, defines: Mapping[str, object] | None = None):
    """A compiled program, cached by its name, defines and shader folder (which
    BLOOM_PASSAGE_SHADER_DIR may point at a working copy)."""
    return _compile(program, tuple(sorted((defines or {}).items())), shader_dir())


def set_uniforms(prog, values: Mapping[str, object]) -> None:
    # A uniform the compiler optimised away is simply absent; that is not an error.
    for name, value in values.items():
        if name in prog:
            prog[name].value = value
