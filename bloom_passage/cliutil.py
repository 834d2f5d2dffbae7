"""What every subcommand shares: the one-line argument parser; the argument types (the
frame state's ranges are state.py's, asked through state.range_error); the output-path
checks, made before any work; and the shared option groups, each declared once: the frame
state, the pipeline and its stages, the film (sequence.film_settings builds it) and --define."""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from .query import checked_query
from .sequence import (DEFAULT_PIPELINE, FILM_INSTANTS, FILM_SHUTTER_ANGLE, FILM_SUPERSAMPLE, INSTANTS_RANGE,
                       PIPELINES, SUPERSAMPLE_RANGE, WARMUP_FRAMES, FilmSettings, film_settings)
from .manifest import stage_defines
from .settings import settings
from .state import (DEFAULT_FAR, DEFAULT_NEAR, DEFAULT_SPEED, GAZE_LIMIT, TIME_LIMIT, Z_LIMIT, FrameState,
                    range_error)

# Keys of the page's URL state (web/url-state.js writes the same ones).
STATE_KEYS = {"seed": "seed", "z": "z", "t": "time", "speed": "speed", "near": "near",
              "far": "far", "gx": "gaze_x", "gy": "gaze_y", "w": "width", "h": "height"}
# The stages the page switches (the H panel, the URL) and the setting each is (the manifest's).
STAGE_DEFINES = stage_defines()
# How the page draws (its pipeline, stages, fixed clock, pause): the CLI reproduces them.
PIPELINE_KEYS = frozenset({"pipeline", *STAGE_DEFINES, "fps", "frames", "paused"})
# The page's render scale changes only the page's framebuffer; the CLI accepts and ignores it.
PAGE_ONLY_KEYS = frozenset({"scale"})


# A command-line word that is a number, negative ones included: argparse's own pattern
# (-1, -.5) takes `-1e5`, `-inf` and `-nan` for options ("expected one argument"), so they
# never reached the value checks.
_NUMBER_WORD = re.compile(r"^-(?:(?:\d+\.?\d*|\.\d+)(?:e[+-]?\d+)?|inf(?:inity)?|nan)$", re.IGNORECASE)


class OneLineParser(argparse.ArgumentParser):
    """argparse that reports a bad value as one line and exits 2, and reads every negative
    number (-1e5, -inf, -nan) as a value for the option before it."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NUMBER_WORD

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


def travel_coordinate(text: str) -> float:
    """Camera z, m, in the range float32 renders correctly (state.Z_LIMIT)."""
    value = finite_float(text)
    if (error := range_error("z", value, text)) is not None:
        raise argparse.ArgumentTypeError(error)
    return value


def wind_clock(text: str) -> float:
    """Wind clock, s, in 0..state.TIME_LIMIT."""
    value = finite_float(text)
    if (error := range_error("time", value, text)) is not None:
        raise argparse.ArgumentTypeError(error)
    return value


def gaze_offset(text: str) -> float:
    """One component of the gaze, m; the pair's length is checked with the state."""
    value = finite_float(text)
    if (error := range_error("gaze", value, text)) is not None:
        raise argparse.ArgumentTypeError(error)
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


def int_in(low: int, high: int, reason: str = ""):
    """An argument type for an integer in low..high (reason: why the bounds, for the message)."""
    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be in {low}..{high}{f' ({reason})' if reason else ''}, got {text}")
        return value

    convert.__name__ = "integer"
    return convert


def seed_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer seed: {text!r}") from None
    if (error := range_error("seed", value, text)) is not None:
        raise argparse.ArgumentTypeError(f"seed {error}")
    return value


