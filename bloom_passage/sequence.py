"""Frame sequences on a fixed clock, rendered in this process: what `render --frames`,
`video` and the diagnostics draw their frames from, through the parallel seam
(bloom_passage.parallel: frames and film_frames, in this process or on Ray). Frame k is the
state at time k/fps after the start (wind clock time + k/fps, camera z + speed k/fps), never
the wall clock.

Pipelines (PIPELINES, the manifest's): "raw" is one sample per pixel at the frame instant;
"temporal" (the page's default) adds the prefilter, temporal accumulation and motion blur
(bloom_passage/pipeline.py). A temporal sequence starts with an empty history, as the page
does when it opens at the sequence's first state. The film (render_film) is the offline
reference: each frame integrates its frame interval, centred on the frame's instant, over
`instants` stratified times, each rendered at `supersample` times the resolution and
box-filtered. Each instant moves its samples within their cells by its own offset
(film_offsets), so the frame's instants x supersample^2 rays fall on as many different places
of the pixel: a grid that every instant repeated would see a slow edge cross the pixel in
supersample^2 jumps, and pop where no camera would (docs/motion.md#the-film). The film is the
raw march integrated: no prefilter (the prefilter is the pipelines' stand-in for that
integration). film_settings builds what a film depends on besides the state and clock, for
`render --film`, `video --film` and `temporal` alike, so the same inputs give the same film.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from .manifest import default_pipeline, pipeline_names
from .pipeline import (
    DEFAULT_SHUTTER_ANGLE,
    STILL_FRAMES,
    Pipeline,
    check_scale,
    scaled_size,
    scaled_up,
    still_frames,
    upsamples,
)
from .probe import Probe
from .progress import progress as progress_bar
from .renderer import Renderer
from .state import MAX_SIZE, FieldError, FrameState

PIPELINES = pipeline_names()
DEFAULT_PIPELINE = default_pipeline()  # the manifest's: what the page shows
WARMUP_FRAMES = 16  # flight before a single temporal frame, so it has the history the page would
FILM_INSTANTS = 8
FILM_SUPERSAMPLE = 2
FILM_SHUTTER_ANGLE = DEFAULT_SHUTTER_ANGLE  # the film integrates the interval the motion blur spans
INSTANTS_RANGE = (1, 64)  # film instants per frame: 64 already takes 64 renders a frame
SUPERSAMPLE_RANGE = (1, 4)  # film supersampling per side: 4 is 16 pixels per pixel


@dataclass(frozen=True)
class FilmSettings:
    """What a film frame depends on besides the state and the clock (film_settings builds it)."""

    instants: int = FILM_INSTANTS
    supersample: int = FILM_SUPERSAMPLE
    shutter_angle: float = FILM_SHUTTER_ANGLE
    defines: Mapping[str, object] = field(default_factory=lambda: {"BP_PREFILTER": 0})

    def check_size(self, state: FrameState) -> FilmSettings:
        """These settings, if `state` supersampled stays within MAX_SIZE per side; else FieldError."""
        big = (state.width * self.supersample, state.height * self.supersample)
        if max(big) > MAX_SIZE:
            raise FieldError(
                "supersample",
                f"{self.supersample} renders {big[0]}x{big[1]}, over the {MAX_SIZE} px per side limit: "
                f"must be in {SUPERSAMPLE_RANGE[0]}.."
                f"{max(1, MAX_SIZE // max(state.width, state.height))} at {state.width}x{state.height}",
            )
        return self


def film_settings(
    instants: int | None = None,
    supersample: int | None = None,
    shutter_angle: float | None = None,
    defines: Mapping[str, object] | None = None,
) -> FilmSettings:
    """The film's settings (None: the default), each checked against its range (FieldError
    naming the field), with the march's defines and the prefilter off: the one builder
    every command's film goes through."""
    instants = FILM_INSTANTS if instants is None else instants
    supersample = FILM_SUPERSAMPLE if supersample is None else supersample
    shutter_angle = FILM_SHUTTER_ANGLE if shutter_angle is None else shutter_angle
    for name, value, (low, high) in (
        ("instants", instants, INSTANTS_RANGE),
        ("supersample", supersample, SUPERSAMPLE_RANGE),
    ):
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise FieldError(name, f"must be an integer in {low}..{high}, got {value!r}")
    if not 0.0 < shutter_angle <= 360.0:
        raise FieldError("shutter_angle", f"must be in (0, 360] degrees, got {shutter_angle!r}")
    return FilmSettings(instants, supersample, float(shutter_angle), {**dict(defines or {}), "BP_PREFILTER": 0})


