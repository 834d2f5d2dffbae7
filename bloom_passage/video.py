"""`bloom-passage video`: a flight on the fixed clock, encoded to a file people can play.

Frames come only from sequence.py (frame k is the state at k/fps, as `render --frames`), so
a video and a PNG sequence of the same options hold the same frames up to the codec, and a
new pipeline there is a new --pipeline choice here. `--film` encodes the offline reference
(shutter-integrated, supersampled) instead.

Formats, chosen by the extension of --out:
  .mp4   H.264 (libx264), yuv420p, BT.709, moov atom first: plays in browsers and phones
  .webm  VP9 (libvpx-vp9), yuv420p, BT.709, constant quality
  .gif   a palette per frame from the frame itself (so frames stream: a global palette
         would need the whole film first), ordered dither (stable from frame to frame)

Frames are streamed to ffmpeg (imageio-ffmpeg's writer, one frame sent at a time) into a
temporary file beside the output, renamed when the encoder has finished: an error or Ctrl-C
leaves nothing under the final name. Every option is checked before the first frame is rendered.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from . import parallel, sequence
from .cliutil import (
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
from .progress import progress
from .state import TIME_LIMIT, FrameState

DEFAULT_SECONDS = 2.0
DEFAULT_FPS = 60.0
DEFAULT_GIF_FPS = 25.0  # GIF delays are whole hundredths: 60 fps cannot be written
FPS_RANGE = (1.0, 1000.0)  # what the containers are asked to hold (a rational of the fps)
MIN_GIF_DELAY = 2  # hundredths; browsers play shorter delays as 0.1 s

# BT.709 matrix, limited range, and the tags that say so (setparams: the stream is tagged
# from the frames), so that players do not guess.
BT709 = [
    "-vf",
    "scale=out_color_matrix=bt709:out_range=tv,setparams=colorspace=bt709:color_primaries=bt709:color_trc=bt709",
]
# A palette per frame from the frame's own colours; Bayer dither stays put from frame to
# frame where error diffusion would crawl, and it compresses better.
GIF_FILTER = (
    "split[frame][copy];[copy]palettegen=stats_mode=single:reserve_transparent=0[palette];"
    "[frame][palette]paletteuse=new=1:dither=bayer:bayer_scale=3"
)


@dataclass(frozen=True)
class Format:
    label: str  # what the summary line calls it
    codec: str
    pixelformat: str
    even_sides: bool  # yuv420p: chroma is one sample per 2x2 pixels
    crf_range: tuple[int, int] | None  # the encoder's constant-quality scale
    default_crf: int | None
    muxer: str

    def output_params(self, crf: int | None, loop: bool) -> list[str]:
        if self.codec == "libx264":
            return [*BT709, "-crf", str(crf), "-preset", "medium", "-movflags", "+faststart"]
        if self.codec == "libvpx-vp9":
            return [*BT709, "-crf", str(crf), "-b:v", "0", "-row-mt", "1"]
        return ["-vf", GIF_FILTER, "-loop", "0" if loop else "-1"]


FORMATS = {
    # crf 18: the usual "visually lossless" H.264 point. VP9 at crf 30 gives a file of about
    # the same size with a higher SSIM against the PNGs (96x54: 10 KB, 0.951 vs 9 KB, 0.929).
    ".mp4": Format("H.264 yuv420p", "libx264", "yuv420p", True, (0, 51), 18, "mp4"),
    ".webm": Format("VP9 yuv420p", "libvpx-vp9", "yuv420p", True, (0, 63), 30, "webm"),
    ".gif": Format("GIF", "gif", "pal8", False, None, None, "gif"),
}


@dataclass(frozen=True)
class Plan:
    """Everything the encode needs, checked."""

    out: Path
    fmt: Format
    state: FrameState
    count: int
    fps: float
    pipeline: str | None  # None: the film
    film: sequence.FilmSettings | None  # the film's settings, or None: a pipeline
    defines: dict  # a pipeline's stages and --define (the film has its own)
    crf: int | None
    loop: bool
    pad: tuple[int, int]  # columns, rows added at the right and bottom
    scale: float = 1.0  # the page's render scale (sequence.frames)

    @property
    def size(self) -> tuple[int, int]:
        return self.state.width + self.pad[0], self.state.height + self.pad[1]


def _gif_fps_ok(fps: float) -> bool:
    delay = 100.0 / fps
    return abs(delay - round(delay)) < 1e-6 and round(delay) >= MIN_GIF_DELAY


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

    refuse_with_film(args)
    state = state_from_args(args)
    gif = fmt.codec == "gif"
    if args.fps is None:
        fps = DEFAULT_GIF_FPS if gif else DEFAULT_FPS
    else:
        fps = args.fps
    if not FPS_RANGE[0] <= fps <= FPS_RANGE[1]:
        raise ValueError(f"--fps for a video must be in {FPS_RANGE[0]:g}..{FPS_RANGE[1]:g}, got {fps:g}")
    if gif and not _gif_fps_ok(fps):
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
    if args.no_loop and not gif:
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
    return Plan(
        out=out,
        fmt=fmt,
        state=state,
        count=count,
        fps=fps,
        pipeline=pipeline,
        film=film,
        defines=choice.defines,
        crf=crf,
        loop=not args.no_loop,
        pad=pad,
        scale=1.0 if film else choice.scale,
    )


def source_frames(plan: Plan):
    """The plan's frames, from sequence.py and nowhere else."""
    if plan.film is not None:
        return sequence.film_frames(plan.state, plan.count, plan.fps, plan.film)
    return sequence.frames(
        plan.state, plan.count, plan.fps, pipeline=plan.pipeline, defines=plan.defines, scale=plan.scale
    )


