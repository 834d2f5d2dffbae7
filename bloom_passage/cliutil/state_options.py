"""The frame state's option group (the fields the page's URL holds) and --state, a page URL
whose fields override the options; state_from_args builds the FrameState."""

from __future__ import annotations

import argparse
import math

from ..manifest import stage_defines
from ..query import checked_query
from ..state import DEFAULT_FAR, DEFAULT_NEAR, DEFAULT_SPEED, GAZE_LIMIT, TIME_LIMIT, Z_LIMIT, FrameState
from .option_types import (
    finite_float,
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
    one view convention of the commands that measure several (args.z is then a list)."""
    group = parser.add_argument_group("frame state (the page's URL holds the same fields)")
    group.add_argument("--width", type=positive_int, default=width, help=f"pixels (default {width})")
    group.add_argument("--height", type=positive_int, default=height, help=f"pixels (default {height})")
    if views:
        group.add_argument(
            "--z",
            type=travel_coordinate,
            nargs="+",
            default=[z],
            metavar="Z",
            help=f"camera travel coordinate(s), m, {-Z_LIMIT:g}..{Z_LIMIT:g}; several: measure at each (default {z})",
        )
    else:
        group.add_argument(
            "--z",
            type=travel_coordinate,
            default=z,
            help=f"camera travel coordinate, m, {-Z_LIMIT:g}..{Z_LIMIT:g} (default {z})",
        )
    group.add_argument("--time", type=wind_clock, default=0.0, help=f"wind clock, s, 0..{TIME_LIMIT:g} (default 0)")
    group.add_argument("--seed", type=seed_int, default=1, help="cavern seed (default 1)")
    group.add_argument(
        "--speed", type=nonnegative_float, default=speed, help=f"flight speed, m/s (default {speed}{speed_note})"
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
        "speed": nonnegative_float,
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