def frame_times(k: int, fps: float, instants: int, shutter_angle: float) -> np.ndarray:
    """The frame-index times of frame k's film instants: stratified over the fraction
    shutter_angle/360 of the frame interval, centred on k (360: t_j = k - 1/2 + (j + 1/2)/N)."""
    open_fraction = shutter_angle / 360.0
    return k + open_fraction * ((np.arange(instants) + 0.5) / instants - 0.5)


def film_offsets(instants: int) -> np.ndarray:
    """(instants, 2) sample offsets of a film's instants within their supersample cells, in
    cells (x right, y up): instant j takes the Hammersley point (j + 1/2) / N, Phi_2(j),
    Phi_3(j) of time and place, so time and each axis are stratified together (for N a power
    of two, time and x form a (0, 2)-net), shifted so the offsets' mean is the cell's centre
    (one instant: the centre itself). The points are the GLSL's own (temporal.glsl halton23,
    the TAA jitter's sequence, float32), evaluated through the probe: a GL context is needed."""
    points = Probe().halton(np.arange(instants)).astype(np.float64)
    return points - points.mean(axis=0) if instants else points  # none: (0, 2), no mean to take


def check_pipeline(pipeline: str) -> str:
    """`pipeline`, if it is one of the manifest's; else FieldError."""
    if pipeline not in PIPELINES:
        raise FieldError("pipeline", f"must be one of {', '.join(PIPELINES)}, got {pipeline!r}")
    return pipeline


def render_flight(
    state: FrameState,
    count: int,
    fps: float,
    *,
    pipeline: str = DEFAULT_PIPELINE,
    defines=None,
    renderer=None,
    warmup: int = 0,
    progress: bool = False,
    scale: float = 1.0,
) -> Iterator[np.ndarray]:
    """RGB uint8 frames 0..count-1 of the fixed-clock sequence from `state`, rendered here; a
    temporal pipeline first flies `warmup` frames before frame 0 to build its history.
    progress=True: one progress bar (or line) over the warm-up and the frames together.
    scale: the page's render scale (`scale=`): below 1 the temporal pipeline marches that
    share of the pixels and resolves at the state's size; raw draws a smaller image and
    scales it up, as the page does (pipeline.upsamples).
    (parallel.frames is the one entry: this is its in-process run.)"""
    check_pipeline(pipeline)
    scale = check_scale(scale)
    warmup = 0 if pipeline == "raw" else warmup
    state.validate_sequence(count, fps, warmup=warmup)  # first and last frame in range, before any
    # the size drawn: the state's, or a smaller one scaled up after
    temporal = upsamples(pipeline, defines)
    small = (state.width, state.height) if temporal or scale == 1 else scaled_size(state.width, state.height, scale)
    drawn_state = replace(state, width=small[0], height=small[1])
    if pipeline == "raw":
        renderer = renderer or Renderer(defines=defines)
        draw = lambda k: renderer.render(drawn_state.advanced(k, fps))  # noqa: E731
    else:
        runner = Pipeline(pipeline, defines, scale=scale if temporal else 1.0)
        draw = lambda k: runner.render(on_clock(drawn_state, k, fps))  # noqa: E731
    if small != (state.width, state.height):
        smaller = draw
        draw = lambda k: scaled_up(smaller(k), state.width, state.height)  # noqa: E731
    clock = range(-warmup, count)
    drawn = ((k, draw(k)) for k in clock)
    if progress:  # counts frames drawn, so nothing shows before the first is
        flight = f" ({warmup} warm-up frames, then {count})" if warmup else ""
        drawn = progress_bar(drawn, len(clock), f"render {state.width}x{state.height}{flight}", unit="frame")
    for k, image in drawn:
        if k >= 0:
            yield image


