"""The tasks and their kernels: a task is a frozen dataclass of everything its result
depends on, a kernel a module-level function of one task (FilmFrame -> film_frame, RawFrame
-> raw_frame, TemporalChunk -> temporal_chunk), pure in its inputs, so any process that holds
the same shaders computes the same result; and plan_chunks, which splits a temporal flight
into contiguous chunks, each warming SEAM_WARMUP frames of its own history.

Uses sequence (the film, the fixed clock, the pipelines' names) and worker_state (each
process's compiled Renderer and Pipeline)."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from .. import sequence
from ..state import FrameState
from .worker_state import pipeline_for, renderer_for

SEAM_WARMUP = sequence.WARMUP_FRAMES  # frames a temporal chunk flies before its first: a single frame's warm-up
CHUNK_FRAMES = 48  # at most this many frames per temporal chunk (16 warm-up frames: 1/3 extra work)


@dataclass(frozen=True)
class FilmFrame:
    """Frame k of the film of the fixed-clock flight from `state` (sequence.film_frame)."""

    state: FrameState
    k: int
    fps: float
    instants: int = sequence.FILM_INSTANTS
    supersample: int = sequence.FILM_SUPERSAMPLE
    shutter_angle: float = sequence.FILM_SHUTTER_ANGLE
    defines: tuple = ()

    @property
    def label(self) -> str:
        return f"film frame {self.k}"


def film_frame(task: FilmFrame) -> np.ndarray:
    return sequence.film_frame(
        renderer_for(task.defines),
        task.state,
        task.k,
        task.fps,
        instants=task.instants,
        supersample=task.supersample,
        shutter_angle=task.shutter_angle,
    )


@dataclass(frozen=True)
class RawFrame:
    """Frame k of the raw pipeline's flight from `state` (one sample per pixel at its instant)."""

    state: FrameState
    k: int
    fps: float
    defines: tuple = ()

    @property
    def label(self) -> str:
        return f"frame {self.k}"


def raw_frame(task: RawFrame) -> np.ndarray:
    return renderer_for(task.defines).render(task.state.advanced(task.k, task.fps))


@dataclass(frozen=True)
class TemporalChunk:
    """Frames start .. start+count-1 of a temporal pipeline's flight from `state`, after
    `warmup` frames of the same clock and jitter sequence (the history of the in-process run
    is the one of all frames before start; warmup == start reproduces it exactly). Frame j of
    the flight is at the clock's frame j - lead: a flight with `lead` frames of warm-up
    before its frame 0 counts them as its first frames."""

    state: FrameState
    start: int
    count: int
    fps: float
    warmup: int
    pipeline: str = sequence.DEFAULT_PIPELINE
    defines: tuple = ()
    shutter_angle: float | None = None
    lead: int = 0

    @property
    def label(self) -> str:
        return f"frames {self.start - self.lead}..{self.start - self.lead + self.count - 1}"


def temporal_chunk(task: TemporalChunk) -> np.ndarray:
    """(count, H, W, 3) uint8."""
    runner = pipeline_for(task.pipeline, task.defines, task.shutter_angle)
    first = task.start - task.warmup
    runner.reset(frame_index=first)
    out = []
    for j in range(first, task.start + task.count):
        image = runner.render(sequence.on_clock(task.state, j - task.lead, task.fps))
        if j >= task.start:
            out.append(image)
    return np.stack(out)


def plan_chunks(
    count: int, workers: int, warmup: int = SEAM_WARMUP, chunk_frames: int = CHUNK_FRAMES
) -> list[tuple[int, int, int]]:
    """(start, count, warmup) of contiguous chunks covering frames 0..count-1: at least one
    per worker (when there are frames enough), none longer than chunk_frames, as even as
    possible; a chunk warms min(warmup, start) frames (chunk 0 none: it is the serial run's)."""
    if count < 1 or workers < 1 or chunk_frames < 1:
        raise ValueError(
            f"plan_chunks needs count, workers and chunk_frames >= 1, got {count}, {workers}, {chunk_frames}"
        )
    chunks = min(count, max(workers, math.ceil(count / chunk_frames)))
    edges = [round(i * count / chunks) for i in range(chunks + 1)]
    return [(a, b - a, min(warmup, a)) for a, b in itertools.pairwise(edges)]
