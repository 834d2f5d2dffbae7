"""Bloom Passage: a volumetric flower cavern, rendered from the same GLSL in WebGL2 and headlessly."""

from __future__ import annotations

import importlib.metadata


def version() -> str:
    """The installed distribution's version: pyproject.toml's, its one home, through the
    package metadata."""
    try:
        return importlib.metadata.version("bloom-passage")
    except importlib.metadata.PackageNotFoundError:
        return "unknown (not installed)"


def __getattr__(name: str):
    if name == "__version__":
        return version()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
