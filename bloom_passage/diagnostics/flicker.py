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

from .. import sequence
from ..cliutil import (add_pipeline_arguments, add_state_arguments, add_verbose_argument, json_path,
                       pipeline_from_args, png_path, positive_float, positive_int, state_from_args, warmup_from_args)
from ..images import save_png
from ..progress import progress
from ..renderer import Renderer, luminance
from .common import overlay, upscale, write_json
from .metrics import POP_THRESHOLD, FlickerAccumulator, FlickerResult, check_frames

# The article measured flicker at its original flight speed; the page now flies at 0.50.
ARTICLE_SPEED = 0.82
SWEEP_FPS = (60.0, 240.0, 960.0)
SWEEP_SPEEDS = (0.0, 0.35, 0.55, 0.82)

# The article's figures (765x595), printed beside ours.
ARTICLE_DT = {60.0: (1.87, 2.90, 1.55, 4.73), 240.0: (0.62, 0.67, 1.09, 1.19), 960.0: (0.185, 0.177, 0.96, 0.22)}
ARTICLE_SPEED_POP = {0.0: 0.03, 0.35: 0.94, 0.55: 3.49, 0.82: 4.28}


@dataclass
class FlickerRun:
    result: FlickerResult
    middle: np.ndarray | None     # luminance of the middle frame, when asked for


@dataclass
class DtRow:
    fps: float
    frames: int
    result: FlickerResult


@dataclass
class SpeedRow:
    speed: float
    result: FlickerResult


def measure(state, frames: int, fps: float, defines=None, threshold: float = POP_THRESHOLD,
            renderer=None, desc: str = "flicker", keep_frame: bool = False, pipeline: str = "raw",
            warmup: int = 0) -> FlickerRun:
    """Render the sequence on its fixed clock (a temporal one after `warmup` frames of
    flight) and measure it."""

    images = sequence.frames(state, frames, fps, pipeline=pipeline, defines=defines, renderer=renderer,
                             warmup=warmup)
    acc = FlickerAccumulator(threshold)
    middle = None
    for index, image in enumerate(progress(images, frames, desc, unit="frame")):
        lum = luminance(image)
        acc.add(lum)
        if keep_frame and index == frames // 2:
            middle = lum
    return FlickerRun(acc.result(), middle)


def _payload(result, state, frames, fps, threshold, defines) -> dict:
    return {"pop_pct": result.pop_pct, "d1": result.d1, "d2": result.d2, "ratio": result.ratio,
            "frames": frames, "width": state.width, "height": state.height, "speed": state.speed,
            "dt": 1.0 / fps, "fps": fps, "z": state.z, "time": state.time, "seed": state.seed,
            "threshold": threshold, "defines": dict(defines)}


def _dt_frames(frames_at_60: int, fps: float) -> int:
    """Frames at `fps` covering the flight time of frames_at_60 frames at 1/60 s."""
    return int(round((frames_at_60 - 1) / 60.0 * fps)) + 1


def sweep_dt(state, frames_at_60: int, defines=None, threshold: float = POP_THRESHOLD, pipeline: str = "raw",
             warmup: int = 0) -> list[DtRow]:
    """The article's dt table. Every run covers the same stretch of flight (the duration of
    frames_at_60 frames at 1/60 s), so only the sampling rate changes, not the scene."""

    renderer = Renderer(defines=dict(defines or {})) if pipeline == "raw" else None
    rows = []
    for fps in SWEEP_FPS:
        frames = _dt_frames(frames_at_60, fps)
        run = measure(state, frames, fps, defines, threshold=threshold, renderer=renderer, desc=f"dt 1/{fps:g}",
                      pipeline=pipeline, warmup=warmup)
        rows.append(DtRow(fps, frames, run.result))
    return rows


def sweep_speed(state, frames: int, fps: float, defines=None, threshold: float = POP_THRESHOLD,
                pipeline: str = "raw", warmup: int = 0) -> list[SpeedRow]:

    renderer = Renderer(defines=dict(defines or {})) if pipeline == "raw" else None
    rows = []
    for speed in SWEEP_SPEEDS:
        run = measure(replace(state, speed=speed), frames, fps, defines, threshold=threshold,
                      renderer=renderer, desc=f"speed {speed:g}", pipeline=pipeline, warmup=warmup)
        rows.append(SpeedRow(speed, run.result))
    return rows


def _fmt_ratio(value: float) -> str:
    return "   -" if value != value else f"{value:4.2f}"


