"""`bloom-passage flicker`: its options, their checks before any render, and its summary
line or table; the measurement is diagnostics/flicker.py (whose header is the help)."""

from __future__ import annotations

from dataclasses import replace

from ..cliutil import (
    add_json_argument,
    add_pipeline_arguments,
    add_state_arguments,
    add_verbose_argument,
    pipeline_from_args,
    png_path,
    positive_float,
    positive_int,
    state_from_args,
    state_inputs,
    warmup_from_args,
    write_result,
)
from ..diagnostics import flicker
from ..diagnostics.common import ARTICLE_SPEED, overlay, upscale
from ..diagnostics.flicker import (
    ARTICLE_DT,
    ARTICLE_SPEED_POP,
    SWEEP_FPS,
    SWEEP_SPEEDS,
    dt_frames,
    measure,
    sweep_dt,
    sweep_speed,
)
from ..diagnostics.metrics import POP_THRESHOLD, check_frames
from ..images import save_png


def _fmt_ratio(value: float) -> str:
    return "   -" if value != value else f"{value:4.2f}"


def run(args) -> int:
    state = state_from_args(args)
    choice = pipeline_from_args(args)
    defines, pipeline = choice.defines, choice.pipeline
    warmup = warmup_from_args(args) if pipeline != "raw" else 0
    check_frames(args.frames)
    if args.table and args.heatmap:
        raise ValueError("--heatmap belongs to a single sequence, not to --table")
    # Every sequence the command will render stays in range to its last frame, checked first.
    if args.table == "dt":
        for fps in SWEEP_FPS:
            state.validate_sequence(dt_frames(args.frames, fps), fps)
    elif args.table == "speed":
        for speed in SWEEP_SPEEDS:
            replace(state, speed=speed).validate_sequence(args.frames, args.fps)
    else:
        state.validate_sequence(args.frames, args.fps)

    if args.table == "dt":
        results = sweep_dt(state, args.frames, defines, args.threshold, pipeline, warmup)
        print(
            f"flicker dt sweep: {state.width}x{state.height}, speed {state.speed:g} m/s, "
            f"z {state.z:g}, seed {state.seed}, {(args.frames - 1) / 60.0:.3f} s of flight each"
        )
        print("dt      frames |   d1     d2   d2/d1  popPct | article: d1    d2   d2/d1  popPct")
        for row in results:
            fps, frames, r = row.fps, row.frames, row.result
            a = ARTICLE_DT[fps]
            print(
                f"1/{fps:<5g} {frames:6d} | {r.d1:5.3f}  {r.d2:5.3f}  {_fmt_ratio(r.ratio)}  {r.pop_pct:5.2f}% |"
                f"        {a[0]:5.3f} {a[1]:5.3f} {a[2]:4.2f}  {a[3]:5.2f}%"
            )
    elif args.table == "speed":
        results = sweep_speed(state, args.frames, args.fps, defines, args.threshold, pipeline, warmup)
        print(
            f"flicker speed sweep: {state.width}x{state.height}, dt 1/{args.fps:g} s, {args.frames} frames, "
            f"z {state.z:g}, seed {state.seed}"
        )
        print("speed |   d1     d2   d2/d1  popPct | article popPct")
        for row in results:
            r = row.result
            print(
                f"{row.speed:5.2f} | {r.d1:5.3f}  {r.d2:5.3f}  {_fmt_ratio(r.ratio)}  {r.pop_pct:5.2f}% |"
                f" {ARTICLE_SPEED_POP[row.speed]:5.2f}%"
            )
    else:
        run = measure(
            state,
            args.frames,
            args.fps,
            defines,
            args.threshold,
            keep_frame=bool(args.heatmap),
            pipeline=pipeline,
            warmup=warmup,
        )
        results, middle = run.result, run.middle
        print(
            f"flicker: popPct {results.pop_pct:.2f}%  d1 {results.d1:.3f}  d2 {results.d2:.3f}  "
            f"d2/d1 {_fmt_ratio(results.ratio).strip()}  ({args.frames} frames {state.width}x{state.height}, "
            f"speed {state.speed:g} m/s, dt 1/{args.fps:g} s, z {state.z:g}, seed {state.seed}, {pipeline})"
        )
        if args.heatmap:
            # Colour = share of the sequence's frame triples in which that pixel popped.
            peak = max(float(results.pop_share.max()), 1e-9)
            path = save_png(upscale(overlay(middle, results.pop_share / peak)), args.heatmap)
            print(f"wrote {path} (pop share per pixel over the middle frame, brightest = {100 * peak:.0f}%)")
    inputs = {
        **state_inputs(state),
        "frames": args.frames,
        "fps": args.fps,
        "dt": 1.0 / args.fps,
        "threshold": args.threshold,
        "table": args.table,
        "pipeline": pipeline,
        "warmup": warmup,
        "defines": defines,
    }
    write_result(args, inputs, results)
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "flicker", help="temporal popping (popPct, d1, d2) of a fixed-clock sequence", description=flicker.__doc__
    )
    add_state_arguments(
        p,
        width=160,
        height=90,
        speed=ARTICLE_SPEED,
        speed_note=", the speed of the article's measurements and the page's",
    )
    p.add_argument(
        "--frames",
        type=positive_int,
        default=24,
        help="frames in the sequence (default 24); with --table dt, frames at 1/60 s, "
        "and the finer clocks cover the same flight time",
    )
    p.add_argument("--fps", type=positive_float, default=60.0, help="clock: dt = 1/fps (default 60)")
    p.add_argument(
        "--threshold",
        type=positive_float,
        default=POP_THRESHOLD,
        help=f"|d2| above which a pixel pops, 0-255 luminance (default {POP_THRESHOLD:g})",
    )
    p.add_argument(
        "--table",
        choices=("dt", "speed"),
        help="print the article's table: dt 1/60, 1/240, 1/960, or speed " + ", ".join(f"{s:g}" for s in SWEEP_SPEEDS),
    )
    outputs = p.add_argument_group("outputs (each checked before any work starts)")
    add_json_argument(outputs)
    outputs.add_argument("--heatmap", type=png_path, help="write a PNG (.png) of where pops happen")
    add_pipeline_arguments(p)
    add_verbose_argument(p)
    p.set_defaults(func=run)
