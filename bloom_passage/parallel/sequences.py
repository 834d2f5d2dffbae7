"""A flight's frames on a backend, the one way every command asks for them: frames (a
pipeline's flight) and film_frames (the film), each checked before any frame or task, and
backend() (InProcess, or RayBackend for a Ray address). On InProcess a flight streams frame
by frame from sequence.render_flight / render_film; on Ray the film and raw frames are a
task each, and a temporal flight is split in contiguous chunks (plan_chunks). Either way the
frames come in order, with the same progress output.

Uses sequence, tasks (the kernels and the chunk plan), in_process and ray_backend."""

from __future__ import annotations

import itertools
from collections.abc import Iterator

import numpy as np

from .. import sequence
from ..progress import progress
from ..state import FieldError, FrameState
from .in_process import InProcess
from .ray_backend import RayBackend
from .tasks import (
    CHUNK_FRAMES,
    SEAM_WARMUP,
    FilmFrame,
    RawFrame,
    TemporalChunk,
    film_frame,
    plan_chunks,
    raw_frame,
    temporal_chunk,
)
from .worker_state import define_items


def backend(ray: str | None = None, workers: int | None = None):
    """InProcess() when ray is None, else RayBackend(ray, workers); use it as a context
    manager so Ray's actors (and a local cluster it started) end with the run."""
    if ray is None:
        if workers is not None:
            raise FieldError("workers", f"{workers}: a worker count needs a Ray cluster (ray)")
        return InProcess()
    return RayBackend(ray, workers)


def _shown(images, count: int, desc: str | None) -> Iterator[np.ndarray]:
    return images if desc is None else iter(progress(images, count, desc, unit="frame"))


def film_frames(
    state: FrameState,
    count: int,
    fps: float,
    film: sequence.FilmSettings | None = None,
    *,
    runner=None,
    desc: str | None = None,
) -> Iterator[np.ndarray]:
    """Frames 0..count-1 of the film of the fixed-clock flight from `state` (film: its
    settings, sequence.film_settings() when None), in order, on `runner` (None: this
    process), bit-identical whichever runs them; checked before any frame. desc: a
    progress over the frames (on Ray, over the tasks as they finish)."""
    film = film or sequence.film_settings()
    film.check_size(state)
    state.validate_sequence(count + 1, fps)  # the last instant is within frame count
    if runner is None or isinstance(runner, InProcess):
        return _shown(sequence.render_film(state, count, fps, film), count, desc)
    tasks = [
        FilmFrame(state, k, fps, film.instants, film.supersample, film.shutter_angle, define_items(film.defines))
        for k in range(count)
    ]
    return runner.map(film_frame, tasks, desc=desc, unit="frame")


def frames(
    state: FrameState,
    count: int,
    fps: float,
    *,
    pipeline: str = sequence.DEFAULT_PIPELINE,
    defines=None,
    warmup: int = 0,
    runner=None,
    desc: str | None = None,
    seam_warmup: int = SEAM_WARMUP,
    chunk_frames: int = CHUNK_FRAMES,
    scale: float = 1.0,
) -> Iterator[np.ndarray]:
    """RGB uint8 frames 0..count-1 of a pipeline's fixed-clock flight from `state` (a temporal
    one after `warmup` frames of flight before frame 0, for its history), in order, on
    `runner` (None: this process); checked before any frame. Raw frames are bit-identical
    whichever runs them; on Ray a temporal flight is split in contiguous chunks
    (plan_chunks), each flying `seam_warmup` frames of its own history first, on one worker
    per chunk (chunk 0 is the in-process run's). desc: a progress over the frames (on Ray,
    over the tasks as they finish). scale: the page's render scale (sequence.render_flight),
    in this process only."""
    sequence.check_pipeline(pipeline)
    warmup = 0 if pipeline == "raw" else warmup
    state.validate_sequence(count, fps, warmup=warmup)
    if runner is None or isinstance(runner, InProcess):
        images = sequence.render_flight(
            state, count, fps, pipeline=pipeline, defines=defines, warmup=warmup, scale=scale
        )
        return _shown(images, count, desc)
    if scale != 1:
        raise FieldError("scale", f"{scale:g}: a render scale below 1 renders in this process, not on Ray workers")
    if pipeline == "raw":
        return runner.map(
            raw_frame, [RawFrame(state, k, fps, define_items(defines)) for k in range(count)], desc=desc, unit="frame"
        )
    # The warm-up is flight like any other: the chunks cover it too, and its frames are dropped.
    tasks = [
        TemporalChunk(state, a, n, fps, w, pipeline, define_items(defines), lead=warmup)
        for a, n, w in plan_chunks(warmup + count, runner.workers, seam_warmup, chunk_frames)
    ]
    # A chunk is up to chunk_frames frames: at most two per worker are held (one rendering, one
    # waiting or buffered), so the driver holds at most 2 x workers x chunk_frames frames.
    chunks = runner.map(temporal_chunk, tasks, desc=desc, unit="chunk", window=2 * runner.workers)
    return itertools.islice((image for chunk in chunks for image in chunk), warmup, None)
