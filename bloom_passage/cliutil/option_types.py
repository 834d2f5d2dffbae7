"""The argument types: each turns one word into a value or refuses it in one line
(argparse.ArgumentTypeError). The frame state's ranges are state.py's, asked through
state.range_error; a setting's range is shaders/settings.glsl's (settings.py)."""

from __future__ import annotations

import argparse
import math
import re

from ..settings import settings
from ..state import range_error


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
