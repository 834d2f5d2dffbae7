"""docs/cluster.md's figures: python tools/cluster_figures.py [--width 160 --height 90]
[--frames 8] [--seam-start 48] [--skip seam transfer film]

- seam: how visible the seam between two temporal chunks is, as the luminance PSNR
  (diagnostics.metrics.luminance_psnr) of a chunk's first frame, after 0, 4, 8, 16 and 32
  frames of its own warm-up, against the same frame of the in-process flight;
- transfer: the median time to send a frame-sized array to a Ray worker and back (two
  transfers of width x height x 3 bytes: the per-frame cost of the seam);
- film: a film of --frames frames in process, and on 1 and 2 Ray workers (a local cluster,
  the optional Ray extra), each worker compiled and warm before the clock starts.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from bloom_passage import parallel, sequence
from bloom_passage.diagnostics.metrics import luminance_psnr
from bloom_passage.state import FrameState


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
    frames of its own) against frame `start` of the in-process flight (given, or rendered
    here): how visible the seam between two chunks is. inf when they are equal."""
    if serial is None:
        serial = list(parallel.frames(state, start + 1, fps, pipeline=pipeline, defines=defines))[start]
    task = parallel.TemporalChunk(state, start, 1, fps, min(warmup, start), pipeline, parallel.define_items(defines))
    return luminance_psnr(parallel.temporal_chunk(task)[0], serial)


def _echo(image: np.ndarray) -> np.ndarray:
    return image


def transfer_seconds(runner, width: int = 1280, height: int = 720, repeats: int = 10) -> float:
    """Median seconds to send a frame-sized uint8 array to a worker and get it back."""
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
    parser = argparse.ArgumentParser(prog="python tools/cluster_figures.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--width", type=int, default=160)
    parser.add_argument("--height", type=int, default=90)
    parser.add_argument("--frames", type=int, default=8, help="film frames timed (default 8)")
    parser.add_argument("--seam-start", type=int, default=48, help="the chunk's first frame (default 48)")
    parser.add_argument("--skip", choices=("seam", "transfer", "film"), nargs="*", default=[])
    args = parser.parse_args(argv)
    state = FrameState(width=args.width, height=args.height)
    fps = 60.0
    if "seam" not in args.skip:
        serial = list(parallel.frames(state, args.seam_start + 1, fps))[args.seam_start]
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
        film_defines = parallel.define_items(sequence.film_settings().defines)
        list(
            runner.map(parallel.film_frame, [parallel.FilmFrame(state, 0, fps, defines=film_defines)] * runner.workers)
        )
        began = time.perf_counter()
        list(parallel.film_frames(state, args.frames, fps, runner=runner))
        seconds = time.perf_counter() - began
        print(
            f"film {args.width}x{args.height}, {args.frames} frames, {name}: {seconds:.1f} s "
            f"({args.frames / seconds:.3f} frames/s)",
            flush=True,
        )

    if "film" not in args.skip:
        timed(parallel.InProcess(), "in-process")
    for workers in (1, 2):
        with parallel.RayBackend("auto", workers) as runner:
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


if __name__ == "__main__":
    raise SystemExit(main())
