"""Bloom Passage: a volumetric flower cavern, rendered from the same GLSL in WebGL2 and headlessly."""

__version__ = "0.1.0"
