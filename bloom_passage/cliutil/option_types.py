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


def _number(name: str, parse, refusal, doc: str | None = None):
    """An argument type of one shape: parse the word (which refuses it in its own line), then
    refusal(value, text) is None for a value in range, else the one line refusing it."""

    def convert(text: str):
        value = parse(text)
        if (error := refusal(value, text)) is not None:
            raise argparse.ArgumentTypeError(error)
        return value

    convert.__name__ = convert.__qualname__ = name
    convert.__doc__ = doc
    return convert


def _integer(what: str):
    """A parse for _number: int(text), else "not <what>: 'text'"."""

    def parse(text: str) -> int:
        try:
            return int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not {what}: {text!r}") from None

    return parse


def _within(accepts, rule: str):
    """A refusal for _number: none where accepts(value), else "<rule>, got <text>"."""
    return lambda value, text: None if accepts(value) else f"{rule}, got {text}"


def _state_range(field: str, prefix: str = ""):
    """A refusal for _number: the frame state's range of that field (state.range_error)."""

    def refusal(value, text: str) -> str | None:
        error = range_error(field, value, text)
        return None if error is None else prefix + error

    return refusal


nonnegative_float = _number("nonnegative_float", finite_float, _within(lambda v: v >= 0, "must be >= 0"))
positive_float = _number("positive_float", finite_float, _within(lambda v: v > 0, "must be > 0"))
travel_coordinate = _number(
    "travel_coordinate",
    finite_float,
    _state_range("z"),
    "Camera z, m, in the range float32 renders correctly (state.Z_LIMIT).",
)
flight_speed = _number(
    "flight_speed", finite_float, _state_range("speed"), "Flight speed, m/s, in 0..state.SPEED_LIMIT."
)
wind_clock = _number("wind_clock", finite_float, _state_range("time"), "Wind clock, s, in 0..state.TIME_LIMIT.")
gaze_offset = _number(
    "gaze_offset",
    finite_float,
    _state_range("gaze"),
    "One component of the gaze, m; the pair's length is checked with the state.",
)
unit_interval = _number(
    "unit_interval", finite_float, _within(lambda v: 0.0 <= v < 1.0, "must be in [0, 1)"), "A number in [0, 1)."
)
positive_int = _number("positive_int", _integer("an integer"), _within(lambda v: v > 0, "must be a positive integer"))
nonnegative_int = _number("nonnegative_int", _integer("an integer"), _within(lambda v: v >= 0, "must be >= 0"))
seed_int = _number("seed_int", _integer("an integer seed"), _state_range("seed", prefix="seed "))
port_number = _number(
    "port_number",
    _integer("a port number"),
    _within(lambda v: 0 <= v <= 65535, "port must be in 0..65535 (0 picks a free one)"),
)
shutter_angle = _number(
    "shutter_angle",
    finite_float,
    _within(lambda v: 0.0 < v <= 360.0, "must be in (0, 360] degrees"),
    "Degrees of the frame interval the shutter is open, in (0, 360].",
)
clock_fps = _number("clock_fps", positive_float, _within(lambda v: v <= 1000, "must be in (0, 1000]"))


def int_in(low: int, high: int, reason: str = ""):
    """An argument type for an integer in low..high (reason: why the bounds, for the message)."""
    return _number(
        "integer",
        _integer("an integer"),
        _within(lambda v: low <= v <= high, f"must be in {low}..{high}{f' ({reason})' if reason else ''}"),
    )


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
        raise argparse.ArgumentTypeError(f"unknown setting {name!r} (the settings are listed in shaders/settings.glsl)")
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
