"""What every subcommand shares: the one-line argument parser, every argument type (the
validators live here and nowhere else), the frame-state options, and progress output."""

from __future__ import annotations

import argparse
import math
import re
import sys
from dataclasses import dataclass, field
from urllib.parse import parse_qs

from .sequence import DEFAULT_PIPELINE, PIPELINES, WARMUP_FRAMES
from .state import DEFAULT_FAR, DEFAULT_NEAR, DEFAULT_SPEED, SEED_LIMIT, FrameState

# Keys of the page's URL state (web/url-state.js writes the same ones).
STATE_KEYS = {"seed": "seed", "z": "z", "t": "time", "speed": "speed", "near": "near",
              "far": "far", "gx": "gaze_x", "gy": "gaze_y", "w": "width", "h": "height"}
# How the page draws (its pipeline, stages, fixed clock, pause): the CLI reproduces them.
PIPELINE_KEYS = frozenset({"pipeline", "prefilter", "taa", "blur", "fps", "frames", "paused"})
# The page's render scale changes only the page's framebuffer; the CLI accepts and ignores it.
PAGE_ONLY_KEYS = frozenset({"scale"})
# The stages the page switches (the H panel, the URL) and the setting each is.
STAGE_DEFINES = {"prefilter": "BP_PREFILTER", "taa": "BP_TAA", "blur": "BP_MOTION_BLUR"}


class OneLineParser(argparse.ArgumentParser):
    """argparse that reports a bad value as one line and exits 2."""

    def error(self, message):  # noqa: D401 - argparse API
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


# ---------------------------------------------------------------------------- argument types
def finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


def nonnegative_float(text: str) -> float:
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def positive_float(text: str) -> float:
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def unit_interval(text: str) -> float:
    """A number in [0, 1)."""
    value = finite_float(text)
    if not 0.0 <= value < 1.0:
        raise argparse.ArgumentTypeError(f"must be in [0, 1), got {text}")
    return value


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


def nonnegative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def int_in_range(low: int, high: int):
    """An argument type: an integer in low..high (both included)."""
    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be an integer in {low}..{high}, got {text}")
        return value
    convert.__name__ = f"integer in {low}..{high}"      # argparse names the type in its messages
    return convert


def float_above_up_to(low: float, high: float):
    """An argument type: a number in (low, high]."""
    def convert(text: str) -> float:
        value = finite_float(text)
        if not low < value <= high:
            raise argparse.ArgumentTypeError(f"must be in ({low:g}, {high:g}], got {text}")
        return value
    convert.__name__ = f"number in ({low:g}, {high:g}]"
    return convert


def seed_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer seed: {text!r}") from None
    if not 0 <= value < SEED_LIMIT:
        raise argparse.ArgumentTypeError(f"seed must be in 0..{SEED_LIMIT - 1}, got {text}")
    return value


def port_number(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a port number: {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"port must be in 0..65535 (0 picks a free one), got {text}")
    return value


def host_name(text: str) -> str:
    if not text.strip() or any(c.isspace() for c in text):
        raise argparse.ArgumentTypeError(f"not a host name or address: {text!r}")
    return text


def define_pair(text: str) -> tuple[str, object]:
    """NAME=VALUE for --define, checked against shaders/settings.glsl; NAME alone switches
    a setting on (NAME=1)."""
    from .settings import settings

    name, sep, raw = text.partition("=")
    name, raw = name.strip(), raw.strip()
    table = settings()
    if name not in table:
        raise argparse.ArgumentTypeError(f"unknown setting {name!r} (the settings are listed in "
                                         "shaders/settings.glsl)")
    if not sep:
        value = 1
    elif re.fullmatch(r"[+-]?\d+", raw):
        value = int(raw)
    else:
        try:
            value = finite_float(raw)
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentTypeError(f"{name}: {exc}") from None
    try:
        return name, table[name].check(value)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def url_flag(text: str) -> bool:
    """A URL switch as the page reads it: 1/true/empty on, 0/false off."""
    if text in ("1", "true", ""):
        return True
    if text in ("0", "false"):
        return False
    raise argparse.ArgumentTypeError(f"must be 0 or 1, got {text!r}")


def shutter_angle(text: str) -> float:
    """Degrees of the frame interval the shutter is open, in (0, 360]."""
    value = positive_float(text)
    if value > 360.0:
        raise argparse.ArgumentTypeError(f"must be in (0, 360] degrees, got {text}")
    return value


def clock_fps(text: str) -> float:
    value = positive_float(text)
    if value > 1000:
        raise argparse.ArgumentTypeError(f"must be in (0, 1000], got {text}")
    return value


def add_define_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--define", type=define_pair, action="append", default=[], metavar="NAME=VALUE",
                        help="override a setting of shaders/settings.glsl for this run (repeatable), e.g. "
                             "--define BP_MAX_STEPS=64 or --define BP_WALL_STEP_LOCAL_EDGE")


def defines_from_args(args) -> dict:
    return dict(args.define)


