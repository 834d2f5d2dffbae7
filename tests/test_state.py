"""FrameState: what a frame may be asked for, refused with one line before any work (no GL)."""

import math

import pytest

from bloom_passage.state import GAZE_LIMIT, SPEED_LIMIT, TIME_LIMIT, Z_LIMIT, FieldError, FrameState


@pytest.mark.parametrize(
    "fields,needle",
    [
        # float64-finite values beyond what float32 renders (tools/float32_ranges.py)
        ({"z": 1e9}, "z must be in -4096..4096"),
        ({"z": 1e39}, "z must be in"),
        ({"z": -1e7}, "z must be in"),
        ({"z": math.nextafter(Z_LIMIT, math.inf)}, "z must be in"),
        ({"time": 1e39}, "time must be in 0..8192"),
        ({"time": math.nextafter(TIME_LIMIT, math.inf)}, "time must be in"),
        ({"time": -0.5}, "time must be in"),
        ({"gaze": (1e30, 1e30)}, "gaze must be at most 2.5 m"),
        ({"gaze": (2.0, 2.0)}, "gaze must be at most"),
        ({"gaze": (1e40, 0.0)}, "gaze must be at most"),
        ({"z": math.inf}, "finite"),
        ({"gaze": (math.nan, 0.0)}, "finite"),
        # the camera's look-ahead bounds the speed (before, speed=1e30 flew the page off the z range)
        ({"speed": math.nextafter(SPEED_LIMIT, math.inf)}, "speed must be in 0..32 m/s"),
        ({"speed": 1e30}, "speed must be in 0..32 m/s"),
        ({"speed": -0.5}, "speed must be in"),
        # types
        ({"seed": 1.7}, "seed must be an integer"),
        ({"seed": True}, "seed must be an integer"),
        ({"width": 64.0}, "width must be an integer"),
        ({"height": False}, "height must be an integer"),
        ({"z": "6"}, "z must be a number"),
        ({"speed": None}, "speed must be a number"),
        ({"near": True}, "near must be a number"),
        ({"gaze": (0.0,)}, "gaze must be a pair"),
        ({"gaze": 0.5}, "gaze must be a pair"),
        ({"seed": -1}, "seed must be in"),
        ({"width": 8193}, "image size"),
        ({"near": 5.0, "far": 2.0}, "less than far"),
    ],
)
def test_bad_states_are_refused_with_one_line(fields, needle):
    with pytest.raises(FieldError) as error:
        FrameState(**fields).validate()
    message = str(error.value)
    assert needle in message and "\n" not in message
    assert message.startswith(error.value.field)  # worded in the field's name (the CLI says the option)


def test_the_ranges_edges_are_accepted():
    import numpy as np

    for state in (
        FrameState(z=Z_LIMIT, time=TIME_LIMIT, gaze=(GAZE_LIMIT, 0.0), speed=SPEED_LIMIT),
        FrameState(z=-Z_LIMIT, time=0.0, gaze=(0.0, -GAZE_LIMIT), speed=0.0),
        FrameState(seed=np.int64(7), width=np.int32(16), z=np.float32(6.5)),  # NumPy numbers
    ):
        assert state.validate() is state


@pytest.mark.parametrize(
    "frames,fps,fields,needle",
    [
        (3, 5e-324, {}, "ends at time inf"),  # item 2: frame 1 is at time inf
        (3, 1e-4, {}, "ends at time 20000"),
        (601, 60.0, {"time": 8190.0}, "beyond the clock's range"),
        (1000, 1.0, {"speed": 10.0}, "ends at z 9996"),
        (3, 0.0, {}, "fps must be a finite number > 0"),
        (3, math.inf, {}, "fps must be"),
    ],
)
def test_a_sequence_is_checked_to_its_last_frame(frames, fps, fields, needle):
    with pytest.raises(ValueError, match=needle):
        FrameState(**fields).validate_sequence(frames, fps)


@pytest.mark.parametrize(
    "fields,warmup,fps,field,needle",
    [
        # a z in range holds the warm-up at this speed: z took it there
        ({"z": -Z_LIMIT}, 16, 60.0, "z", "z -4096: the warm-up flight before it (16 frames at 60 fps)"),
        ({"z": -4090.0, "speed": SPEED_LIMIT}, 16, 60.0, "z", "must be in -4087.47..4096 m for this flight"),
        # none does: the speed took it there (never the warm-up's own count)
        ({"z": 6.0}, 100_000_000, 60.0, "speed", "speed 0.82: the warm-up flight before it (100000000 frames"),
    ],
)
def test_a_warm_up_out_of_range_names_the_field_that_took_it_there(fields, warmup, fps, field, needle):
    with pytest.raises(FieldError) as error:
        FrameState(**fields).validate_sequence(1, fps, warmup=warmup)
    assert error.value.field == field and needle in str(error.value), str(error.value)
    assert "warmup" not in error.value.field and "--" not in str(error.value)


def test_a_sequence_in_range_passes():
    state = FrameState(z=Z_LIMIT - 1.0, speed=0.5)
    assert state.validate_sequence(120, 60.0) is state  # ends at z_limit - 0.0083
    assert FrameState(time=TIME_LIMIT).validate_sequence(1, 1e-300) is not None  # frame 0 only


@pytest.mark.parametrize("make", ["frames", "film_frames"])
def test_sequences_are_checked_before_the_first_frame(make, monkeypatch):
    from bloom_passage import parallel, sequence

    monkeypatch.setattr(sequence, "Renderer", lambda **_: pytest.fail("rendering started"))
    with pytest.raises(FieldError, match="ends at z") as caught:  # at the call, before any frame
        getattr(parallel, make)(FrameState(z=Z_LIMIT - 6.0, speed=1.0), 600, 60.0)
    assert caught.value.field == "z"


@pytest.mark.parametrize(
    "field,option,value",
    [("Z_LIMIT", "travel_coordinate", "200"), ("TIME_LIMIT", "wind_clock", "200"), ("GAZE_LIMIT", "gaze_offset", "2")],
)
def test_the_options_and_the_state_share_one_home_of_ranges(monkeypatch, field, option, value):
    """The CLI's option types ask state.range_error, so a range changed in
    state.py changes what both accept."""
    import argparse

    from bloom_passage import cliutil, state

    monkeypatch.setattr(state, field, 1.0)
    with pytest.raises(argparse.ArgumentTypeError, match="must be in"):
        getattr(cliutil, option)(value)
