"""`bloom-passage video`: a flight on the fixed clock, encoded to a file people can play.

Frames come only from the parallel seam (parallel.frames, parallel.film_frames: frame k is
the state at k/fps, as `render --frames`, in this process or on Ray), so a video and a PNG
sequence of the same options hold the same frames up to the codec, and a new pipeline there
is a new --pipeline choice here. `--film` encodes the offline reference (shutter-integrated,
supersampled) instead. The encoder, and the formats the extension of --out picks, are
bloom_passage/encoder.py. Every option is checked before the first frame is rendered.
"""

from __future__ import annotations

import argparse
import os
import stat
import sys
from dataclasses import dataclass
from pathlib import Path

from .. import parallel, sequence
from ..cliutil import (
    add_cluster_arguments,
    add_film_arguments,
    add_pipeline_arguments,
    add_state_arguments,
    add_verbose_argument,
    backend_from_args,
    film_from_args,
    nonnegative_int,
    output_file,
    pipeline_from_args,
    positive_float,
    positive_int,
    refuse_with_film,
    state_from_args,
)
from ..encoder import FORMATS, FPS_RANGE, MIN_GIF_DELAY, Encoding, encode, gif_fps_ok
from ..images import destination
from ..state import TIME_LIMIT, FrameState

DEFAULT_SECONDS = 2.0
DEFAULT_FPS = 60.0
DEFAULT_GIF_FPS = 25.0  # GIF delays are whole hundredths: 60 fps cannot be written


@dataclass(frozen=True)
class Plan:
    """Everything the run needs, checked: what to render and how to encode it."""

    encoding: Encoding
    state: FrameState
    pipeline: str | None  # None: the film
    film: sequence.FilmSettings | None  # the film's settings, or None: a pipeline
    defines: dict  # a pipeline's stages and --define (the film has its own)
    scale: float = 1.0  # the page's render scale (sequence.render_flight)

    @property
    def out(self) -> Path:
        return self.encoding.out

    @property
    def count(self) -> int:
        return self.encoding.count

    @property
    def fps(self) -> float:
        return self.encoding.fps


def plan_from_args(args) -> Plan:
    """The checked plan, or ValueError with one line naming the option and what it accepts."""
    out = Path(args.out)
    fmt = FORMATS.get(out.suffix.lower())
    if fmt is None:
        shown = repr(out.suffix) if out.suffix else "none"
        raise ValueError(f"--out {out}: unknown extension ({shown}); use .mp4 (H.264), .webm (VP9) or .gif")
    try:
        output_file(args.out)  # the same checks as every command's outputs
    except argparse.ArgumentTypeError as exc:
        raise ValueError(f"--out {out}: {exc}") from None
    if fmt.muxer == "mp4" and out.exists() and stat.S_ISFIFO(os.stat(destination(out)[0]).st_mode):
        raise ValueError(f"--out {out} is a FIFO: an .mp4 cannot stream (its muxer seeks back); use .webm or .gif")

    refuse_with_film(args)
    state = state_from_args(args)
    gif = fmt.codec == "gif"
    if args.fps is None:
        fps = DEFAULT_GIF_FPS if gif else DEFAULT_FPS
    else:
        fps = args.fps
    if not FPS_RANGE[0] <= fps <= FPS_RANGE[1]:
        raise ValueError(f"--fps for a video must be in {FPS_RANGE[0]:g}..{FPS_RANGE[1]:g}, got {fps:g}")
    if gif and not gif_fps_ok(fps):
        raise ValueError(
            f"--fps {fps:g} cannot be a .gif: GIF frame delays are whole hundredths of a "
            f"second of at least {MIN_GIF_DELAY}, so --fps must be 100/n for a whole "
            f"n >= {MIN_GIF_DELAY} (50, 25, 20, 12.5, 10, ...)"
        )

    if args.frames is not None:
        count = args.frames
    else:
        seconds = DEFAULT_SECONDS if args.seconds is None else args.seconds
        if seconds > TIME_LIMIT:
            raise ValueError(f"--seconds must be in (0, {TIME_LIMIT:g}] (the wind clock's range), got {seconds:g}")
        count = round(seconds * fps)
        if count < 1:
            raise ValueError(f"--seconds {seconds:g} at {fps:g} fps is less than one frame (at least {1 / fps:.4g} s)")

    choice = pipeline_from_args(args)
    if args.film:
        film, pipeline = film_from_args(args, state), None
    else:
        film, pipeline = None, choice.pipeline
        if choice.scale != 1 and getattr(args, "ray", None) is not None:
            raise ValueError("--ray: a --state with scale= below 1 renders here (leave out --ray)")
    state.validate_sequence(count + (1 if film else 0), fps)

    if fmt.crf_range is None:
        if args.crf is not None:
            raise ValueError("--crf is for .mp4 and .webm; a .gif has no quality scale")
        crf = None
    else:
        crf = fmt.default_crf if args.crf is None else args.crf
        low, high = fmt.crf_range
        if not low <= crf <= high:
            raise ValueError(f"--crf for {out.suffix.lower()} must be in {low}..{high} (lower is better), got {crf}")
    if not args.loop and not gif:
        raise ValueError("--no-loop is for .gif; .mp4 and .webm players choose whether to loop")

    pad = (0, 0)
    odd = fmt.even_sides and (state.width % 2 or state.height % 2)
    if odd and not args.pad:
        raise ValueError(
            f"--width/--height {state.width}x{state.height}: {out.suffix.lower()} is yuv420p, "
            "which needs even sides (one chroma sample per 2x2 pixels); give an even size, "
            "or --pad to repeat the last column/row"
        )
    if odd:
        pad = (state.width % 2, state.height % 2)
    encoding = Encoding(out, fmt, count, fps, state.width, state.height, crf=crf, loop=args.loop, pad=pad)
    return Plan(
        encoding=encoding,
        state=state,
        pipeline=pipeline,
        film=film,
        defines=choice.defines,
        scale=1.0 if film else choice.scale,
    )