# ---------------------------------------------------------------------------- frame state
def add_state_arguments(parser: argparse.ArgumentParser, *, width=320, height=180, z=6.0,
                        speed=DEFAULT_SPEED, speed_note: str = "") -> None:
    group = parser.add_argument_group("frame state (the page's URL holds the same fields)")
    group.add_argument("--width", type=positive_int, default=width, help=f"pixels (default {width})")
    group.add_argument("--height", type=positive_int, default=height, help=f"pixels (default {height})")
    group.add_argument("--z", type=finite_float, default=z, help=f"camera travel coordinate, m (default {z})")
    group.add_argument("--time", type=nonnegative_float, default=0.0, help="wind clock, s (default 0)")
    group.add_argument("--seed", type=seed_int, default=1, help="cavern seed (default 1)")
    group.add_argument("--speed", type=nonnegative_float, default=speed,
                       help=f"flight speed, m/s (default {speed}{speed_note})")
    group.add_argument("--near", type=nonnegative_float, default=DEFAULT_NEAR,
                       help=f"near bloom distance d_near, m (default {DEFAULT_NEAR})")
    group.add_argument("--far", type=positive_float, default=DEFAULT_FAR,
                       help=f"far bud limit d_far, m (default {DEFAULT_FAR})")
    group.add_argument("--gaze", type=finite_float, nargs=2, default=(0.0, 0.0), metavar=("GX", "GY"),
                       help="look-ahead target offset along s and u, m (default 0 0)")
    group.add_argument("--state", metavar="QUERY",
                       help="a page URL or its query string (seed=..&z=..&t=..); its fields "
                            "override the options above")


def _parse_query(query: str) -> dict:
    if "?" in query:
        query = query.split("?", 1)[1]
    query = query.split("#", 1)[0]
    return parse_qs(query, keep_blank_values=True)


def _apply_state_query(values: dict, query: str) -> None:
    parsed = _parse_query(query)
    unknown = sorted(set(parsed) - set(STATE_KEYS) - PIPELINE_KEYS - PAGE_ONLY_KEYS)
    if unknown:
        raise ValueError(f"unknown state field(s) in --state: {', '.join(unknown)}")
    converters = {"seed": seed_int, "width": positive_int, "height": positive_int,
                  "time": nonnegative_float, "speed": nonnegative_float, "near": nonnegative_float,
                  "far": positive_float}
    for key, items in parsed.items():
        if key not in STATE_KEYS:
            continue
        field_name = STATE_KEYS[key]
        convert = converters.get(field_name, finite_float)
        try:
            values[field_name] = convert(items[-1])
        except argparse.ArgumentTypeError as exc:
            raise ValueError(f"--state field {key}: {exc}") from None


def state_from_args(args) -> FrameState:
    """The FrameState the options describe; raises ValueError with a one-line reason."""
    values = {"width": args.width, "height": args.height, "z": args.z, "time": args.time,
              "seed": args.seed, "speed": args.speed, "near": args.near, "far": args.far,
              "gaze_x": args.gaze[0], "gaze_y": args.gaze[1]}
    if args.state:
        _apply_state_query(values, args.state)
    gaze = (values.pop("gaze_x"), values.pop("gaze_y"))
    return FrameState(gaze=gaze, **values).validate()


# ---------------------------------------------------------------------------- pipeline
def add_pipeline_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("pipeline (the page's H panel and URL hold the same)")
    group.add_argument("--pipeline", choices=PIPELINES, default=DEFAULT_PIPELINE,
                       help=f"raw: one sample per pixel at the frame instant; temporal: with temporal accumulation "
                            f"and motion blur (default {DEFAULT_PIPELINE}, what the page shows)")
    group.add_argument("--prefilter", action=argparse.BooleanOptionalAction, default=True,
                       help="fade detail finer than a pixel to its mean (default on)")
    group.add_argument("--taa", action=argparse.BooleanOptionalAction, default=True,
                       help="temporal pipeline: temporal accumulation (default on)")
    group.add_argument("--motion-blur", action=argparse.BooleanOptionalAction, default=True,
                       help="temporal pipeline: motion blur over the shutter (default on)")
    group.add_argument("--warmup", type=nonnegative_int, default=WARMUP_FRAMES,
                       help=f"temporal: frames of flight on the fixed clock before a single frame or a measured "
                            f"sequence, so the history is what a flying page has (default {WARMUP_FRAMES})")
    add_define_argument(parser)


@dataclass
class PipelineChoice:
    pipeline: str
    defines: dict
    fps: float | None = None          # the URL's fixed clock
    frames: int | None = None         # the URL's frame count
    still: bool = False               # the URL's pause: a held camera accumulates
    stages: dict = field(default_factory=dict)


def pipeline_from_args(args) -> PipelineChoice:
    """The pipeline, its stages as defines, and the page's clock fields, from the options
    and a --state URL (whose fields win, as for the frame state)."""
    stages = {"prefilter": args.prefilter, "taa": args.taa, "blur": args.motion_blur}
    choice = PipelineChoice(args.pipeline, {}, stages=stages)
    if getattr(args, "state", None):
        converters = {"pipeline": None, "fps": clock_fps, "frames": positive_int, "paused": url_flag,
                      "prefilter": url_flag, "taa": url_flag, "blur": url_flag}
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


def progress(iterable, total: int, desc: str, *, unit: str = "it", piped_lines: bool = False):
    """A progress bar on a terminal, silent when stdout is parsed; with piped_lines, a line
    per 10% on stderr instead when stderr is not a terminal (for long jobs run from scripts)."""
    from tqdm import tqdm

    if not sys.stderr.isatty() and piped_lines:
        return _progress_lines(iterable, total, desc, unit)
    return tqdm(iterable, total=total, desc=desc, unit=unit, disable=not sys.stderr.isatty(), leave=False)


def _progress_lines(iterable, total: int, desc: str, unit: str):
    import time

    start = time.monotonic()
    reported = 0                                   # tenths already reported
    for done, item in enumerate(iterable, 1):
        yield item
        tenths = done * 10 // max(total, 1)
        if tenths > reported:
            reported = tenths
            elapsed = time.monotonic() - start
            rate = done / elapsed if elapsed > 0 else float("inf")
            eta = (total - done) / rate if rate > 0 else 0.0
            sys.stderr.write(f"{desc}: {done * 100 // total:3d}% ({done}/{total} {unit}s, "
                             f"{rate:.2f} {unit}/s, ETA {_clock(eta)})\n")
            sys.stderr.flush()


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"
