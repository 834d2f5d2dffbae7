"""The methods `bloom-passage temporal` compares and their frame stacks: the film (cached on
disk by the shader text and every input) and its own convergence, each pipeline's sequence
after its warm-up, the march's cost per pixel, and run_methods, which measures every
method against the film of the same flight (TemporalResult)."""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, field, fields, replace

import numpy as np

from ... import parallel, sequence
from ...assembly import assemble_program
from ...cache import cached
from ...pipeline import Pipeline
from ...progress import progress
from ...renderer import Renderer
from ...settings import article_march, value
from ..metrics import compare_with_film, flicker_metrics, flip_figures, luminance, luminance_psnr

SLOW_SPEED = 0.35  # the article's "slower camera" fallback
DEFAULT_WARMUP = sequence.WARMUP_FRAMES  # frames of flight before the measured ones
ARTICLE_POP_PCT = 4.22  # 765x595, speed 0.82, dt 1/60
ARTICLE_STILL_POP_PCT = 0.03


@dataclass(frozen=True)
class Method:
    label: str
    pipeline: str  # "film", or a pipeline of the manifest
    defines: dict = field(default_factory=dict)
    speed: float | None = None  # None: the state's speed
    article: bool = False  # the article's march: every addition of settings.glsl off

    def build_defines(self) -> dict:
        """The method's defines (the article's march read from settings.glsl when it is run)."""
        return {**(article_march() if self.article else {}), **self.defines}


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
    # The article's own march (its step rule, no additions), one sample per pixel: the point
    # the cost chart starts from; and the upsampling lever (docs/motion.md).
    Method("article's march", "raw", {"BP_PREFILTER": 0}, article=True),
    Method("default, upsampled 2x2", "temporal", {"BP_TAA_UPSAMPLE": 2}),
)
DEFAULT_METHOD = next(m for m in METHODS if m.label == "default")  # the page's pipeline as it ships


def _film_key(
    state, frames: int, fps: float, instants: int, supersample: int, shutter_angle: float, defines: dict
) -> str:

    _, fragment = assemble_program("render", defines)
    payload = json.dumps(
        {
            "shader": hashlib.sha256(fragment.text.encode()).hexdigest(),
            "state": repr(state),
            "frames": frames,
            "fps": fps,
            "instants": instants,
            "supersample": supersample,
            "offsets": sequence.film_offsets(instants).round(9).tolist(),
            "shutter": shutter_angle,
        },
        sort_keys=True,
    )
    return hashlib.sha256(payload.encode()).hexdigest()[:24]


def film_stack(
    state,
    frames: int,
    fps: float,
    *,
    instants: int = sequence.FILM_INSTANTS,
    supersample: int = sequence.FILM_SUPERSAMPLE,
    shutter_angle: float = sequence.FILM_SHUTTER_ANGLE,
    defines=None,
    cache: bool = True,
    desc: str = "film",
    runner=None,
) -> np.ndarray:
    """(frames, H, W, 3) uint8 film of the flight from `state` (parallel.film_frames, with the
    film's settings: the prefilter off), cached on disk by the shader text and every input
    (bloom_passage.cache); runner: a parallel backend (parallel.py) renders it, a task per
    frame, the same frames."""
    film = sequence.film_settings(instants, supersample, shutter_angle, defines)
    defines = dict(film.defines)

    def render() -> np.ndarray:
        return np.stack(list(parallel.film_frames(state, frames, fps, film, runner=runner, desc=desc)))

    key = _film_key(state, frames, fps, instants, supersample, shutter_angle, defines)
    return cached("film", key, render, shape=(frames, state.height, state.width, 3), dtype=np.uint8, enabled=cache)


def method_stack(
    method: Method,
    state,
    frames: int,
    fps: float,
    warmup: int = DEFAULT_WARMUP,
    shutter_angle: float = sequence.FILM_SHUTTER_ANGLE,
    extra_defines=None,
    scale: float = 1.0,
) -> tuple[np.ndarray, float]:
    """(frames, H, W, 3) uint8 and the median ms per measured frame of a pipeline's sequence;
    scale: a temporal pipeline's render scale (it marches that share of the pixels)."""

    defines = {**(extra_defines or {}), **method.build_defines()}
    if method.pipeline == "raw":
        renderer = Renderer(defines=defines)
        draw, start = renderer.render, 0
    else:
        pipeline = Pipeline(method.pipeline, defines, shutter_angle=shutter_angle, scale=scale)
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


