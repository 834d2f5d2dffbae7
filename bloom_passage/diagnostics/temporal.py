"""`bloom-passage temporal`: each pipeline against a film of the same flight.

The film (sequence.film_frames) integrates every frame's interval over its shutter and
supersamples it: what a camera would record. A white edge that crosses a pixel between two
frames pops on film too, so popPct alone cannot tell an artefact from real motion; the
excess pops (triples where |d2(sequence) - d2(film)| > 12) can. For the film, raw (one
sample per pixel at the frame instant, no prefilter), each stage alone, the default
pipeline, the default with motion vectors of the camera alone (BP_TAA_FLOWER_MOTION=0), with
the raw march's pixel-wide step cone (BP_TAA_STEP_CONE=1) and jittered in flight, and raw
at the article's slower {slow} m/s (against its own film), this prints
popPct, excess pops, luminance PSNR and SSIM to the film (mean and worst frame), field
evaluations per pixel and ms per frame. Temporal sequences are measured after a warm-up
on the same fixed clock, as a page that has been flying shows them.

--still holds the camera and clock (the page paused): the history then converges frame by
frame toward the converged march (the sweep's 5 mm uniform reference) integrated over the
same sub-pixel positions, past the error of the flight's adaptive march over those positions
(held, the march takes steps BP_TAA_HELD_STEP as long).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from .. import sequence
from ..assembly import assemble_program
from ..cache import cached, usable as cache_usable
from ..cliutil import (add_define_argument, add_film_arguments, add_state_arguments, add_verbose_argument,
                       defines_from_args, film_from_args, json_path, nonnegative_int, png_path, positive_float,
                       positive_int, state_from_args, warmup_from_args)
from ..images import save_png
from ..pipeline import STILL_FRAMES, Pipeline, still_frames
from ..progress import progress
from ..renderer import Renderer, luminance
from ..settings import value
from .common import overlay, upscale, write_json
from .metrics import POP_THRESHOLD, check_frames, compare_with_film, flicker_metrics
from .sweep import fixed_march

ARTICLE_SPEED = 0.82
SLOW_SPEED = 0.35            # the article's "slower camera" fallback
DEFAULT_WARMUP = sequence.WARMUP_FRAMES      # frames of flight before the measured ones
ARTICLE_POP_PCT = 4.22       # 765x595, speed 0.82, dt 1/60
ARTICLE_STILL_POP_PCT = 0.03


@dataclass(frozen=True)
class Method:
    label: str
    pipeline: str                    # "film", or a pipeline of the manifest
    defines: dict = field(default_factory=dict)
    speed: float | None = None       # None: the state's speed


METHODS = (
    Method("film", "film"),
    Method("raw", "raw", {"BP_PREFILTER": 0}),
    Method("prefilter alone", "raw", {"BP_PREFILTER": 1}),
    Method("TAA alone", "temporal", {"BP_PREFILTER": 0, "BP_MOTION_BLUR": 0}),
    Method("motion blur alone", "temporal", {"BP_PREFILTER": 0, "BP_TAA": 0}),
    Method("default", "temporal", {}),
    Method("default, camera motion only", "temporal", {"BP_TAA_FLOWER_MOTION": 0}),
    Method("default, pixel-wide steps", "temporal", {"BP_TAA_STEP_CONE": 1.0}),
    Method("default, jitter in flight", "temporal", {"BP_TAA_JITTER_IN_FLIGHT": 1}),
    Method(f"raw at {SLOW_SPEED} m/s", "raw", {"BP_PREFILTER": 0}, SLOW_SPEED),
)


def _film_key(state, frames: int, fps: float, instants: int, supersample: int, shutter_angle: float,
              defines: dict) -> str:

    _, fragment = assemble_program("render", defines)
    payload = json.dumps({"shader": hashlib.sha256(fragment.text.encode()).hexdigest(), "state": repr(state),
                          "frames": frames, "fps": fps, "instants": instants, "supersample": supersample,
                          "offsets": sequence.film_offsets(instants).round(9).tolist(),
                          "shutter": shutter_angle}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:24]


def film_stack(state, frames: int, fps: float, *, instants: int = sequence.FILM_INSTANTS,
               supersample: int = sequence.FILM_SUPERSAMPLE, shutter_angle: float = sequence.FILM_SHUTTER_ANGLE,
               defines=None, cache: bool = True, desc: str = "film") -> np.ndarray:
    """(frames, H, W, 3) uint8 film of the flight from `state` (sequence.film_frames, with the
    film's settings: the prefilter off), cached on disk by the shader text and every input
    (bloom_passage.cache)."""
    film = sequence.film_settings(instants, supersample, shutter_angle, defines)
    defines = dict(film.defines)

    def render() -> np.ndarray:
        return np.stack(list(progress(sequence.film_frames(state, frames, fps, film), frames, desc, unit="frame")))

    key = _film_key(state, frames, fps, instants, supersample, shutter_angle, defines)
    return cached("film", key, render, shape=(frames, state.height, state.width, 3), dtype=np.uint8, enabled=cache)


def method_stack(method: Method, state, frames: int, fps: float, warmup: int = DEFAULT_WARMUP,
                 shutter_angle: float = sequence.FILM_SHUTTER_ANGLE, extra_defines=None) -> tuple[np.ndarray, float]:
    """(frames, H, W, 3) uint8 and the median ms per measured frame of a pipeline's sequence."""

    defines = {**(extra_defines or {}), **method.defines}
    if method.pipeline == "raw":
        renderer = Renderer(defines=defines)
        draw, start = renderer.render, 0
    else:
        pipeline = Pipeline(method.pipeline, defines, shutter_angle=shutter_angle)
        draw, start = pipeline.render, -warmup
    out, times = [], []
    for k in progress(range(start, frames), frames - start, method.label):
        began = time.perf_counter()
        image = draw(sequence.on_clock(state, k, fps))
        if k >= 0:
            times.append(1000.0 * (time.perf_counter() - began))
            out.append(image)
    return np.stack(out), float(np.median(times))


def march_defines(defines: dict, pipeline: str = "raw") -> dict:
    """The defines the march sees: the temporal passes' own switches dropped (they add no
    field evaluations), and in flight the temporal pipeline's narrower step cone."""

    march = {k: v for k, v in defines.items() if not k.startswith(("BP_TAA", "BP_MOTION"))}
    if pipeline == "temporal" and value("BP_TAA", defines):
        march["BP_STEP_CONE"] = value("BP_TAA_STEP_CONE", defines)
    return march


def evaluations_per_pixel(state, defines: dict) -> float:
    """Mean field evaluations per pixel of the march with these defines (march_defines; the
    debug target; the temporal passes add no field evaluations)."""

    _, debug = Renderer(defines=defines).render_debug(state)
    return float(debug.evaluations.mean())


@dataclass
class MethodRow:
    label: str
    pipeline: str
    defines: dict
    speed: float
    pop_pct: float
    excess_pct: float | None
    psnr_mean: float | None
    psnr_worst: float | None
    ssim_mean: float | None
    ssim_worst: float | None
    evaluations: float | None
    ms: float | None


@dataclass
class FilmConvergence:
    """How far the film is from its own limit: frame `frame` against the same frame with
    `instants` instants and `supersample`^2 samples (twice the film's), luminance PSNR."""

    frame: int
    instants: int
    supersample: int
    psnr: float


@dataclass
class TemporalResult:
    rows: list[MethodRow]
    width: int
    height: int
    frames: int
    fps: float
    z: float
    seed: int
    warmup: int
    film: sequence.FilmSettings
    convergence: FilmConvergence | None = None
    stacks: dict = field(default_factory=dict, repr=False)         # label -> (F, H, W, 3)
    excess_maps: dict = field(default_factory=dict, repr=False)    # label -> (H, W)

    def row(self, label: str) -> MethodRow:
        return next(r for r in self.rows if r.label == label)

    def to_json(self) -> dict:
        """The figures (every field but the frames and maps), as common.write_json writes a dataclass."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("stacks", "excess_maps")}


def luminance_stack(stack: np.ndarray) -> np.ndarray:
    return np.stack([luminance(f) for f in stack])


def run_methods(state, frames: int, fps: float, methods=METHODS, *, warmup: int = DEFAULT_WARMUP,
                instants: int = sequence.FILM_INSTANTS, supersample: int = sequence.FILM_SUPERSAMPLE,
                shutter_angle: float = sequence.FILM_SHUTTER_ANGLE, defines=None, cache: bool = True,
                cost: bool = True, convergence: bool = False) -> TemporalResult:
    defines = dict(defines or {})
    films, rows, marches = {}, [], {}
    settings = sequence.film_settings(instants, supersample, shutter_angle, defines)
    result = TemporalResult([], state.width, state.height, frames, fps, state.z, state.seed, warmup, settings)

    def film_for(speed: float) -> np.ndarray:
        if speed not in films:
            # The film is the raw march (no prefilter: a film integrates the point samples).
            films[speed] = film_stack(replace(state, speed=speed), frames, fps, instants=instants,
                                      supersample=supersample, shutter_angle=shutter_angle,
                                      defines={**defines, "BP_PREFILTER": 0}, cache=cache,
                                      desc=f"film at {speed:g} m/s")
        return films[speed]

    for method in methods:
        speed = state.speed if method.speed is None else method.speed
        film = luminance_stack(film_for(speed))
        if method.pipeline == "film":
            stack, ms, lum = film_for(speed), None, film
        else:
            stack, ms = method_stack(method, replace(state, speed=speed), frames, fps, warmup, shutter_angle, defines)
            lum = luminance_stack(stack)
        pops = flicker_metrics(lum).pop_pct
        if method.pipeline == "film":
            comparison = None
        else:
            comparison = compare_with_film(lum, film)
            result.excess_maps[method.label] = comparison.excess_share
        evaluations = None
        if cost and method.pipeline != "film":
            # Methods that differ only in their temporal passes march alike: measured once.
            key = (speed, tuple(sorted(march_defines({**defines, **method.defines}, method.pipeline).items())))
            if key not in marches:
                marches[key] = evaluations_per_pixel(replace(state, speed=speed), dict(key[1]))
            evaluations = marches[key]
        result.stacks[method.label] = stack
        rows.append(MethodRow(
            method.label, method.pipeline, dict(method.defines), speed, pops,
            comparison.excess_pct if comparison else None, comparison.psnr_mean if comparison else None,
            comparison.psnr_worst if comparison else None, comparison.ssim_mean if comparison else None,
            comparison.ssim_worst if comparison else None, evaluations, ms))
    result.rows = rows
    if convergence:
        frame = frames // 2
        result.convergence = FilmConvergence(frame, 2 * instants, 2 * supersample, film_convergence(
            state, fps, frame, instants=instants, supersample=supersample, shutter_angle=shutter_angle,
            defines=defines, cache=cache, film=film_for(state.speed)[frame]))
    return result


# ---------------------------------------------------------------------------- still camera
@dataclass
class StillResult:
    psnr: list[float]              # accumulated frame k (1-based) against the converged reference
    single_frame_psnr: float       # one raw frame (no jitter) against the same reference
    march_ceiling_psnr: float      # the flight's adaptive march over the same jitter positions, no history
    reference: dict
    width: int
    height: int
    z: float
    seed: int
    pop_pct: float                 # popPct of the held camera with the wind still blowing


def jitter_mean(state, frames: int, defines: dict) -> np.ndarray:
    """The march with these defines averaged over the sub-pixel jitter positions of the first
    `frames` frames of the accumulation, in display values (float, 0-255, undithered)."""

    pipeline = Pipeline("temporal", defines)
    pipeline._allocate(state.width, state.height)
    total = np.zeros((state.height, state.width, 3), np.float64)
    for k in progress(range(frames), frames, "jittered march"):
        pipeline.frame_index = k
        pipeline.run_pass(0, pipeline.frame_uniforms(state))
        total += pipeline.read("frame")[..., :3]
    return 255.0 * total / frames


def converged_reference(state, frames: int = STILL_FRAMES, step: float = 0.005, cache: bool = True) -> np.ndarray:
    """The sweep's converged march (uniform `step`) averaged over the same sub-pixel jitter
    positions the accumulation visits, in display values (float, 0-255, undithered)."""

    defines = {**fixed_march(step), "BP_PREFILTER": 0}
    key = hashlib.sha256(f"{_film_key(state, frames, 0.0, 0, 0, 0.0, defines)}-still".encode()).hexdigest()[:24]
    return cached("still", key, lambda: jitter_mean(state, frames, defines), shape=(state.height, state.width, 3),
                  dtype=np.float64, enabled=cache)


def film_convergence(state, fps: float, frame: int, *, instants: int = sequence.FILM_INSTANTS,
                     supersample: int = sequence.FILM_SUPERSAMPLE,
                     shutter_angle: float = sequence.FILM_SHUTTER_ANGLE, defines=None,
                     cache: bool = True, film: np.ndarray | None = None) -> float:
    """Luminance PSNR (dB) between frame `frame` of the film (given, or rendered) and the
    same frame with twice the instants and twice the samples per axis: how far the film is
    from its own limit."""
    from skimage.metrics import peak_signal_noise_ratio

    defines = {**dict(defines or {}), "BP_PREFILTER": 0}
    if film is None:
        film = film_stack(state, frame + 1, fps, instants=instants, supersample=supersample,
                          shutter_angle=shutter_angle, defines=defines, cache=cache)[frame]
    key = _film_key(state, frame, fps, 2 * instants, 2 * supersample, shutter_angle, defines)
    doubled = cached("film", f"{key}-doubled", lambda: sequence.film_frame(
        Renderer(defines=defines), state, frame, fps, instants=2 * instants, supersample=2 * supersample,
        shutter_angle=shutter_angle), shape=(state.height, state.width, 3), dtype=np.uint8, enabled=cache)
    lum = luminance_stack(np.stack([film, doubled]))
    return float(peak_signal_noise_ratio(lum[1], lum[0], data_range=255))


def run_still(state, frames: int = STILL_FRAMES, defines=None, cache: bool = True,
              flicker_frames: int = 24) -> StillResult:
    from skimage.metrics import peak_signal_noise_ratio

    held = replace(state, speed=0.0)
    reference = converged_reference(held, frames, cache=cache)
    pipeline = Pipeline("temporal", defines)
    psnr = [float(peak_signal_noise_ratio(reference, image.astype(np.float64), data_range=255))
            for image in progress(still_frames(pipeline, held, frames), frames, "still")]
    single = Renderer(defines=defines).render(held).astype(np.float64)
    # What a perfect accumulation of the flight's adaptive march could reach: its mean over
    # the same sub-pixel positions (the film's march, integrated over the pixel) against the
    # 5 mm one. Held, the march refines (BP_TAA_HELD_STEP), so the accumulation can pass it.
    ceiling = jitter_mean(held, frames, {**dict(defines or {}), "BP_PREFILTER": 0, "BP_TAA_HELD_STEP": 1.0})
    # The still camera's popPct: camera held, wind blowing (the article's 0.03%), after warm-up.
    stack, _ = method_stack(Method("default", "temporal", dict(defines or {})), held, flicker_frames, 60.0)
    return StillResult(psnr, float(peak_signal_noise_ratio(reference, single, data_range=255)),
                       float(peak_signal_noise_ratio(reference, ceiling, data_range=255)),
                       {"step": 0.005, "jitter_frames": frames}, state.width, state.height, state.z, state.seed,
                       flicker_metrics(luminance_stack(stack)).pop_pct)


# ---------------------------------------------------------------------------- pictures
def chart(path: Path, result: TemporalResult, title: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.5, 5.5))
    for row in result.rows:
        if row.excess_pct is None:
            continue
        marker = "*" if row.label == "default" else ("s" if row.pipeline == "raw" else "o")
        ax.plot([row.excess_pct], [row.psnr_mean], marker, ms=16 if marker == "*" else 9,
                mec="black", label=row.label)
        ax.annotate(row.label, (row.excess_pct, row.psnr_mean), xytext=(7, 5), textcoords="offset points", fontsize=8)
    ax.set_xlabel("excess pops against the film (% of pixel-frame triples)")
    ax.set_ylabel("luminance PSNR to the film (dB, mean over frames)")
    ax.set_xlim(left=0)
    ax.grid(True, alpha=0.3)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def strip(result: TemporalResult, labels=("film", "raw", "default"), frame: int | None = None) -> np.ndarray:
    """Top: the same frame from each method; bottom: where each has excess pops."""
    frame = result.frames // 2 if frame is None else frame

    top = [result.stacks[label][frame] for label in labels]
    bottom = []
    for label in labels:
        lum = luminance(result.stacks[label][frame])
        bottom.append(overlay(lum, result.excess_maps.get(label, np.zeros_like(lum)) * 4.0))
    gap_v = np.full((top[0].shape[0], 2, 3), 255, np.uint8)
    rows = [np.concatenate(sum(([img, gap_v] for img in images), [])[:-1], axis=1) for images in (top, bottom)]
    gap_h = np.full((2, rows[0].shape[1], 3), 255, np.uint8)
    return np.concatenate([rows[0], gap_h, rows[1]], axis=0)


# ---------------------------------------------------------------------------- command
def _fmt(value, spec: str, empty: str = "-") -> str:
    return empty if value is None or (isinstance(value, float) and math.isnan(value)) else format(value, spec)


def print_table(result: TemporalResult) -> None:
    print(f"temporal: {result.frames} frames {result.width}x{result.height}, dt 1/{result.fps:g} s, z {result.z:g}, "
          f"seed {result.seed}; film {result.film.instants} instants x {result.film.supersample}^2 samples, "
          f"shutter {result.film.shutter_angle:g} deg; temporal sequences after {result.warmup} frames of warm-up")
    print("method                   speed  popPct  excess   PSNR mean/worst   SSIM mean/worst  evals/px  ms/frame")
    for r in result.rows:
        print(f"{r.label:<24} {r.speed:5.2f} {r.pop_pct:6.2f}% {_fmt(r.excess_pct, '6.2f'):>6}%  "
              f"{_fmt(r.psnr_mean, '6.2f'):>6} / {_fmt(r.psnr_worst, '6.2f'):>6}  "
              f"{_fmt(r.ssim_mean, '.4f'):>6} / {_fmt(r.ssim_worst, '.4f'):>6}  {_fmt(r.evaluations, '7.1f'):>7}  "
              f"{_fmt(r.ms, '8.0f'):>8}")
    if result.convergence is not None:
        c = result.convergence
        print(f"film convergence: frame {c.frame} against {c.instants} instants x {c.supersample}^2 samples: "
              f"{c.psnr:.2f} dB")
    print(f"article: popPct {ARTICLE_POP_PCT}% at 765x595 (speed {ARTICLE_SPEED:g}, dt 1/60), {ARTICLE_STILL_POP_PCT}% still")


def run(args) -> int:
    state = state_from_args(args)
    defines = defines_from_args(args)
    if args.still:
        still = run_still(state, args.still_frames, defines, cache=not args.no_cache and cache_usable())
        print(f"temporal --still: {state.width}x{state.height}, z {state.z:g}, seed {state.seed}: accumulated "
              f"PSNR to the converged reference after 1, 8, 16, {len(still.psnr)} frames: "
              + ", ".join(f"{still.psnr[i - 1]:.2f}" for i in (1, 8, 16, len(still.psnr)) if i <= len(still.psnr))
              + f" dB (one raw frame: {still.single_frame_psnr:.2f} dB; the flight's adaptive march over the same "
              f"jitter, no history: {still.march_ceiling_psnr:.2f} dB); held camera, wind blowing: popPct "
              f"{still.pop_pct:.3f}% (article {ARTICLE_STILL_POP_PCT}%)")
        if args.json:
            print(f"wrote {write_json(args.json, still)}")
        return 0
    film = film_from_args(args, state)
    check_frames(args.frames)
    state.validate_sequence(args.frames + 1, args.fps, warmup=warmup_from_args(args))
    result = run_methods(state, args.frames, args.fps, warmup=warmup_from_args(args), instants=film.instants,
                         supersample=film.supersample, shutter_angle=film.shutter_angle, defines=defines,
                         cache=not args.no_cache and cache_usable(), convergence=not args.no_film_check)
    print_table(result)
    if args.json:
        print(f"wrote {write_json(args.json, result)}")
    if args.chart:
        path = chart(Path(args.chart), result, f"Each pipeline against the film: {result.frames} frames "
                     f"{result.width}x{result.height}, speed {state.speed:g}, dt 1/{args.fps:g}, z {state.z:g}")
        print(f"wrote {path}")
    if args.heatmap:
        path = save_png(upscale(strip(result), 960), args.heatmap)
        print(f"wrote {path} (top: film, raw, default at frame {result.frames // 2}; bottom: their excess pops)")
    return 0


def register(sub) -> None:
    p = sub.add_parser("temporal", help="each pipeline against a film of the same flight: excess pops, PSNR, cost",
                       description=__doc__.format(slow=SLOW_SPEED))
    add_state_arguments(p, width=320, height=180, speed=ARTICLE_SPEED,
                        speed_note=", the speed of the article's measurements")
    p.add_argument("--frames", type=positive_int, default=24, help="measured frames (default 24)")
    p.add_argument("--fps", type=positive_float, default=60.0, help="clock: dt = 1/fps (default 60)")
    p.add_argument("--warmup", type=nonnegative_int,
                   help=f"frames of flight before the measured ones, for the history (default {DEFAULT_WARMUP})")
    add_film_arguments(p, switch=False, title="the film every method is measured against (and, for --shutter-angle, "
                                              "the pipelines' motion blur)")
    p.add_argument("--still", action="store_true",
                   help="hold the camera and clock: accumulation against the converged reference, frame by frame")
    p.add_argument("--still-frames", type=positive_int, default=STILL_FRAMES,
                   help=f"with --still: frames accumulated (default {STILL_FRAMES})")
    p.add_argument("--no-cache", action="store_true", help="render the film again instead of reading the cache")
    p.add_argument("--no-film-check", action="store_true",
                   help="skip the film's convergence figure (its middle frame at twice the instants and twice "
                        "the samples per axis)")
    outputs = p.add_argument_group("outputs (each checked before any work starts)")
    outputs.add_argument("--json", type=json_path, help="write the figures to this JSON file")
    outputs.add_argument("--chart", type=png_path,
                         help="write a PNG: PSNR to the film against excess pops, a point per method")
    outputs.add_argument("--heatmap", type=png_path,
                         help="write a PNG strip: film, raw and default, with their excess pops")
    add_define_argument(p)
    add_verbose_argument(p)
    p.set_defaults(func=run)
