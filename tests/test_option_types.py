"""The number argument types (cliutil/option_types.py): each accepts the edges of its range
and refuses the word past them in its own one line, naming the range and the word as given.
The messages are the CLI's (`argument --x: <message>`); the frame state's ranges (z, time,
gaze, seed) are state.range_error's and are checked through the CLI in test_cli_render.py."""

from __future__ import annotations

import argparse

import pytest

from bloom_passage.cliutil import option_types as types

ACCEPTED = [
    (types.nonnegative_float, "0", 0.0),
    (types.positive_float, "1e-9", 1e-9),
    (types.unit_interval, "0", 0.0),
    (types.unit_interval, "0.999", 0.999),
    (types.positive_int, "1", 1),
    (types.nonnegative_int, "0", 0),
    (types.port_number, "0", 0),
    (types.port_number, "65535", 65535),
    (types.shutter_angle, "360", 360.0),
    (types.shutter_angle, "0.5", 0.5),
    (types.clock_fps, "1000", 1000.0),
    (types.int_in(2, 64), "64", 64),
    (types.seed_int, "2147483647", 2147483647),
]

REFUSED = [
    (types.nonnegative_float, "-1", "must be >= 0, got -1"),
    (types.nonnegative_float, "x", "not a number: 'x'"),
    (types.positive_float, "0", "must be > 0, got 0"),
    (types.positive_float, "nan", "not a finite number: 'nan'"),
    (types.unit_interval, "1.0", "must be in [0, 1), got 1.0"),
    (types.unit_interval, "-0.1", "must be in [0, 1), got -0.1"),
    (types.positive_int, "0", "must be a positive integer, got 0"),
    (types.positive_int, "1.5", "not an integer: '1.5'"),
    (types.nonnegative_int, "-1", "must be >= 0, got -1"),
    (types.nonnegative_int, "1e3", "not an integer: '1e3'"),
    (types.port_number, "65536", "port must be in 0..65535 (0 picks a free one), got 65536"),
    (types.port_number, "http", "not a port number: 'http'"),
    (types.shutter_angle, "0", "must be in (0, 360] degrees, got 0"),
    (types.shutter_angle, "360.1", "must be in (0, 360] degrees, got 360.1"),
    (types.clock_fps, "0", "must be > 0, got 0"),  # positive first, then the top
    (types.clock_fps, "1000.5", "must be in (0, 1000], got 1000.5"),
    (types.int_in(2, 64), "1", "must be in 2..64, got 1"),
    (types.int_in(2, 64, "a reason {x}"), "65", "must be in 2..64 (a reason {x}), got 65"),
    (types.int_in(2, 64), "two", "not an integer: 'two'"),
    (types.seed_int, "-1", "seed must be in 0..2147483647, got -1"),
    (types.seed_int, "1.0", "not an integer seed: '1.0'"),
    (types.travel_coordinate, "inf", "not a finite number: 'inf'"),
]


@pytest.mark.parametrize("convert,text,value", ACCEPTED, ids=lambda x: getattr(x, "__name__", repr(x)))
def test_the_edges_are_accepted(convert, text, value):
    got = convert(text)
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize("convert,text,message", REFUSED, ids=lambda x: getattr(x, "__name__", repr(x)))
def test_past_the_edges_is_one_line_naming_the_range(convert, text, message):
    with pytest.raises(argparse.ArgumentTypeError) as caught:
        convert(text)
    assert str(caught.value) == message


def test_each_type_keeps_its_name():
    """argparse names a type by __name__ in its "invalid <type> value" line (int_in's: "integer")."""
    names = [
        "nonnegative_float",
        "positive_float",
        "travel_coordinate",
        "wind_clock",
        "gaze_offset",
        "unit_interval",
        "positive_int",
        "nonnegative_int",
        "seed_int",
        "port_number",
        "shutter_angle",
        "clock_fps",
    ]
    assert [getattr(types, n).__name__ for n in names] == names
    assert types.int_in(1, 2).__name__ == "integer"