def plan_frames(plan: Plan, runner):
    """The plan's frames, in order, from the parallel seam (in this process or on Ray)."""
    if plan.film is not None:
        return parallel.film_frames(plan.state, plan.count, plan.fps, plan.film, runner=runner)
    return parallel.frames(
        plan.state,
        plan.count,
        plan.fps,
        pipeline=plan.pipeline,
        defines=plan.defines,
        runner=runner,
        scale=plan.scale,
    )


def _describe_source(plan: Plan) -> str:
    if plan.film is None:
        return f"pipeline {plan.pipeline}"
    f = plan.film
    return f"film: {f.instants} instants, {f.supersample}x supersampled, {f.shutter_angle:g} deg shutter"


def run(args) -> int:
    plan = plan_from_args(args)
    job = plan.encoding
    if job.pad != (0, 0):
        width, height = job.size
        sys.stderr.write(
            f"note: {plan.state.width}x{plan.state.height} padded to {width}x{height} "
            f"(yuv420p needs even sides; the last column/row is repeated)\n"
        )
    with backend_from_args(args) as runner:
        count = encode(job, plan_frames(plan, runner))
    width, height = job.size
    size_kb = job.out.stat().st_size / 1024  # a FIFO or a device: 0
    quality = f", crf {job.crf}" if job.crf is not None else ("" if job.loop else ", plays once")
    print(
        f"wrote {job.out} ({job.fmt.label}{quality}, {count} frames, {width}x{height}, {job.fps:g} fps = "
        f"{count / job.fps:.2f} s, speed {plan.state.speed:g} m/s, {_describe_source(plan)}, {size_kb:.0f} KB)"
    )
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "video",
        help="render a flight on the fixed clock to .mp4 (H.264), .webm (VP9) or .gif",
        description="Render a flight on the fixed clock (frame k at k/fps, as render --frames) and "
        "encode it. The format follows the extension of --out.",
    )
    p.add_argument("--out", required=True, help="output file: .mp4 (H.264), .webm (VP9) or .gif")
    length = p.add_mutually_exclusive_group()
    length.add_argument(
        "--seconds",
        type=positive_float,
        help=f"length in seconds (default {DEFAULT_SECONDS:g}): round(seconds x fps) frames",
    )
    length.add_argument("--frames", type=positive_int, help="length in frames")
    p.add_argument(
        "--fps",
        type=positive_float,
        help=f"frames per second of the clock and the file, {FPS_RANGE[0]:g}..{FPS_RANGE[1]:g} "
        f"(default {DEFAULT_FPS:g}; .gif: {DEFAULT_GIF_FPS:g}, and it must be 100/n)",
    )
    add_state_arguments(p)
    add_pipeline_arguments(p, warmup=False)
    add_film_arguments(p)
    enc = p.add_argument_group("encoding")
    enc.add_argument(
        "--crf",
        type=nonnegative_int,
        help="constant quality, lower is better: .mp4 0..51 (default 18), .webm 0..63 (default 30)",
    )
    enc.add_argument(
        "--pad",
        action="store_true",
        help=".mp4/.webm: pad an odd width or height by repeating the last column/row "
        "(yuv420p needs even sides); without it an odd size is refused",
    )
    enc.add_argument(
        "--loop",
        action=argparse.BooleanOptionalAction,
        default=True,
        help=".gif: loop forever (default); --no-loop plays it once",
    )
    add_cluster_arguments(p, "video's frames (a temporal flight in chunks, docs/cluster.md)")
    add_verbose_argument(p)
    p.set_defaults(func=run)