def on_clock(state: FrameState, k: float, fps: float) -> FrameState:
    """Frame k of the clock (k may be fractional or negative); before the wind clock starts
    (warm-up frames, or a film's first shutter interval, of a state near time 0) the wind
    holds at 0 while the camera flies on."""
    at = state.advanced(k, fps)
    return replace(at, time=max(at.time, 0.0))


def single_frame(
    state: FrameState,
    fps: float,
    *,
    pipeline: str = DEFAULT_PIPELINE,
    defines=None,
    warmup: int = WARMUP_FRAMES,
    still: bool = False,
    renderer=None,
    progress: bool = False,
    scale: float = 1.0,
) -> np.ndarray:
    """The frame the page shows at `state`: raw, or temporal after `warmup` frames of flight
    on the fixed clock (or, with `still`, after the held camera's history has converged, as
    the paused page shows it); progress=True: one bar (or line) over all the frames drawn;
    scale: the page's render scale (render_flight())."""
    if still and pipeline != "raw":
        scale = check_scale(scale)
        if upsamples(pipeline, defines):
            held = still_frames(Pipeline(pipeline, defines, scale=scale), state, STILL_FRAMES)
        else:
            small = scaled_size(state.width, state.height, scale)
            drawn = still_frames(
                Pipeline(pipeline, defines), replace(state, width=small[0], height=small[1]), STILL_FRAMES
            )
            held = (scaled_up(image, state.width, state.height) for image in drawn)
        if progress:
            held = progress_bar(held, STILL_FRAMES, f"render {state.width}x{state.height} (held camera)", unit="frame")
        return list(held)[-1]
    *_, image = render_flight(
        state,
        1,
        fps,
        pipeline=pipeline,
        defines=defines,
        renderer=renderer,
        warmup=warmup,
        progress=progress,
        scale=scale,
    )  # run to the end, so the progress says it is done
    return image


def film_frame(
    renderer,
    state: FrameState,
    k: int,
    fps: float,
    *,
    instants: int = FILM_INSTANTS,
    supersample: int = FILM_SUPERSAMPLE,
    shutter_angle: float = FILM_SHUTTER_ANGLE,
    offsets: bool = True,
) -> np.ndarray:
    """Frame k of the film: the mean over its instants of frames rendered at supersample x
    the size, each with its film_offsets offset, and box-filtered down (display values,
    rounded once at the end). offsets=False: every instant samples the cells' centres (the
    grid variant, which pops where slow edges cross)."""
    big = replace(state, width=state.width * supersample, height=state.height * supersample).validate()
    total = np.zeros((state.height, state.width, 3), np.float64)
    shifts = film_offsets(instants) if offsets else np.zeros((instants, 2))
    for t, shift in zip(frame_times(k, fps, instants, shutter_angle), shifts):
        image = renderer.render(on_clock(big, float(t), fps), subpixel=shift).astype(np.float64)
        total += image.reshape(state.height, supersample, state.width, supersample, 3).mean(axis=(1, 3))
    return np.clip(np.rint(total / instants), 0, 255).astype(np.uint8)


def render_film(state: FrameState, count: int, fps: float, film: FilmSettings | None = None) -> Iterator[np.ndarray]:
    """Frames 0..count-1 of the film (film_settings() when None), rendered here with the
    film's own defines (parallel.film_frames is the one entry: this is its in-process run)."""
    film = film or film_settings()
    film.check_size(state)
    state.validate_sequence(count + 1, fps)  # the last instant is within frame count
    renderer = Renderer(defines=film.defines)
    for k in range(count):
        yield film_frame(
            renderer,
            state,
            k,
            fps,
            instants=film.instants,
            supersample=film.supersample,
            shutter_angle=film.shutter_angle,
        )