def run(args) -> int:
    state = state_from_args(args)
    choice = pipeline_from_args(args)
    defines, pipeline = choice.defines, choice.pipeline
    warmup = warmup_from_args(args) if pipeline != "raw" else 0
    check_frames(args.frames)
    if args.sweep and args.heatmap:
        raise ValueError("--heatmap belongs to a single sequence, not to --sweep")
    # Every sequence the command will render stays in range to its last frame, checked first.
    if args.sweep == "dt":
        for fps in SWEEP_FPS:
            state.validate_sequence(_dt_frames(args.frames, fps), fps)
    elif args.sweep == "speed":
        for speed in SWEEP_SPEEDS:
            replace(state, speed=speed).validate_sequence(args.frames, args.fps)
    else:
        state.validate_sequence(args.frames, args.fps)

    if args.sweep == "dt":
        rows = sweep_dt(state, args.frames, defines, args.threshold, pipeline, warmup)
        print(f"flicker dt sweep: {state.width}x{state.height}, speed {state.speed:g} m/s, "
              f"z {state.z:g}, seed {state.seed}, {(args.frames - 1) / 60.0:.3f} s of flight each")
        print("dt      frames |   d1     d2   d2/d1  popPct | article: d1    d2   d2/d1  popPct")
        for row in rows:
            fps, frames, r = row.fps, row.frames, row.result
            a = ARTICLE_DT[fps]
            print(f"1/{fps:<5g} {frames:6d} | {r.d1:5.3f}  {r.d2:5.3f}  {_fmt_ratio(r.ratio)}  {r.pop_pct:5.2f}% |"
                  f"        {a[0]:5.3f} {a[1]:5.3f} {a[2]:4.2f}  {a[3]:5.2f}%")
        payload = {"sweep": "dt", "width": state.width, "height": state.height, "speed": state.speed,
                   "z": state.z, "seed": state.seed, "threshold": args.threshold, "defines": defines,
                   "rows": [_payload(row.result, state, row.frames, row.fps, args.threshold, defines)
                            for row in rows]}
    elif args.sweep == "speed":
        rows = sweep_speed(state, args.frames, args.fps, defines, args.threshold, pipeline, warmup)
        print(f"flicker speed sweep: {state.width}x{state.height}, dt 1/{args.fps:g} s, {args.frames} frames, "
              f"z {state.z:g}, seed {state.seed}")
        print("speed |   d1     d2   d2/d1  popPct | article popPct")
        for row in rows:
            r = row.result
            print(f"{row.speed:5.2f} | {r.d1:5.3f}  {r.d2:5.3f}  {_fmt_ratio(r.ratio)}  {r.pop_pct:5.2f}% |"
                  f" {ARTICLE_SPEED_POP[row.speed]:5.2f}%")
        payload = {"sweep": "speed", "width": state.width, "height": state.height, "fps": args.fps,
                   "dt": 1.0 / args.fps, "frames": args.frames, "z": state.z, "seed": state.seed,
                   "threshold": args.threshold, "defines": defines,
                   "rows": [_payload(row.result, replace(state, speed=row.speed), args.frames, args.fps,
                                     args.threshold, defines) for row in rows]}
    else:
        run = measure(state, args.frames, args.fps, defines, args.threshold, keep_frame=bool(args.heatmap),
                      pipeline=pipeline, warmup=warmup)
        result, middle = run.result, run.middle
        payload = _payload(result, state, args.frames, args.fps, args.threshold, defines)
        print(f"flicker: popPct {result.pop_pct:.2f}%  d1 {result.d1:.3f}  d2 {result.d2:.3f}  "
              f"d2/d1 {_fmt_ratio(result.ratio).strip()}  ({args.frames} frames {state.width}x{state.height}, "
              f"speed {state.speed:g} m/s, dt 1/{args.fps:g} s, z {state.z:g}, seed {state.seed}, {pipeline})")
        if args.heatmap:
            # Colour = share of the sequence's frame triples in which that pixel popped.
            peak = max(float(result.pop_share.max()), 1e-9)
            path = save_png(upscale(overlay(middle, result.pop_share / peak)), args.heatmap)
            print(f"wrote {path} (pop share per pixel over the middle frame, brightest = {100 * peak:.0f}%)")
    if args.json:
        print(f"wrote {write_json(args.json, payload)}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("flicker", help="temporal popping (popPct, d1, d2) of a fixed-clock sequence",
                       description=__doc__)
    add_state_arguments(p, width=160, height=90, speed=ARTICLE_SPEED,
                        speed_note=", the speed of the article's measurements; the page flies at 0.50")
    p.add_argument("--frames", type=positive_int, default=24,
                   help="frames in the sequence (default 24); with --sweep dt, frames at 1/60 s, "
                        "and the finer clocks cover the same flight time")
    p.add_argument("--fps", type=positive_float, default=60.0, help="clock: dt = 1/fps (default 60)")
    p.add_argument("--threshold", type=positive_float, default=POP_THRESHOLD,
                   help=f"|d2| above which a pixel pops, 0-255 luminance (default {POP_THRESHOLD:g})")
    p.add_argument("--sweep", choices=("dt", "speed"),
                   help="print the article's table: dt 1/60, 1/240, 1/960, or speed 0, 0.35, 0.55, 0.82")
    p.add_argument("--json", type=json_path, help="write the figures to this JSON file")
    p.add_argument("--heatmap", type=png_path, help="write a PNG (.png) of where pops happen")
    add_pipeline_arguments(p)
    add_verbose_argument(p)
    p.set_defaults(func=run)
