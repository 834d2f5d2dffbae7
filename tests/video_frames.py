"""What the video tests read back, in one home: decode (every frame a video file stores, and
its stream description), png_frames (the frames a `render --frames` folder holds) and
interrupt_video (a `video` run stopped by Ctrl-C once its encoder has started). Used by
tests/test_video.py, tests/test_parallel_ray.py and tests/test_browser_record.py."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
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


def interrupt_video(args: list[str], folder: Path, settle: float, env=None) -> tuple[int, str]:
    """Run `bloom-passage video ARGS` writing into `folder`, send it SIGINT `settle` seconds
    after its encoder's partial file appears, and return its exit code and stderr. The child
    gets SIGINT's default handling even when the tests run in a background job."""
    process = subprocess.Popen(
        [sys.executable, "-m", "bloom_passage", "video", *args],
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.monotonic() + 120
        while not any(".partial." in p.name for p in folder.iterdir()):
            assert process.poll() is None, process.communicate()[1]
            assert time.monotonic() < deadline, "the encoder never started"
            time.sleep(0.05)
        time.sleep(settle)
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    return process.returncode, stderr
