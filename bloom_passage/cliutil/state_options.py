"""The frame state's option group (the fields the page's URL holds) and --state, a page URL
whose fields override the options; its place in the cavern alone (--seed, --z, --time) for
the commands that probe points; state_from_args builds the FrameState."""

from __future__ import annotations

import argparse
import math

from ..manifest import stage_defines
from ..query import checked_query
from ..state import DEFAULT_FAR, DEFAULT_NEAR, DEFAULT_SPEED, GAZE_LIMIT, SPEED_LIMIT, TIME_LIMIT, Z_LIMIT, FrameState
from .option_types import (
    finite_float,
    flight_speed,
    gaze_offset,
    nonnegative_float,
    positive_float,
    positive_int,
    seed_int,
    travel_coordinate,
    wind_clock,
)

# Keys of the page's URL state (web/url-state.js writes the same ones).
STATE_KEYS = {
    "seed": "seed",
    "z": "z",
    "t": "time",
    "speed": "speed",
    "near": "near",
    "far": "far",
    "gx": "gaze_x",
    "gy": "gaze_y",
    "w": "width",
    "h": "height",
}
# How the page draws (its pipeline, stages, fixed clock, pause, render scale): the CLI
# reproduces them.
PIPELINE_KEYS = frozenset({"pipeline", *stage_defines(), "fps", "frames", "paused", "scale"})
# Fields only the page uses, which the CLI accepts and ignores: none now.
PAGE_ONLY_KEYS = frozenset()


def _add_z(group, default, several: bool, note: str = "") -> None:
    if several:  # the one view convention of the commands that measure several (args.z a list)
        default = list(default) if isinstance(default, (list, tuple)) else [default]
        group.add_argument(
            "--z",
            type=travel_coordinate,
            nargs="+",
            default=default,
            metavar="Z",
            help=f"camera travel coordinate(s), m, {-Z_LIMIT:g}..{Z_LIMIT:g}{note}; several: measure at each "
            f"(default {' '.join(f'{z:g}' for z in default)})",
        )
    else:
        group.add_argument(
            "--z",
            type=travel_coordinate,
            default=default,
            help=f"camera travel coordinate, m, {-Z_LIMIT:g}..{Z_LIMIT:g}{note} (default {default:g})",
        )


def _add_seed(group, several: bool, note: str = "") -> None:
    if several:
        group.add_argument(
            "--seed",
            type=seed_int,
            nargs="+",
            default=[1],
            help=f"cavern seed(s){note}; several: measure at each (default 1)",
        )
    else:
        group.add_argument("--seed", type=seed_int, default=1, help=f"cavern seed{note} (default 1)")


def _add_time(group) -> None:
    group.add_argument("--time", type=wind_clock, default=0.0, help=f"wind clock, s, 0..{TIME_LIMIT:g} (default 0)")


def add_place_arguments(
    parser: argparse.ArgumentParser,
    *,
    z=6.0,
    several: bool = False,
    time: bool = True,
    seed_note: str = "",
    z_note: str = "",
) -> None:
    """The frame state's place in the cavern alone, for the commands that probe points rather
    than render frames: --seed, --z and (time=True) --time, declared as the frame state's
    options are. several=True: --seed and --z take one or more values (lists)."""
    group = parser.add_argument_group("where in the cavern (the frame state's seed, z and wind clock)")
    _add_seed(group, several, seed_note)
    _add_z(group, z, several, z_note)
    if time:
        _add_time(group)


def add_state_arguments(
    parser: argparse.ArgumentParser,
    *,
    width=320,
    height=180,
    z=6.0,
    speed=DEFAULT_SPEED,
    speed_note: str = "",
    views: bool = False,
) -> None:
    """The frame state's options. views=True: --z takes one or more camera positions, the
    one view convention of the commands that measure several (args.z is then a list; z may
    then be a list of defaults)."""
    group = parser.add_argument_group("frame state (the page's URL holds the same fields)")
    group.add_argument("--width", type=positive_int, default=width, help=f"pixels (default {width})")
    group.add_argument("--height", type=positive_int, default=height, help=f"pixels (default {height})")
    _add_z(group, z, views)
    _add_time(group)
    _add_seed(group, False)
    group.add_argument(
        "--speed",
        type=flight_speed,
        default=speed,
        help=f"flight speed, m/s, 0..{SPEED_LIMIT:g} (default {speed}{speed_note})",
    )
    group.add_argument(
        "--near",
        type=nonnegative_float,
        default=DEFAULT_NEAR,
        help=f"near bloom distance d_near, m (default {DEFAULT_NEAR})",
    )
    group.add_argument(
        "--far", type=positive_float, default=DEFAULT_FAR, help=f"far bud limit d_far, m (default {DEFAULT_FAR})"
    )
    group.add_argument(
        "--gaze",
        type=gaze_offset,
        nargs=2,
        default=(0.0, 0.0),
        metavar=("GX", "GY"),
        help=f"look-ahead target offset along s and u, m, at most {GAZE_LIMIT:g} m long (default 0 0)",
    )
    group.add_argument(
        "--state",
        metavar="QUERY",
        help="a page URL or its query string (seed=..&z=..&t=..); its fields override the options above",
    )


def _parse_query(query: str) -> dict:
    """--state's fields as texts the URL grammar accepted (query.py; the page reads the same)."""
    return {key: [text] for key, text in checked_query(query).texts.items()}


def _apply_state_query(values: dict, query: str) -> None:
    parsed = _parse_query(query)
    unknown = sorted(set(parsed) - set(STATE_KEYS) - PIPELINE_KEYS - PAGE_ONLY_KEYS)
    if unknown:
        raise ValueError(f"unknown state field(s) in --state: {', '.join(unknown)}")
    converters = {
        "seed": seed_int,
        "width": positive_int,
        "height": positive_int,
        "z": travel_coordinate,
        "time": wind_clock,
        "speed": flight_speed,
        "near": nonnegative_float,
        "far": positive_float,
        "gaze_x": gaze_offset,
        "gaze_y": gaze_offset,
    }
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
    values = {
        "width": args.width,
        "height": args.height,
        "z": args.z[0] if isinstance(args.z, list) else args.z,
        "time": args.time,
        "seed": args.seed,
        "speed": args.speed,
        "near": args.near,
        "far": args.far,
        "gaze_x": args.gaze[0],
        "gaze_y": args.gaze[1],
    }
    if args.state:
        _apply_state_query(values, args.state)
    gaze = (values.pop("gaze_x"), values.pop("gaze_y"))
    if math.hypot(*gaze) > GAZE_LIMIT:
        raise ValueError(
            f"--gaze GX GY (gx, gy in --state): the look-ahead target may be at most "
            f"{GAZE_LIMIT:g} m off the path (the page's drag limit), got {math.hypot(*gaze):g} m long"
        )
    return FrameState(gaze=gaze, **values).validate()