def port_number(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a port number: {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"port must be in 0..65535 (0 picks a free one), got {text}")
    return value


def setting_value(name: str):
    """An argument type for one setting of shaders/settings.glsl, with its range there."""
    def convert(text: str):
        raw = text.strip()
        value = int(raw) if re.fullmatch(r"[+-]?\d+", raw) else finite_float(raw)
        try:
            return settings()[name].check(value)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = name
    return convert


def host_name(text: str) -> str:
    if not text.strip() or any(c.isspace() for c in text):
        raise argparse.ArgumentTypeError(f"not a host name or address: {text!r}")
    return text


def define_pair(text: str) -> tuple[str, object]:
    """NAME=VALUE for --define, checked against shaders/settings.glsl; NAME alone switches
    a setting on (NAME=1)."""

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
    value = finite_float(text)
    if not 0.0 < value <= 360.0:
        raise argparse.ArgumentTypeError(f"must be in (0, 360] degrees, got {text}")
    return value


def clock_fps(text: str) -> float:
    value = positive_float(text)
    if value > 1000:
        raise argparse.ArgumentTypeError(f"must be in (0, 1000], got {text}")
    return value


# ---------------------------------------------------------------------------- output paths
def _check_can_create_in(folder: Path) -> None:
    """The nearest existing folder at or above `folder` is a folder we can write in (tried
    with a temporary file that is removed at once), so the path can be made after the work."""
    existing = folder
    while not existing.exists():
        if existing.is_symlink():
            raise argparse.ArgumentTypeError(f"{existing} is a broken symbolic link")
        if existing.parent == existing:                   # "." or "/" gone: the working folder was removed
            raise argparse.ArgumentTypeError(f"{existing} does not exist")
        existing = existing.parent
    if not existing.is_dir():
        raise argparse.ArgumentTypeError(f"{existing} is a file, not a folder")
    try:
        handle, name = tempfile.mkstemp(dir=existing, prefix=".bloom-passage-check-")
    except OSError as exc:
        raise argparse.ArgumentTypeError(f"cannot write in {existing} ({exc.strerror or exc})") from None
    os.close(handle)
    os.unlink(name)


def _output_file(text: str, suffix: str | None, kind: str) -> str:
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path")
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a folder; give a file name")
    if suffix is not None and path.suffix.lower() != suffix:
        raise argparse.ArgumentTypeError(f"{kind} is written as {suffix[1:].upper()} only: give a file name "
                                         f"ending in {suffix}, got {text!r}")
    _check_can_create_in(path.parent if str(path.parent) else Path("."))
    if path.exists() and not os.access(path, os.W_OK):
        raise argparse.ArgumentTypeError(f"{text} exists and cannot be overwritten")
    return text


def png_path(text: str) -> str:
    """An image output: PNG only (the name must end in .png), writable before any work starts."""
    return _output_file(text, ".png", "the image")


def output_file(text: str) -> str:
    """An output file of any kind (the command checks the extension), writable before any work starts."""
    return _output_file(text, None, "the file")


def json_path(text: str) -> str:
    """A JSON output (any name), writable before any work starts."""
    return _output_file(text, None, "JSON")


def output_folder(text: str) -> str:
    """A folder for outputs: an existing folder, or one that can be made (it is made only
    when the first file is written)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path")
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a file, not a folder")
    _check_can_create_in(path)
    return text


def add_define_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--define", type=define_pair, action="append", default=[], metavar="NAME=VALUE",
                        help="override a setting of shaders/settings.glsl for this run (repeatable), e.g. "
                             "--define BP_MAX_STEPS=64 or --define BP_WALL_STEP_LOCAL_EDGE")


def defines_from_args(args) -> dict:
    return dict(args.define)


# ---------------------------------------------------------------------------- frame state
def add_state_arguments(parser: argparse.ArgumentParser, *, width=320, height=180, z=6.0,
                        speed=DEFAULT_SPEED, speed_note: str = "", views: bool = False) -> None:
    """The frame state's options. views=True: --z takes one or more camera positions, the
    one view convention of the commands that measure several (args.z is then a list)."""
    group = parser.add_argument_group("frame state (the page's URL holds the same fields)")
    group.add_argument("--width", type=positive_int, default=width, help=f"pixels (default {width})")
    group.add_argument("--height", type=positive_int, default=height, help=f"pixels (default {height})")
    if views:
        group.add_argument("--z", type=travel_coordinate, nargs="+", default=[z], metavar="Z",
                           help=f"camera travel coordinate(s), m, {-Z_LIMIT:g}..{Z_LIMIT:g}; several: measure "
                                f"at each (default {z})")
    else:
        group.add_argument("--z", type=travel_coordinate, default=z,
                           help=f"camera travel coordinate, m, {-Z_LIMIT:g}..{Z_LIMIT:g} (default {z})")
    group.add_argument("--time", type=wind_clock, default=0.0, help=f"wind clock, s, 0..{TIME_LIMIT:g} (default 0)")
    group.add_argument("--seed", type=seed_int, default=1, help="cavern seed (default 1)")
    group.add_argument("--speed", type=nonnegative_float, default=speed,
                       help=f"flight speed, m/s (default {speed}{speed_note})")
    group.add_argument("--near", type=nonnegative_float, default=DEFAULT_NEAR,
                       help=f"near bloom distance d_near, m (default {DEFAULT_NEAR})")
    group.add_argument("--far", type=positive_float, default=DEFAULT_FAR,
                       help=f"far bud limit d_far, m (default {DEFAULT_FAR})")
    group.add_argument("--gaze", type=gaze_offset, nargs=2, default=(0.0, 0.0), metavar=("GX", "GY"),
                       help=f"look-ahead target offset along s and u, m, at most {GAZE_LIMIT:g} m long (default 0 0)")
    group.add_argument("--state", metavar="QUERY",
                       help="a page URL or its query string (seed=..&z=..&t=..); its fields "
                            "override the options above")


def _parse_query(query: str) -> dict:
    """--state's fields as texts the URL grammar accepted (query.py; the page reads the same)."""
    return {key: [text] for key, text in checked_query(query).texts.items()}


def _apply_state_query(values: dict, query: str) -> None:
    parsed = _parse_query(query)
    unknown = sorted(set(parsed) - set(STATE_KEYS) - PIPELINE_KEYS - PAGE_ONLY_KEYS)
    if unknown:
        raise ValueError(f"unknown state field(s) in --state: {', '.join(unknown)}")
    converters = {"seed": seed_int, "width": positive_int, "height": positive_int, "z": travel_coordinate,
                  "time": wind_clock, "speed": nonnegative_float, "near": nonnegative_float,
                  "far": positive_float, "gaze_x": gaze_offset, "gaze_y": gaze_offset}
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
    values = {"width": args.width, "height": args.height, "z": args.z[0] if isinstance(args.z, list) else args.z,
              "time": args.time,
              "seed": args.seed, "speed": args.speed, "near": args.near, "far": args.far,
              "gaze_x": args.gaze[0], "gaze_y": args.gaze[1]}
    if args.state:
        _apply_state_query(values, args.state)
    gaze = (values.pop("gaze_x"), values.pop("gaze_y"))
    if math.hypot(*gaze) > GAZE_LIMIT:
        raise ValueError(f"--gaze GX GY (gx, gy in --state): the look-ahead target may be at most "
                         f"{GAZE_LIMIT:g} m off the path (the page's drag limit), got {math.hypot(*gaze):g} m long")
    return FrameState(gaze=gaze, **values).validate()


# ---------------------------------------------------------------------------- pipeline
def add_pipeline_arguments(parser: argparse.ArgumentParser, *, warmup: bool = True) -> None:
    """The pipeline and its stages (the page's H panel), --warmup (warmup=False: the command
    starts its sequences with an empty history, as the page does) and --define. Every option
    is unset (None) unless given, so a command can refuse one that does not apply
    (refuse_with_film); pipeline_from_args gives the defaults."""
    group = parser.add_argument_group("pipeline (the page's H panel and URL hold the same)")
    group.add_argument("--pipeline", choices=PIPELINES,
                       help=f"raw: one sample per pixel at the frame instant; temporal: with temporal accumulation "
                            f"and motion blur (default {DEFAULT_PIPELINE}, what the page shows)")
    group.add_argument("--prefilter", action=argparse.BooleanOptionalAction,
                       help="fade detail finer than a pixel to its mean (default on)")
    group.add_argument("--taa", action=argparse.BooleanOptionalAction,
                       help="temporal pipeline: temporal accumulation (default on)")
    group.add_argument("--motion-blur", action=argparse.BooleanOptionalAction,
                       help="temporal pipeline: motion blur over the shutter (default on)")
    if warmup:
        group.add_argument("--warmup", type=nonnegative_int,
                           help=f"temporal: frames of flight on the fixed clock before a single frame or a measured "
                                f"sequence, so the history is what a flying page has (default {WARMUP_FRAMES})")
    add_define_argument(parser)


PIPELINE_OPTIONS = (("--pipeline", "pipeline"), ("--prefilter/--no-prefilter", "prefilter"),
                    ("--taa/--no-taa", "taa"), ("--motion-blur/--no-motion-blur", "motion_blur"),
                    ("--warmup", "warmup"))
FILM_OPTIONS = (("--instants", "instants"), ("--supersample", "supersample"), ("--shutter-angle", "shutter_angle"))


def warmup_from_args(args) -> int:
    value = getattr(args, "warmup", None)
    return WARMUP_FRAMES if value is None else value


def add_film_arguments(parser: argparse.ArgumentParser, *, switch: bool = True, title: str | None = None) -> None:
    """The film's options, for every command that renders the film (switch: with --film to
    ask for it; temporal always renders it). Unset unless given: film_from_args gives the
    defaults, and refuse_with_film refuses them without --film."""
    group = parser.add_argument_group(title or "film: the offline reference (each frame integrates its interval, "
                                               "supersampled; slow: instants x supersample^2 renders a frame)")
    if switch:
        group.add_argument("--film", action="store_true",
                           help="render the film instead of a pipeline: the raw march (no prefilter) integrated "
                                "over the shutter and supersampled")
    group.add_argument("--instants", type=int_in(*INSTANTS_RANGE),
                       help=f"stratified instants per frame interval, {INSTANTS_RANGE[0]}..{INSTANTS_RANGE[1]} "
                            f"(default {FILM_INSTANTS})")
    group.add_argument("--supersample", type=int_in(*SUPERSAMPLE_RANGE),
                       help=f"S x S samples per pixel, {SUPERSAMPLE_RANGE[0]}..{SUPERSAMPLE_RANGE[1]}, moved within "
                            f"their cells by each instant's own offset, box-filtered (default {FILM_SUPERSAMPLE})")
    group.add_argument("--shutter-angle", type=shutter_angle,
                       help=f"open part of the frame interval, degrees, (0, 360], centred on the frame "
                            f"(default {FILM_SHUTTER_ANGLE:g})")


def film_from_args(args, state: FrameState | None = None) -> FilmSettings:
    """The film's settings (sequence.film_settings, the one builder) from the options and
    --define; checked against the state's size when given."""
    film = film_settings(args.instants, args.supersample, args.shutter_angle, defines_from_args(args))
    return film.check_size(state) if state is not None else film


def refuse_with_film(args) -> None:
    """ValueError for options that do not apply: the pipeline's with --film (the film is the
    raw march integrated, with no prefilter and no temporal stages), the film's without it."""
    given = lambda name: getattr(args, name, None) is not None     # noqa: E731
    if args.film:
        for option, name in PIPELINE_OPTIONS:
            if given(name):
                raise ValueError(f"{option} and --film exclude each other: the film is the raw march without "
                                 "the prefilter, integrated over the shutter (drop one of them)")
    else:
        for option, name in FILM_OPTIONS:
            if given(name):
                raise ValueError(f"{option} belongs to --film (the offline reference); add --film or drop it")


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
    stages = {"prefilter": args.prefilter is not False, "taa": args.taa is not False,
              "blur": args.motion_blur is not False}
    choice = PipelineChoice(args.pipeline or DEFAULT_PIPELINE, {}, stages=stages)
    if getattr(args, "state", None):
        converters = {"pipeline": None, "fps": clock_fps, "frames": positive_int, "paused": url_flag,
                      **{stage: url_flag for stage in STAGE_DEFINES}}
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


# ---------------------------------------------------------------------------- cluster (parallel.py)
_RAY_ADDRESS = re.compile(r"^(?:ray://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.-]*[A-Za-z0-9])?):(\d{1,5})$")


def ray_address(text: str) -> str:
    """--ray: `auto`, or a Ray cluster's HOST:PORT (ray://HOST:PORT for Ray Client); Ray must
    be installed (the optional extra)."""
    from .parallel import RAY_EXTRA, ray_installed

    match = _RAY_ADDRESS.fullmatch(text)
    if text != "auto" and not (match and 1 <= int(match.group(1)) <= 65535):
        raise argparse.ArgumentTypeError(f"must be auto or a Ray cluster's HOST:PORT (port 1..65535; "
                                         f"ray://HOST:PORT for Ray Client), got {text!r}")
    if not ray_installed():
        raise argparse.ArgumentTypeError(f"needs Ray, which is not installed: {RAY_EXTRA}")
    return text


def add_cluster_arguments(parser: argparse.ArgumentParser, work: str = "frames") -> None:
    group = parser.add_argument_group("cluster: the work as Ray tasks (the optional extra, docs/cluster.md)")
    group.add_argument("--ray", type=ray_address, metavar="auto|ADDRESS",
                       help=f"render the {work} on Ray: auto joins the cluster this machine belongs to (or starts "
                            "a local one for the run); ADDRESS is a cluster's HOST:PORT")
    group.add_argument("--workers", type=positive_int, metavar="N",
                       help="with --ray: how many workers (Ray actors, one EGL context each; default one per GPU "
                            "of the cluster, else one per node)")


def backend_from_args(args):
    """The backend the options ask for (parallel.backend): in-process without --ray."""
    from .parallel import backend

    return backend(getattr(args, "ray", None), getattr(args, "workers", None))


def add_verbose_argument(parser: argparse.ArgumentParser, help_text: str | None = None) -> None:
    parser.add_argument("--verbose", action="store_true",
                        help=help_text or "on an error, print the Python traceback too")
