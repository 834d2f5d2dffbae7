"""What the video tests read back, in one home: decode (every frame a video file stores, and
its stream description), png_frames (the frames a `render --frames` folder holds) and
interrupt_video (a `video` run stopped by Ctrl-C once its encoder has started). Used by
tests/test_video.py, tests/test_parallel_ray.py and tests/test_browser_record.py."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from interrupt import Child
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


def interrupt_video(args: list[str], folder: Path, settle: float, env=None) -> tuple[int, str]:
    """Run `bloom-passage video ARGS` writing into `folder`, send it SIGINT `settle` seconds
    after its encoder's partial file appears (tests/interrupt.Child), and return its exit code
    and stderr."""
    started = lambda: any(".partial." in p.name for p in folder.iterdir())  # noqa: E731
    with Child([sys.executable, "-m", "bloom_passage", "video", *args], ready=started, env=env) as child:
        stopped = child.interrupt(settle=settle)
    return stopped.returncode, stopped.stderr
