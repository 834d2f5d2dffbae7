"""The option groups of how a frame is drawn: the pipeline and its stages (the page's H
panel), --warmup and --define; the film (sequence.film_settings builds it); refuse_with_film
for options that do not apply; pipeline_from_args, which also reads a --state URL's fields."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field

from ..manifest import stage_defines
from ..sequence import (
    DEFAULT_PIPELINE,
    FILM_INSTANTS,
    FILM_SHUTTER_ANGLE,
    FILM_SUPERSAMPLE,
    INSTANTS_RANGE,
    PIPELINES,
    SUPERSAMPLE_RANGE,
    WARMUP_FRAMES,
    FilmSettings,
    film_settings,
)
from ..state import FrameState
from .option_types import clock_fps, define_pair, int_in, nonnegative_int, positive_int, shutter_angle, url_flag
from .state_options import PIPELINE_KEYS, _parse_query

# The stages the page switches (the H panel, the URL) and the setting each is (the manifest's).
STAGE_DEFINES = stage_defines()


def add_define_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--define",
        type=define_pair,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a setting of shaders/settings.glsl for this run (repeatable), e.g. "
        "--define BP_MAX_STEPS=64 or --define BP_WALL_STEP_LOCAL_EDGE",
    )


def defines_from_args(args) -> dict:
    return dict(args.define)


def add_pipeline_arguments(parser: argparse.ArgumentParser, *, warmup: bool = True) -> None:
    """The pipeline and its stages (the page's H panel), --warmup (warmup=False: the command
    starts its sequences with an empty history, as the page does) and --define. Every option
    is unset (None) unless given, so a command can refuse one that does not apply
    (refuse_with_film); pipeline_from_args gives the defaults."""
    group = parser.add_argument_group("pipeline (the page's H panel and URL hold the same)")
    group.add_argument(
        "--pipeline",
        choices=PIPELINES,
        help=f"raw: one sample per pixel at the frame instant; temporal: with temporal accumulation "
        f"and motion blur (default {DEFAULT_PIPELINE}, what the page shows)",
    )
    group.add_argument(
        "--prefilter",
        action=argparse.BooleanOptionalAction,
        help="fade detail finer than a pixel to its mean (default on)",
    )
    group.add_argument(
        "--taa", action=argparse.BooleanOptionalAction, help="temporal pipeline: temporal accumulation (default on)"
    )
    group.add_argument(
        "--motion-blur",
        action=argparse.BooleanOptionalAction,
        help="temporal pipeline: motion blur over the shutter (default on)",
    )
    if warmup:
        group.add_argument(
            "--warmup",
            type=nonnegative_int,
            help=f"temporal: frames of flight on the fixed clock before a single frame or a measured "
            f"sequence, so the history is what a flying page has (default {WARMUP_FRAMES})",
        )
    add_define_argument(parser)


PIPELINE_OPTIONS = (
    ("--pipeline", "pipeline"),
    ("--prefilter/--no-prefilter", "prefilter"),
    ("--taa/--no-taa", "taa"),
    ("--motion-blur/--no-motion-blur", "motion_blur"),
    ("--warmup", "warmup"),
)
FILM_OPTIONS = (("--instants", "instants"), ("--supersample", "supersample"), ("--shutter-angle", "shutter_angle"))


def warmup_from_args(args) -> int:
    value = getattr(args, "warmup", None)
    return WARMUP_FRAMES if value is None else value


def add_film_arguments(parser: argparse.ArgumentParser, *, switch: bool = True, title: str | None = None) -> None:
    """The film's options, for every command that renders the film (switch: with --film to
    ask for it; temporal always renders it). Unset unless given: film_from_args gives the
    defaults, and refuse_with_film refuses them without --film."""
    group = parser.add_argument_group(
        title
        or "film: the offline reference (each frame integrates its interval, "
        "supersampled; slow: instants x supersample^2 renders a frame)"
    )
    if switch:
        group.add_argument(
            "--film",
            action="store_true",
            help="render the film instead of a pipeline: the raw march (no prefilter) integrated "
            "over the shutter and supersampled",
        )
    group.add_argument(
        "--instants",
        type=int_in(*INSTANTS_RANGE),
        help=f"stratified instants per frame interval, {INSTANTS_RANGE[0]}..{INSTANTS_RANGE[1]} "
        f"(default {FILM_INSTANTS})",
    )
    group.add_argument(
        "--supersample",
        type=int_in(*SUPERSAMPLE_RANGE),
        help=f"S x S samples per pixel, {SUPERSAMPLE_RANGE[0]}..{SUPERSAMPLE_RANGE[1]}, moved within "
        f"their cells by each instant's own offset, box-filtered (default {FILM_SUPERSAMPLE})",
    )
    group.add_argument(
        "--shutter-angle",
        type=shutter_angle,
        help=f"open part of the frame interval, degrees, (0, 360], centred on the frame "
        f"(default {FILM_SHUTTER_ANGLE:g})",
    )


def film_from_args(args, state: FrameState | None = None) -> FilmSettings:
    """The film's settings (sequence.film_settings, the one builder) from the options and
    --define; checked against the state's size when given."""
    film = film_settings(args.instants, args.supersample, args.shutter_angle, defines_from_args(args))
    return film.check_size(state) if state is not None else film


