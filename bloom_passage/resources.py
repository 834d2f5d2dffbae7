"""Where the shader and page files are, for a source checkout and for an installed wheel."""

from __future__ import annotations

import os
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


class ShaderFolderError(RuntimeError):
    """The shader folder, or a file in it, is missing or malformed: an environment problem
    (the CLI exits 1 with this one line), not a bad option."""


def _locate(name: str) -> Path:
    # An installed wheel carries the folders inside the package (pyproject force-include);
    # a checkout or an editable install keeps them at the repository root.
    for candidate in (_PACKAGE / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise ShaderFolderError(f"bloom_passage: cannot find the '{name}' folder next to {_PACKAGE}")


def shader_dir() -> Path:
    """The GLSL folder; BLOOM_PASSAGE_SHADER_DIR points it at a working copy to try edits."""
    override = os.environ.get("BLOOM_PASSAGE_SHADER_DIR")
    if override:
        path = Path(override)
        if not path.is_dir():
            raise ShaderFolderError(f"BLOOM_PASSAGE_SHADER_DIR={override}: no such folder")
        if not (path / "manifest.json").is_file():
            raise ShaderFolderError(f"BLOOM_PASSAGE_SHADER_DIR={override}: no manifest.json there")
        return path
    return _locate("shaders")


def web_dir() -> Path:
    return _locate("web")
