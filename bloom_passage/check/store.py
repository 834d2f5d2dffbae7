"""The check's cache of the baseline's views (BLOOM_PASSAGE_CACHE/check/): a view's figures
(JSON) and frames (NPZ), keyed by the tree's shader digest, the suite's run settings, the GL
renderer, the view and what was measured, so that a second check against the same baseline
renders only the candidate."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from .. import cache
from .suite import Suite, View

CACHE_KIND = "check"


def cache_key(digest: str, suite: Suite, renderer: str, view: View, what: str) -> str:
    payload = {"digest": digest, "suite": suite.digest(), "renderer": renderer, "view": view.key(), "what": what}
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:24]


def _paths(key: str) -> tuple[Path, Path]:
    folder = cache.location() / CACHE_KIND
    return folder / f"{key}.json", folder / f"{key}.npz"


def store(key: str, figures: dict | None, frames: dict) -> None:
    """Keep a baseline view's figures and frames in the cache (each renamed into place, whole)."""
    json_path, npz_path = _paths(key)
    try:
        json_path.parent.mkdir(parents=True, exist_ok=True)
        part = npz_path.with_name(f".{key}.{os.getpid()}.part.npz")
        np.savez(part, **frames)
        os.replace(part, npz_path)
        if figures is not None:
            part = json_path.with_name(f".{key}.{os.getpid()}.part")
            part.write_text(json.dumps(figures))
            os.replace(part, json_path)
    except OSError as exc:
        cache.warn(f"{json_path.parent}: the check's baseline figures not stored ({exc.strerror or exc})")


def load(key: str, want_figures: bool) -> tuple[dict | None, dict | None]:
    json_path, npz_path = _paths(key)
    try:
        figures = json.loads(json_path.read_text()) if want_figures else None
        with np.load(npz_path) as data:
            frames = {name: data[name] for name in data.files}
        return figures, frames
    except (OSError, ValueError, KeyError, EOFError):
        return None, None
