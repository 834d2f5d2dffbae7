"""The figures of docs/cluster.md: seam_psnr (how visible the seam between two temporal
chunks is), luminance_psnr, transfer_seconds (a frame to a worker and back), and main, the
command `python -m bloom_passage.parallel` (parallel/__main__.py) that prints them all.

Uses sequence, tasks (the kernels), sequences.film_frames, the two backends and
renderer.luminance."""

from __future__ import annotations

import time

import numpy as np

from .. import sequence
from ..state import FrameState
from .in_process import InProcess
from .ray_backend import RayBackend
from .sequences import film_frames
from .tasks import FilmFrame, TemporalChunk, film_frame, temporal_chunk
from .worker_state import define_items


def seam_psnr(
    state: FrameState,
    start: int,
    fps: float,
    warmup: int,
    *,
    pipeline: str = sequence.DEFAULT_PIPELINE,
    defines=None,
    serial: np.ndarray | None = None,
) -> float:
    """Luminance PSNR (dB) of a temporal chunk's first frame (frame `start`, after `warmup`
    frames of its own) against frame `start` of the serial flight (given, or rendered here):
    how visible the seam between two chunks is. inf when they are equal."""
    if serial is None:
        serial = list(sequence.frames(state, start + 1, fps, pipeline=pipeline, defines=defines))[start]
    chunk = temporal_chunk(TemporalChunk(state, start, 1, fps, min(warmup, start), pipeline, define_items(defines)))[0]
    return luminance_psnr(chunk, serial)


def luminance_psnr(image: np.ndarray, reference: np.ndarray) -> float:
    """Luminance PSNR (dB, 0-255) of an RGB frame against another; inf when equal."""
    from ..renderer import luminance

    error = np.mean((luminance(image) - luminance(reference)) ** 2)
    return float("inf") if error == 0 else float(10.0 * np.log10(255.0**2 / error))


def _echo(image: np.ndarray) -> np.ndarray:
    return image


def transfer_seconds(runner: RayBackend, width: int = 1280, height: int = 720, repeats: int = 10) -> float:
    """Median seconds to send a frame-sized uint8 array to a worker and get it back
    (two transfers of width x height x 3 bytes): the per-frame cost of the seam."""
    frame = np.zeros((height, width, 3), np.uint8)
    actor = runner.actors[0]
    runner.ray.get(actor.run.remote(_echo, frame))  # warm
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        runner.ray.get(actor.run.remote(_echo, frame))
        times.append(time.perf_counter() - began)
    return float(np.median(times))


def main(argv=None) -> int:
    """python -m bloom_passage.parallel: docs/cluster.md's figures (the seam, the transfer of
    a frame, a film on 1 and 2 actors against the serial run)."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m bloom_passage.parallel", description=main.__doc__)
    parser.add_argument("--width", type=int, default=160)
    parser.add_argument("--height", type=int, default=90)
    parser.add_argument("--frames", type=int, default=8, help="film frames timed (default 8)")
    parser.add_argument("--seam-start", type=int, default=48, help="the chunk's first frame (default 48)")
    parser.add_argument("--skip", choices=("seam", "transfer", "film"), nargs="*", default=[])
    args = parser.parse_args(argv)
    state = FrameState(width=args.width, height=args.height)
    fps = 60.0
    if "seam" not in args.skip:
        serial = list(sequence.frames(state, args.seam_start + 1, fps))[args.seam_start]
        for warmup in (0, 4, 8, 16, 32):
            print(
                f"seam: {args.width}x{args.height}, frame {args.seam_start}, warm-up {warmup:2d}: "
                f"luminance PSNR {seam_psnr(state, args.seam_start, fps, warmup, serial=serial):.2f} dB",
                flush=True,
            )
    if "film" in args.skip and "transfer" in args.skip:
        return 0

    def timed(runner, name: str) -> None:
        # every worker compiles (and renders one frame) outside the clock
        list(
            runner.map(
                film_frame,
                [FilmFrame(state, 0, fps, defines=define_items(sequence.film_settings().defines))] * runner.workers,
            )
        )
        began = time.perf_counter()
        list(film_frames(runner, state, args.frames, fps))
        seconds = time.perf_counter() - began
        print(
            f"film {args.width}x{args.height}, {args.frames} frames, {name}: {seconds:.1f} s "
            f"({args.frames / seconds:.3f} frames/s)",
            flush=True,
        )

    if "film" not in args.skip:
        timed(InProcess(), "in-process")
    for workers in (1, 2):
        with RayBackend("auto", workers) as runner:
            if "transfer" not in args.skip and workers == 1:
                for w, h in ((320, 180), (1280, 720), (1920, 1080)):
                    print(
                        f"transfer: {w}x{h} frame to a worker and back, median "
                        f"{1000 * transfer_seconds(runner, w, h):.1f} ms",
                        flush=True,
                    )
            if "film" not in args.skip:
                timed(runner, f"{workers} Ray worker(s)")
    return 0