def rays_per_pixel_inverse(defines: dict, pipeline: str) -> int:
    """N^2 for a temporal pipeline upsampled N x N (temporal.glsl UPSAMPLE), else 1."""
    if pipeline != "temporal" or not value("BP_TAA", defines):
        return 1
    return int(value("BP_TAA_UPSAMPLE", defines)) ** 2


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
    flip_mean: float | None = None  # FLIP against the film (metrics.flip_figures), mean over pixels and frames
    flip_p95: float | None = None  # ... its FLIP_PERCENTILE-th percentile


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
    stacks: dict = field(default_factory=dict, repr=False)  # label -> (F, H, W, 3)
    excess_maps: dict = field(default_factory=dict, repr=False)  # label -> (H, W)

    def row(self, label: str) -> MethodRow:
        return next(r for r in self.rows if r.label == label)

    def to_json(self) -> dict:
        """The figures (every field but the frames and maps), as common.write_json writes a dataclass."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("stacks", "excess_maps")}


def luminance_stack(stack: np.ndarray) -> np.ndarray:
    return np.stack([luminance(f) for f in stack])


def run_methods(
    state,
    frames: int,
    fps: float,
    methods=METHODS,
    *,
    warmup: int = DEFAULT_WARMUP,
    instants: int = sequence.FILM_INSTANTS,
    supersample: int = sequence.FILM_SUPERSAMPLE,
    shutter_angle: float = sequence.FILM_SHUTTER_ANGLE,
    defines=None,
    cache: bool = True,
    cost: bool = True,
    convergence: bool = False,
    runner=None,
) -> TemporalResult:
    """Every method against the film; runner: a parallel backend for the film and its
    convergence frame (tasks; the pipelines' own sequences render here, timed)."""
    defines = dict(defines or {})
    films, rows, marches = {}, [], {}
    settings = sequence.film_settings(instants, supersample, shutter_angle, defines)
    result = TemporalResult([], state.width, state.height, frames, fps, state.z, state.seed, warmup, settings)

    def film_for(speed: float) -> np.ndarray:
        if speed not in films:
            # The film is the raw march (no prefilter: a film integrates the point samples).
            films[speed] = film_stack(
                replace(state, speed=speed),
                frames,
                fps,
                instants=instants,
                supersample=supersample,
                shutter_angle=shutter_angle,
                defines={**defines, "BP_PREFILTER": 0},
                cache=cache,
                desc=f"film at {speed:g} m/s",
                runner=runner,
            )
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
            comparison = flip = None
        else:
            comparison = compare_with_film(lum, film)
            flip = flip_figures(film_for(speed), stack)
            result.excess_maps[method.label] = comparison.excess_share
        evaluations = None
        if cost and method.pipeline != "film":
            # Methods that differ only in their temporal passes march alike: measured once.
            key = (speed, tuple(sorted(march_defines({**defines, **method.build_defines()}, method.pipeline).items())))
            if key not in marches:
                marches[key] = evaluations_per_pixel(replace(state, speed=speed), dict(key[1]))
            # per displayed pixel: an upsampled march draws one pixel in N^2 each frame
            evaluations = marches[key] / rays_per_pixel_inverse({**defines, **method.build_defines()}, method.pipeline)
        result.stacks[method.label] = stack
        rows.append(
            MethodRow(
                method.label,
                method.pipeline,
                method.build_defines(),
                speed,
                pops,
                comparison.excess_pct if comparison else None,
                comparison.psnr_mean if comparison else None,
                comparison.psnr_worst if comparison else None,
                comparison.ssim_mean if comparison else None,
                comparison.ssim_worst if comparison else None,
                evaluations,
                ms,
                flip.mean if flip else None,
                flip.percentile if flip else None,
            )
        )
    result.rows = rows
    if convergence:
        frame = frames // 2
        result.convergence = FilmConvergence(
            frame,
            2 * instants,
            2 * supersample,
            film_convergence(
                state,
                fps,
                frame,
                instants=instants,
                supersample=supersample,
                shutter_angle=shutter_angle,
                defines=defines,
                cache=cache,
                film=film_for(state.speed)[frame],
                runner=runner,
            ),
        )
    return result


def film_convergence(
    state,
    fps: float,
    frame: int,
    *,
    instants: int = sequence.FILM_INSTANTS,
    supersample: int = sequence.FILM_SUPERSAMPLE,
    shutter_angle: float = sequence.FILM_SHUTTER_ANGLE,
    defines=None,
    cache: bool = True,
    film: np.ndarray | None = None,
    runner=None,
) -> float:
    """Luminance PSNR (dB) between frame `frame` of the film (given, or rendered) and the
    same frame with twice the instants and twice the samples per axis: how far the film is
    from its own limit."""
    defines = {**dict(defines or {}), "BP_PREFILTER": 0}
    if film is None:
        film = film_stack(
            state,
            frame + 1,
            fps,
            instants=instants,
            supersample=supersample,
            shutter_angle=shutter_angle,
            defines=defines,
            cache=cache,
            runner=runner,
        )[frame]
    key = _film_key(state, frame, fps, 2 * instants, 2 * supersample, shutter_angle, defines)

    def render_doubled() -> np.ndarray:
        task = parallel.FilmFrame(
            state, frame, fps, 2 * instants, 2 * supersample, shutter_angle, parallel.define_items(defines)
        )
        return next(iter((runner or parallel.InProcess()).map(parallel.film_frame, [task])))

    doubled = cached(
        "film", f"{key}-doubled", render_doubled, shape=(state.height, state.width, 3), dtype=np.uint8, enabled=cache
    )
    return luminance_psnr(film, doubled)
