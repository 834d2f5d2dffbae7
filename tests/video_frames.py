"""What the video tests read back, in one home: decode (every frame a video file stores, and
its stream description) and png_frames (the frames a `render --frames` folder holds). Used
by tests/test_video.py, tests/test_parallel_ray.py and tests/test_browser_record.py."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image


def decode(path: Path) -> tuple[list[np.ndarray], dict]:
    """Every frame stored in a video file, and its stream description. Videos are decoded
    with each stored frame passed through once (no resampling to a frame rate), so the count
    is the file's own."""
    if path.suffix == ".gif":
        image = Image.open(path)
        frames = []
        for k in range(image.n_frames):
            image.seek(k)
            frames.append(np.asarray(image.convert("RGB")))
        return frames, dict(image.info)
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path), output_params=["-fps_mode", "passthrough"])
    meta = next(reader)
    width, height = meta["size"]
    frames = [np.frombuffer(raw, np.uint8).reshape(height, width, 3) for raw in reader]
    return frames, meta


def png_frames(folder: Path) -> list[np.ndarray]:
    """The RGB frames of a `render --frames` folder (frame_0000.png, frame_0001.png, ...), in
    frame order."""
    return [np.asarray(Image.open(p).convert("RGB")) for p in sorted(Path(folder).glob("frame_*.png"))]