def task_frames(plan: Plan, runner, desc: str = "video"):
    """The plan's frames as tasks on a parallel backend (parallel.py: source_frames' frames
    for the film and raw; a temporal flight in chunks), in order, with a progress over
    finished tasks."""
    if plan.film is not None:
        return parallel.film_frames(runner, plan.state, plan.count, plan.fps, plan.film, desc=desc)
    return parallel.frames(
        runner, plan.state, plan.count, plan.fps, pipeline=plan.pipeline, defines=plan.defines, desc=desc
    )


def _padded(image: np.ndarray, pad: tuple[int, int]) -> np.ndarray:
    if pad == (0, 0):
        return image
    return np.pad(image, ((0, pad[1]), (0, pad[0]), (0, 0)), mode="edge")


class EncoderError(OSError):
    """ffmpeg refused or failed; one line."""


class _Abandon(BaseException):
    """Thrown into the encoder to make imageio-ffmpeg kill ffmpeg instead of waiting for it."""


def _encoder_failure(plan: Plan, exc: Exception) -> EncoderError:
    text = str(exc).strip()
    return EncoderError(
        f"ffmpeg could not write {plan.out.name}: {text.splitlines()[0] if text else type(exc).__name__}"
    )


def _open_encoder(path: Path, plan: Plan):
    """imageio-ffmpeg's frame writer (the generator imageio's own ffmpeg writer wraps; used
    directly because imageio picks its plugin by file extension and its ffmpeg plugin does not
    take .gif). The muxer is named, so the temporary file's name does not matter."""
    import imageio_ffmpeg

    encoder = imageio_ffmpeg.write_frames(
        str(path),
        plan.size,
        pix_fmt_in="rgb24",
        pix_fmt_out=plan.fmt.pixelformat,
        fps=Fraction(plan.fps).limit_denominator(1001),
        quality=None,
        codec=plan.fmt.codec,
        macro_block_size=1,  # never let the writer rescale; sizes are ours
        ffmpeg_log_level="error",
        output_params=[*plan.fmt.output_params(plan.crf, plan.loop), "-f", plan.fmt.muxer],
    )
    encoder.send(None)  # starts ffmpeg
    return encoder


def _temporary_beside(out: Path) -> Path:
    """An empty file in out's folder, with the permissions a new file there would get."""
    out.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=f".partial{out.suffix}", dir=out.parent)
    os.close(handle)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(name, 0o666 & ~umask)  # mkstemp makes it 0600
    return Path(name)


def encode(plan: Plan, images, *, desc: str | None = "video") -> int:
    """Stream `images` to ffmpeg into a temporary file beside plan.out, renamed to plan.out
    once ffmpeg has finished; returns the number of frames. The file is made only once the
    first frame exists (so a GL or shader failure touches nothing), and on any error or
    interrupt ffmpeg is killed and the temporary file removed. desc=None: no progress here
    (the images show their own)."""
    temporary = encoder = None
    written = 0
    try:
        for image in images if desc is None else progress(images, plan.count, desc, unit="frame", percent=True):
            image = np.ascontiguousarray(_padded(image, plan.pad))
            if encoder is None:
                temporary = _temporary_beside(plan.out)
                try:
                    encoder = _open_encoder(temporary, plan)
                except (OSError, RuntimeError) as exc:
                    raise _encoder_failure(plan, exc) from None
            try:
                encoder.send(image)
            except (OSError, RuntimeError) as exc:
                raise _encoder_failure(plan, exc) from None
            written += 1
        if written != plan.count:
            raise EncoderError(f"the frame source gave {written} frames, {plan.count} were planned")
        finishing, encoder = encoder, None
        finishing.close()  # ffmpeg flushes and writes the index, we wait
        if temporary.stat().st_size == 0:
            raise EncoderError(f"ffmpeg wrote nothing for {plan.out.name}")
        os.replace(temporary, plan.out)
    finally:
        if encoder is not None:
            try:
                encoder.throw(_Abandon)
            except _Abandon:
                pass
        if temporary is not None:
            temporary.unlink(missing_ok=True)
    return written


def _describe_source(plan: Plan) -> str:
    if plan.film is None:
        return f"pipeline {plan.pipeline}"
    f = plan.film
    return f"film: {f.instants} instants, {f.supersample}x supersampled, {f.shutter_angle:g} deg shutter"


def run(args) -> int:
    plan = plan_from_args(args)

    if plan.pad != (0, 0):
        width, height = plan.size
        sys.stderr.write(
            f"note: {plan.state.width}x{plan.state.height} padded to {width}x{height} "
            f"(yuv420p needs even sides; the last column/row is repeated)\n"
        )
    with backend_from_args(args) as runner:
        if args.ray is None:
            count = encode(plan, source_frames(plan))
        else:
            count = encode(plan, task_frames(plan, runner), desc=None)
    width, height = plan.size
    size_kb = plan.out.stat().st_size / 1024
    quality = f", crf {plan.crf}" if plan.crf is not None else ("" if plan.loop else ", plays once")
    print(
        f"wrote {plan.out} ({plan.fmt.label}{quality}, {count} frames, {width}x{height}, {plan.fps:g} fps = "
        f"{count / plan.fps:.2f} s, speed {plan.state.speed:g} m/s, {_describe_source(plan)}, {size_kb:.0f} KB)"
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
    enc.add_argument("--no-loop", action="store_true", help=".gif: play once (default: loop forever)")
    add_cluster_arguments(p, "video's frames (a temporal flight in chunks, docs/cluster.md)")
    add_verbose_argument(p)
    p.set_defaults(func=run)
