"""What the diagnostic commands share: the article's flight speed, JSON output (written
through, images.writing) and the pictures' helpers (enlarging, overlays, colour scales). PNG
writing is the core's (bloom_passage/images.py)."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from ..images import STDOUT, writing
from ..state import DEFAULT_SPEED

# The article measured its flicker and its temporal figures at its flight speed, which is
# the page's default (the manifest's DEFAULT_SPEED).
ARTICLE_SPEED = DEFAULT_SPEED


def _jsonable(value):
    """`value` as JSON holds it: a typed result by its to_json() or its fields (each field in
    turn, so a result inside another is written its own way), arrays as lists, NaN and the
    infinities as null."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        if hasattr(value, "to_json"):
            return _jsonable(value.to_json())
        return {f.name: _jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else None
    return value


def write_json(path, payload: dict) -> Path:
    """The payload as JSON in `path` (images.writing: a symlink's target, a FIFO, `-` for stdout)."""
    text = json.dumps(_jsonable(payload), indent=2) + "\n"
    with writing(path, text=True) as handle:
        handle.write(text)
    return Path(path) if str(path) != STDOUT else Path("<stdout>")


def upscale(image: np.ndarray, min_width: int = 480) -> np.ndarray:
    """Whole-pixel enlargement so small diagnostic maps stay legible (pixels stay square)."""
    factor = max(1, -(-min_width // image.shape[1]))
    return np.repeat(np.repeat(image, factor, axis=0), factor, axis=1)


def overlay(base_lum: np.ndarray, weight: np.ndarray, colormap: str = "inferno") -> np.ndarray:
    """A dimmed grey frame with `weight` (0..1 per pixel) painted over it in a colormap."""
    from matplotlib import colormaps

    grey = np.clip(np.asarray(base_lum, dtype=np.float64) / 255.0, 0.0, 1.0) * 0.45
    weight = np.clip(np.asarray(weight, dtype=np.float64), 0.0, 1.0)
    colour = colormaps[colormap](weight)[..., :3]
    alpha = np.where(weight > 0, 0.35 + 0.65 * weight, 0.0)[..., None]
    rgb = grey[..., None] * (1.0 - alpha) + colour * alpha
    return (np.clip(rgb, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def colour_scale(values: np.ndarray, vmax: float, colormap: str = "viridis") -> np.ndarray:
    from matplotlib import colormaps

    scaled = np.clip(np.asarray(values, dtype=np.float64) / max(vmax, 1e-12), 0.0, 1.0)
    return (colormaps[colormap](scaled)[..., :3] * 255.0 + 0.5).astype(np.uint8)
