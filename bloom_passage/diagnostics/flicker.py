"""`bloom-passage flicker`: temporal popping on a fixed-clock sequence (SPEC §10).

Frames k = 0..N-1 are rendered at time k*dt with the camera at z + speed*k*dt, converted to
Rec.709 luminance 0-255, and measured by metrics.flicker_metrics: popPct is the share of
pixels whose second difference |L(k+1) - 2L(k) + L(k-1)| exceeds 12, d1 and d2 the mean
absolute first and second differences. A smoothly moving signal has d2 well below d1; a
hard edge that jumps whole pixels has d2 = 2 d1, which is what a strobing petal edge does.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import parallel
from ..progress import progress
from .common import ARTICLE_SPEED
from .metrics import POP_THRESHOLD, FlickerAccumulator, FlickerResult, luminance

SWEEP_FPS = (60.0, 240.0, 960.0)
SWEEP_SPEEDS = (0.0, 0.35, 0.55, ARTICLE_SPEED)

# The article's figures (765x595), printed beside ours.
ARTICLE_DT = {60.0: (1.87, 2.90, 1.55, 4.73), 240.0: (0.62, 0.67, 1.09, 1.19), 960.0: (0.185, 0.177, 0.96, 0.22)}
ARTICLE_SPEED_POP = {0.0: 0.03, 0.35: 0.94, 0.55: 3.49, ARTICLE_SPEED: 4.28}


@dataclass
class FlickerRun:
    result: FlickerResult
    middle: np.ndarray | None  # luminance of the middle frame, when asked for


@dataclass
class DtRow:
    """A row of the dt table: the clock, its frame count and the figures."""

    fps: float
    frames: int
    result: FlickerResult

    def to_json(self) -> dict:
        return {"fps": self.fps, "dt": 1.0 / self.fps, **self.result.to_json()}


@dataclass
class SpeedRow:
    """A row of the speed table: the speed and the figures."""

    speed: float
    result: FlickerResult

    def to_json(self) -> dict:
        return {"speed": self.speed, **self.result.to_json()}


def measure(
    state,
    frames: int,
    fps: float,
    defines=None,
    threshold: float = POP_THRESHOLD,
    desc: str = "flicker",
    keep_frame: bool = False,
    pipeline: str = "raw",
    warmup: int = 0,
) -> FlickerRun:
    """Render the sequence on its fixed clock (a temporal one after `warmup` frames of
    flight) and measure it."""

    images = parallel.frames(state, frames, fps, pipeline=pipeline, defines=defines, warmup=warmup)
    acc = FlickerAccumulator(threshold)
    middle = None
    for index, image in enumerate(progress(images, frames, desc, unit="frame")):
        lum = luminance(image)
        acc.add(lum)
        if keep_frame and index == frames // 2:
            middle = lum
    return FlickerRun(acc.result(), middle)


def dt_frames(frames_at_60: int, fps: float) -> int:
    """Frames at `fps` covering the flight time of frames_at_60 frames at 1/60 s."""
    return round((frames_at_60 - 1) / 60.0 * fps) + 1


def sweep_dt(
    state, frames_at_60: int, defines=None, threshold: float = POP_THRESHOLD, pipeline: str = "raw", warmup: int = 0
) -> list[DtRow]:
    """The article's dt table. Every run covers the same stretch of flight (the duration of
    frames_at_60 frames at 1/60 s), so only the sampling rate changes, not the scene."""
    rows = []
    for fps in SWEEP_FPS:
        frames = dt_frames(frames_at_60, fps)
        run = measure(
            state,
            frames,
            fps,
            defines,
            threshold=threshold,
            desc=f"dt 1/{fps:g}",
            pipeline=pipeline,
            warmup=warmup,
        )
        rows.append(DtRow(fps, frames, run.result))
    return rows


def sweep_speed(
    state,
    frames: int,
    fps: float,
    defines=None,
    threshold: float = POP_THRESHOLD,
    pipeline: str = "raw",
    warmup: int = 0,
) -> list[SpeedRow]:
    rows = []
    for speed in SWEEP_SPEEDS:
        run = measure(
            replace(state, speed=speed),
            frames,
            fps,
            defines,
            threshold=threshold,
            desc=f"speed {speed:g}",
            pipeline=pipeline,
            warmup=warmup,
        )
        rows.append(SpeedRow(speed, run.result))
    return rows
