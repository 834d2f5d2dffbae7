"""What every subcommand shares: the one-line argument parser, every argument type (the
validators live here and nowhere else), the frame-state options, and progress output."""

from __future__ import annotations

import argparse
import math
import re
import sys
from urllib.parse import parse_qs

from .state import DEFAULT_FAR, DEFAULT_NEAR, DEFAULT_SPEED, SEED_LIMIT, FrameState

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
