"""What the diagnostic commands share: march-define options, JSON and picture output."""

from __future__ import annotations

import argparse
import json
import math
import re
from pathlib import Path

import numpy as np

from ..cliutil import finite_float

_DEFINE_NAME = re.compile(r"^BP_[A-Z0-9_]+$")


def define_value(text: str):
    """A define value as the GLSL needs it: ints stay ints, anything with a point is a float."""
    if re.fullmatch(r"[+-]?\d+", text):
        return int(text)
    return finite_float(text)


def define_pair(text: str) -> tuple[str, object]:
    """NAME=VALUE for --define; NAME alone defines a flag such as BP_WALL_STEP_LOCAL_EDGE."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not _DEFINE_NAME.match(name):
        raise argparse.ArgumentTypeError(f"define names look like BP_STEP_FACTOR, got {name!r}")
    return name, (define_value(value.strip()) if sep else 1)


def add_define_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--define", type=define_pair, action="append", default=[], metavar="NAME=VALUE",
                        help="override a march define for this run (repeatable), e.g. "
                             "--define BP_MAX_STEPS=64 or --define BP_WALL_STEP_LOCAL_EDGE")


def defines_from_args(args) -> dict:
    return dict(args.define)


def _jsonable(value):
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
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(_jsonable(payload), indent=2) + "\n")
    return path


def save_png(image: np.ndarray, path) -> Path:
    from PIL import Image

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.ascontiguousarray(image)).save(path)
    return path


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
