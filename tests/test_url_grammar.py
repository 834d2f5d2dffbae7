"""One URL grammar: bloom_passage/query.py and web/url-state.js read a query
the same way. The shared table tests/data/url-grammar.json is run here against the Python
parser and `--state` (tests/js/url-state.test.mjs runs it against the page's parser)."""

from __future__ import annotations

import json
from argparse import Namespace
from pathlib import Path

import pytest

from bloom_passage.cliutil import option_error, pipeline_from_args, state_from_args
from bloom_passage.query import FIELDS, parse_query
from bloom_passage.state import FieldError

TABLE = json.loads((Path(__file__).resolve().parent / "data" / "url-grammar.json").read_text())
# --state's FrameState fields and PipelineChoice attributes, per query key.
STATE_FIELDS = {
    "seed": "seed",
    "z": "z",
    "t": "time",
    "speed": "speed",
    "near": "near",
    "far": "far",
    "w": "width",
    "h": "height",
}


def _args(query: str) -> Namespace:
    return Namespace(
        width=320,
        height=180,
        z=6.0,
        time=0.0,
        seed=1,
        speed=0.5,
        near=1.6,
        far=10.8,
        gaze=(0.0, 0.0),
        state=query,
        pipeline="temporal",
        prefilter=True,
        taa=True,
        motion_blur=True,
        define=[],
    )


@pytest.mark.parametrize("case", TABLE["accept"], ids=[c["query"] or "empty" for c in TABLE["accept"]])
def test_accepted_queries_give_their_values(case):
    parsed = parse_query(case["query"])
    assert parsed.problems == []
    assert parsed.values == case["values"]
    for key, value in parsed.values.items():  # switches are booleans, integers not floats
        assert isinstance(value, {"switch": bool, "integer": int, "number": float, "choice": str}[FIELDS[key].kind])


@pytest.mark.parametrize("case", TABLE["refuse"], ids=[ascii(c["query"]) for c in TABLE["refuse"]])
def test_refused_queries_name_their_keys(case):
    parsed = parse_query(case["query"])
    assert sorted(key for key, _ in parsed.problems) == sorted(case["keys"]), parsed.problems
    for key in case["keys"]:
        assert key not in parsed.values


@pytest.mark.parametrize("case", TABLE["accept"], ids=[c["query"] or "empty" for c in TABLE["accept"]])
def test_the_cli_takes_what_the_grammar_accepts(case):
    """--state reads the same values (before, z=1_0 gave 10 and z=６ gave 6 here)."""
    args = _args(case["query"])
    state = state_from_args(args)
    choice = pipeline_from_args(args)
    for key, value in case["values"].items():
        if key in STATE_FIELDS:
            assert getattr(state, STATE_FIELDS[key]) == value, key
        elif key in ("gx", "gy"):
            assert state.gaze[key == "gy"] == value
        elif key in ("prefilter", "taa", "blur"):
            assert choice.stages[key] is value
        elif key in ("pipeline", "fps", "frames"):
            assert getattr(choice, key) == value
        elif key == "paused":
            assert choice.still is value


@pytest.mark.parametrize("case", TABLE["refuse"], ids=[ascii(c["query"]) for c in TABLE["refuse"]])
def test_the_cli_refuses_what_the_grammar_refuses(case):
    """One line naming --state, the field and its rule (before, w alone and scale=banana passed)."""
    args = _args(case["query"])
    with pytest.raises(ValueError) as info:
        state_from_args(args)
        pipeline_from_args(args)
    # the grammar's refusals are the core's, in the field's name; the CLI says the option
    message = option_error(info.value) if isinstance(info.value, FieldError) else str(info.value)
    assert message.startswith("--state") and "\n" not in message, message
    assert any(
        f"--state field {key}: must be " in message
        or f"--state: unknown state field {key!r}" in message
        or (key in "wh" and "--state fields w and h: go together" in message)
        or (key == "" and "--state: a field without a name" in message)
        for key in case["keys"]
    ), message


def test_the_table_covers_every_field_on_both_sides():
    for kind in ("accept", "refuse"):
        keys = set()
        for case in TABLE[kind]:
            keys |= set(case.get("values", {})) | set(case.get("keys", []))
        assert set(FIELDS) <= keys, (kind, set(FIELDS) - keys)


def test_an_integer_field_prints_its_range_in_integers():
    """seed's range printed as 0..2.14748e+09 (the float format of a number field)."""
    (key, message), *_ = parse_query("seed=-1").problems
    assert key == "seed" and "must be in 0..2147483647 (an integer)" in message, message
    (_, message), *_ = parse_query("w=0&h=9").problems
    assert "must be in 1..8192 (an integer)" in message, message
