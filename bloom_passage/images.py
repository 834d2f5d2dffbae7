"""Files written whole: a temporary file beside the target, renamed over it only when the
write has finished, so an interrupted or failed write leaves no partial file (replacing);
and PNG images written that way (save_png), for `render` and the diagnostics alike."""

from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path

import numpy as np


@contextlib.contextmanager
def replacing(path: Path):
    """A temporary file in path's folder (made if missing) that becomes `path` only if the
    block finishes."""
    path.parent.mkdir(parents=True, exist_ok=True)
    # Not mkstemp: its file is private (0600); this one gets the usual permissions.
    part = path.parent / f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}.part"
    try:
        yield part
        os.replace(part, path)
    except BaseException:
        with contextlib.suppress(OSError):
            part.unlink()
        raise


def save_png(image: np.ndarray, path) -> Path:
    """The image as PNG (the commands accept only .png names for images)."""
    from PIL import Image

    path = Path(path)
    with replacing(path) as part:
        Image.fromarray(np.ascontiguousarray(image)).save(part, format="PNG")
    return path
