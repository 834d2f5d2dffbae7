"""A flight's frames on a backend, and the backend a run asks for: backend() (InProcess, or
RayBackend for --ray), film_frames (the film, a task per frame) and frames (raw frames a task
each; a temporal flight in contiguous chunks, plan_chunks). Each checks its input as the
serial sequence.film_frames / sequence.frames does, before any task.

Uses sequence, tasks (the kernels and the chunk plan), in_process and ray_backend."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from .. import sequence
from ..progress import progress
from ..state import FrameState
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
            raise ValueError("--workers needs --ray (auto or a cluster's ADDRESS)")
        return InProcess()
    return RayBackend(ray, workers)


def film_frames(
    runner,
    state: FrameState,
    count: int,
    fps: float,
    film: sequence.FilmSettings | None = None,
    *,
    start: int = 0,
    desc: str | None = None,
) -> Iterator[np.ndarray]:
    """sequence.film_frames on a backend: one task per frame, frames in order (checked as
    sequence.film_frames checks them, before any task)."""
    film = film or sequence.film_settings()
    film.check_size(state)
    state.validate_sequence(start + count + 1, fps)  # the last instant is within frame start+count
    tasks = [
        FilmFrame(state, k, fps, film.instants, film.supersample, film.shutter_angle, define_items(film.defines))
        for k in range(start, start + count)
    ]
    return runner.map(film_frame, tasks, desc=desc, unit="frame")


def frames(
    runner,
    state: FrameState,
    count: int,
    fps: float,
    *,
    pipeline: str = sequence.DEFAULT_PIPELINE,
    defines=None,
    shutter_angle: float | None = None,
    warmup: int = SEAM_WARMUP,
    chunk_frames: int = CHUNK_FRAMES,
    desc: str | None = None,
) -> Iterator[np.ndarray]:
    """sequence.frames(state, count, fps) on a backend: raw frames one task each (identical
    to the serial run's); a temporal flight in contiguous chunks (plan_chunks), each warming
    its own history, on one worker per chunk. InProcess runs sequence.frames itself."""
    if pipeline not in sequence.PIPELINES:
        raise ValueError(f"--pipeline must be one of {', '.join(sequence.PIPELINES)}, got {pipeline!r}")
    state.validate_sequence(count, fps)
    if isinstance(runner, InProcess):
        images = sequence.frames(state, count, fps, pipeline=pipeline, defines=defines)
        return images if desc is None else iter(progress(images, count, desc, unit="frame"))
    if pipeline == "raw":
        return runner.map(
            raw_frame, [RawFrame(state, k, fps, define_items(defines)) for k in range(count)], desc=desc, unit="frame"
        )
    tasks = [
        TemporalChunk(state, a, n, fps, w, pipeline, define_items(defines), shutter_angle)
        for a, n, w in plan_chunks(count, runner.workers, warmup, chunk_frames)
    ]
    # A chunk is up to chunk_frames frames: at most two per worker are held (one rendering, one
    # waiting or buffered), so the driver holds at most 2 x workers x chunk_frames frames.
    chunks = runner.map(temporal_chunk, tasks, desc=desc, unit="chunk", window=2 * runner.workers)
    return (image for chunk in chunks for image in chunk)
