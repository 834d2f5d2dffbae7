"""`bloom-passage temporal`: each pipeline against a film of the same flight.

The film (sequence.render_film) integrates every frame's interval over its shutter and
supersamples it: what a camera would record. A white edge that crosses a pixel between two
frames pops on film too, so popPct alone cannot tell an artefact from real motion; the
excess pops (triples where |d2(sequence) - d2(film)| > 12) can. For the film, raw (one
sample per pixel at the frame instant, no prefilter), each stage alone, the default
pipeline, the default with motion vectors of the camera alone (BP_TAA_FLOWER_MOTION=0), with
the raw march's pixel-wide step cone (BP_TAA_STEP_CONE=1) and jittered in flight, and raw
at the article's slower {slow} m/s (against its own film), this prints
popPct, excess pops, luminance PSNR and SSIM to the film (mean and worst frame), FLIP to the
film (NVIDIA's perceptual error: mean and 95th percentile over every pixel of every frame),
field evaluations per pixel and ms per frame. Temporal sequences are measured after a warm-up
on the same fixed clock, as a page that has been flying shows them.

--still holds the camera and clock (the page paused): the history then converges frame by
frame toward the converged march (the sweep's 5 mm uniform reference) integrated over the
same sub-pixel positions, past the error of the flight's adaptive march over those positions
(held, the march takes steps BP_TAA_HELD_STEP as long).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..cache import usable as cache_usable
from ..cliutil import (
    add_cluster_arguments,
    add_define_argument,
    add_film_arguments,
    add_json_argument,
    add_state_arguments,
    add_verbose_argument,
    backend_from_args,
    defines_from_args,
    film_from_args,
    nonnegative_int,
    png_path,
    positive_float,
    positive_int,
    state_from_args,
    state_inputs,
    warmup_from_args,
    write_result,
)
from ..diagnostics.common import ARTICLE_SPEED, upscale
from ..diagnostics.metrics import FLIP_PERCENTILE, check_frames
from ..diagnostics.temporal import (
    ARTICLE_POP_PCT,
    ARTICLE_STILL_POP_PCT,
    DEFAULT_WARMUP,
    SLOW_SPEED,
    TemporalResult,
    chart,
    run_methods,
    run_still,
    strip,
)
from ..images import save_png
from ..pipeline import STILL_FRAMES


def _fmt(value, spec: str, empty: str = "-") -> str:
    return empty if value is None or (isinstance(value, float) and math.isnan(value)) else format(value, spec)


def print_table(result: TemporalResult) -> None:
    print(
        f"temporal: {result.frames} frames {result.width}x{result.height}, dt 1/{result.fps:g} s, z {result.z:g}, "
        f"seed {result.seed}; film {result.film.instants} instants x {result.film.supersample}^2 samples, "
        f"shutter {result.film.shutter_angle:g} deg; temporal sequences after {result.warmup} frames of warm-up"
    )
    print(
        "method                   speed  popPct  excess   PSNR mean/worst   SSIM mean/worst  "
        f"FLIP mean/p{FLIP_PERCENTILE:g}  evals/px  ms/frame"
    )
    for r in result.rows:
        print(
            f"{r.label:<24} {r.speed:5.2f} {r.pop_pct:6.2f}% {_fmt(r.excess_pct, '6.2f'):>6}%  "
            f"{_fmt(r.psnr_mean, '6.2f'):>6} / {_fmt(r.psnr_worst, '6.2f'):>6}  "
            f"{_fmt(r.ssim_mean, '.4f'):>6} / {_fmt(r.ssim_worst, '.4f'):>6}  "
            f"{_fmt(r.flip_mean, '.4f'):>6} / {_fmt(r.flip_p95, '.4f'):>6}  {_fmt(r.evaluations, '7.1f'):>7}  "
            f"{_fmt(r.ms, '8.0f'):>8}"
        )
    if result.convergence is not None:
        c = result.convergence
        print(
            f"film convergence: frame {c.frame} against {c.instants} instants x {c.supersample}^2 samples: "
            f"{c.psnr:.2f} dB"
        )
    print(
        f"article: popPct {ARTICLE_POP_PCT}% at 765x595 (speed {ARTICLE_SPEED:g}, dt 1/60), "
        f"{ARTICLE_STILL_POP_PCT}% still"
    )


def run(args) -> int:
    state = state_from_args(args)
    defines = defines_from_args(args)
    if args.still and args.ray is not None:
        raise ValueError("--ray renders temporal's film; --still has no film (its reference renders here)")
    if args.still:
        backend_from_args(args)  # refuses --workers without --ray (--still renders here)
        still = run_still(state, args.still_frames, defines, cache=args.cache and cache_usable())
        print(
            f"temporal --still: {state.width}x{state.height}, z {state.z:g}, seed {state.seed}: accumulated "
            f"PSNR to the converged reference after 1, 8, 16, {len(still.psnr)} frames: "
            + ", ".join(f"{still.psnr[i - 1]:.2f}" for i in (1, 8, 16, len(still.psnr)) if i <= len(still.psnr))
            + f" dB (one raw frame: {still.single_frame_psnr:.2f} dB; the flight's adaptive march over the same "
            f"jitter, no history: {still.march_ceiling_psnr:.2f} dB); held camera, wind blowing: popPct "
            f"{still.pop_pct:.3f}% (article {ARTICLE_STILL_POP_PCT}%)"
        )
        inputs = {**state_inputs(state), "still": True, "still_frames": args.still_frames, "defines": defines}
        write_result(args, {**inputs, "cache": args.cache}, still)
        return 0
    film = film_from_args(args, state)
    check_frames(args.frames)
    state.validate_sequence(args.frames + 1, args.fps, warmup=warmup_from_args(args))
    with backend_from_args(args) as runner:
        result = run_methods(
            state,
            args.frames,
            args.fps,
            warmup=warmup_from_args(args),
            instants=film.instants,
            supersample=film.supersample,
            shutter_angle=film.shutter_angle,
            defines=defines,
            cache=args.cache and cache_usable(),
            convergence=args.film_check,
            runner=runner,
        )
    print_table(result)
    inputs = {
        **state_inputs(state),
        "frames": args.frames,
        "fps": args.fps,
        "warmup": warmup_from_args(args),
        "instants": film.instants,
        "supersample": film.supersample,
        "shutter_angle": film.shutter_angle,
        "defines": defines,
        "cache": args.cache,
        "film_check": args.film_check,
    }
    write_result(args, inputs, result)
    if args.chart:
        path = chart(
            Path(args.chart),
            result,
            f"Each pipeline against the film: {result.frames} frames "
            f"{result.width}x{result.height}, speed {state.speed:g}, dt 1/{args.fps:g}, z {state.z:g}",
        )
        print(f"wrote {path}")
    if args.strip:
        path = save_png(upscale(strip(result), 960), args.strip)
        print(f"wrote {path} (top: film, raw, default at frame {result.frames // 2}; bottom: their excess pops)")
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "temporal",
        help="each pipeline against a film of the same flight: excess pops, PSNR, cost",
        description=__doc__.format(slow=SLOW_SPEED),
    )
    add_state_arguments(
        p, width=320, height=180, speed=ARTICLE_SPEED, speed_note=", the speed of the article's measurements"
    )
    p.add_argument("--frames", type=positive_int, default=24, help="measured frames (default 24)")
    p.add_argument("--fps", type=positive_float, default=60.0, help="clock: dt = 1/fps (default 60)")
    p.add_argument(
        "--warmup",
        type=nonnegative_int,
        help=f"frames of flight before the measured ones, for the history (default {DEFAULT_WARMUP})",
    )
    add_film_arguments(
        p,
        switch=False,
        title="the film every method is measured against (and, for --shutter-angle, the pipelines' motion blur)",
    )
    p.add_argument(
        "--still",
        action="store_true",
        help="hold the camera and clock: accumulation against the converged reference, frame by frame",
    )
    p.add_argument(
        "--still-frames",
        type=positive_int,
        default=STILL_FRAMES,
        help=f"with --still: frames accumulated (default {STILL_FRAMES})",
    )
    p.add_argument(
        "--cache",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="read the film from the cache, and store it there (default); --no-cache renders it again",
    )
    p.add_argument(
        "--film-check",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="the film's convergence figure: its middle frame at twice the instants and twice the "
        "samples per axis (default); --no-film-check skips it",
    )
    outputs = p.add_argument_group("outputs (each checked before any work starts)")
    add_json_argument(outputs)
    outputs.add_argument(
        "--chart", type=png_path, help="write a PNG: PSNR to the film against excess pops, a point per method"
    )
    outputs.add_argument(
        "--strip", type=png_path, help="write a PNG strip: film, raw and default, with their excess pops"
    )
    add_define_argument(p)
    add_cluster_arguments(p, "film (a task per frame; the pipelines' sequences render here, timed)")
    add_verbose_argument(p)
    p.set_defaults(func=run)
