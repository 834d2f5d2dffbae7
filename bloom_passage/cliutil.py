"""Argument types and the frame-state options shared by every subcommand."""

from __future__ import annotations

import argparse
import math
import sys
from urllib.parse import parse_qs

from .renderer import DEFAULT_FAR, DEFAULT_NEAR, DEFAULT_SPEED, FrameState

# Keys of the page's URL state (web/url-state.js writes the same ones).
STATE_KEYS = {"seed": "seed", "z": "z", "t": "time", "speed": "speed", "near": "near",
              "far": "far", "gx": "gaze_x", "gy": "gaze_y", "w": "width", "h": "height"}
# Keys only the page uses (start paused; fix the render scale); a page URL pasted into
# --state keeps them, and they do not change a still frame, so the CLI accepts and ignores them.
PAGE_ONLY_KEYS = frozenset({"paused", "scale"})


class OneLineParser(argparse.ArgumentParser):
    """argparse that reports a bad value as one line and exits 2."""

    def error(self, message):  # noqa: D401 - argparse API
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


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


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


def seed_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer seed: {text!r}") from None
    if not 0 <= value < 2**31:
        raise argparse.ArgumentTypeError(f"seed must be in 0..2147483647, got {text}")
    return value


def add_state_arguments(parser: argparse.ArgumentParser, *, width=320, height=180, z=6.0) -> None:
    group = parser.add_argument_group("frame state (the page's URL holds the same fields)")
    group.add_argument("--width", type=positive_int, default=width, help=f"pixels (default {width})")
    group.add_argument("--height", type=positive_int, default=height, help=f"pixels (default {height})")
    group.add_argument("--z", type=finite_float, default=z, help=f"camera travel coordinate, m (default {z})")
    group.add_argument("--time", type=nonnegative_float, default=0.0, help="wind clock, s (default 0)")
    group.add_argument("--seed", type=seed_int, default=1, help="cavern seed (default 1)")
    group.add_argument("--speed", type=nonnegative_float, default=DEFAULT_SPEED,
                       help=f"flight speed, m/s (default {DEFAULT_SPEED})")
    group.add_argument("--near", type=nonnegative_float, default=DEFAULT_NEAR,
                       help=f"near bloom distance d_near, m (default {DEFAULT_NEAR})")
    group.add_argument("--far", type=positive_float, default=DEFAULT_FAR,
                       help=f"far bud limit d_far, m (default {DEFAULT_FAR})")
    group.add_argument("--gaze", type=finite_float, nargs=2, default=(0.0, 0.0), metavar=("GX", "GY"),
                       help="look-ahead target offset along s and u, m (default 0 0)")
    group.add_argument("--state", metavar="QUERY",
                       help="a page URL or its query string (seed=..&z=..&t=..); its fields "
                            "override the options above")


def _apply_state_query(values: dict, query: str) -> None:
    if "?" in query:
        query = query.split("?", 1)[1]
    query = query.split("#", 1)[0]
    parsed = parse_qs(query, keep_blank_values=True)
    unknown = sorted(set(parsed) - set(STATE_KEYS) - PAGE_ONLY_KEYS)
    if unknown:
        raise ValueError(f"unknown state field(s) in --state: {', '.join(unknown)}")
    converters = {"seed": seed_int, "width": positive_int, "height": positive_int,
                  "time": nonnegative_float, "speed": nonnegative_float, "near": nonnegative_float,
                  "far": positive_float}
    for key, items in parsed.items():
        if key in PAGE_ONLY_KEYS:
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


def progress(iterable, total: int, desc: str):
    """A progress bar on a terminal, silent when stdout is parsed."""
    from tqdm import tqdm

    return tqdm(iterable, total=total, desc=desc, disable=not sys.stderr.isatty(), leave=False)