def refuse_with_film(args) -> None:
    """ValueError for options that do not apply: the pipeline's with --film (the film is the
    raw march integrated, with no prefilter and no temporal stages), the film's without it."""
    given = lambda name: getattr(args, name, None) is not None  # noqa: E731
    if args.film:
        for option, name in PIPELINE_OPTIONS:
            if given(name):
                raise ValueError(
                    f"{option} and --film exclude each other: the film is the raw march without "
                    "the prefilter, integrated over the shutter (drop one of them)"
                )
    else:
        for option, name in FILM_OPTIONS:
            if given(name):
                raise ValueError(f"{option} belongs to --film (the offline reference); add --film or drop it")


@dataclass
class PipelineChoice:
    pipeline: str
    defines: dict
    fps: float | None = None  # the URL's fixed clock
    frames: int | None = None  # the URL's frame count
    still: bool = False  # the URL's pause: a held camera accumulates
    stages: dict = field(default_factory=dict)
    scale: float = 1.0  # the URL's render scale (sequence.render_flight: temporal upsampling, or raw scaled up)


def pipeline_from_args(args) -> PipelineChoice:
    """The pipeline, its stages as defines, and the page's clock fields, from the options
    and a --state URL (whose fields win, as for the frame state)."""
    stages = {
        "prefilter": args.prefilter is not False,
        "taa": args.taa is not False,
        "blur": args.motion_blur is not False,
    }
    choice = PipelineChoice(args.pipeline or DEFAULT_PIPELINE, {}, stages=stages)
    if getattr(args, "state", None):
        converters = {
            "pipeline": None,
            "fps": clock_fps,
            "frames": positive_int,
            "paused": url_flag,
            "scale": float,  # the URL grammar has checked its range (query.py)
            **{stage: url_flag for stage in STAGE_DEFINES},
        }
        for key, items in _parse_query(args.state).items():
            if key not in PIPELINE_KEYS:
                continue
            text = items[-1].strip()
            if key == "pipeline":
                if text not in PIPELINES:
                    raise ValueError(f"--state field pipeline: must be one of {', '.join(PIPELINES)}, got {text!r}")
                choice.pipeline = text
                continue
            try:
                value = converters[key](text)
            except argparse.ArgumentTypeError as exc:
                raise ValueError(f"--state field {key}: {exc}") from None
            if key in stages:
                stages[key] = value
            elif key == "paused":
                choice.still = value
            else:
                setattr(choice, key, value)
    choice.defines = {STAGE_DEFINES[stage]: int(on) for stage, on in stages.items()}
    choice.defines.update(defines_from_args(args))
    return choice
