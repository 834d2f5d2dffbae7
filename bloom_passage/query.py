"""The URL grammar: how a page query (`?seed=3&z=12.5&...`) is read, here for `--state` and in
web/url-state.js (parseQuery) for the page, the same way, as the shared table of accepted and
refused queries (tests/data/url-grammar.json) checks on both sides.

- The query is what follows the first `?` (all of the text if there is none), up to `#`;
  pairs are `&`-separated `key=value`, decoded as a form (`%XX` is a byte of UTF-8, and `+`
  a space, so a plus sign is written `%2B`: `z=+7` is refused, `z=%2B7` is 7). Empty pairs
  are skipped. A key given twice counts once, its last value.
- Every key is one of FIELDS; any other, an empty one included, is refused.
- A number is ASCII decimal: `[+-]?[0-9]+(\\.[0-9]+)?([eE][+-]?[0-9]+)?`, finite. No
  whitespace, `_` separators, hex/binary/octal prefixes, other scripts' digits, `inf`, `nan`,
  empty values, nor a leading or trailing point (`.5`, `5.`).
- An integer is `[+-]?[0-9]+`.
- A switch is `1`, `true`, `0`, `false`, or empty (`?paused` alone switches it on).
- `pipeline` is one of the pipelines' names.
- Each field's value must lie in its range (FIELDS); `w` and `h` go together (a fixed
  framebuffer size is both or neither).

Cross-field rules over the whole state (near < far, the gaze's length) are the state's
(FrameState.validate; parseState in the page), not the grammar's.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from urllib.parse import parse_qsl

from .manifest import constants, stage_defines
from .sequence import PIPELINES
from .state import GAZE_LIMIT, MAX_SIZE, SEED_LIMIT, SPEED_LIMIT, TIME_LIMIT, Z_LIMIT, FieldError

NUMBER = re.compile(r"[+-]?[0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?")  # ASCII [0-9], not \d
INTEGER = re.compile(r"[+-]?[0-9]+")
SWITCH = {"1": True, "true": True, "": True, "0": False, "false": False}
# The page's render scale (the manifest's constants, which web/render-scale.js reads too).
SCALE_RANGE = (constants()["RENDER_SCALE_MIN"], constants()["RENDER_SCALE_MAX"])
MAX_FPS = 1000.0


@dataclass(frozen=True)
class Field:
    kind: str  # "number", "integer", "switch" or "choice"
    low: float | None = None
    high: float | None = None
    low_open: bool = False  # low itself is refused: (low, high]

    def rule(self) -> str:
        if self.kind == "switch":
            return "0 or 1 (or true, false; empty is on)"
        if self.kind == "choice":
            return " or ".join(PIPELINES)
        noun = "an integer" if self.kind == "integer" else "a number"
        low, high = self._shown(self.low), self._shown(self.high)
        if self.high is None:
            return f"{'>' if self.low_open else '>='} {low} ({noun})"
        if self.low_open:
            return f"in ({low}, {high}] ({noun})"
        return f"in {low}..{high} ({noun})"

    def _shown(self, bound) -> str:
        """A bound as the field's kind writes it: an integer field's in all its digits."""
        if bound is None:
            return ""
        return str(int(bound)) if self.kind == "integer" else f"{bound:g}"

    def read(self, text: str):
        """The value of `text`, or None if the grammar or the range refuses it."""
        if self.kind == "switch":
            return SWITCH.get(text)
        if self.kind == "choice":
            return text if text in PIPELINES else None
        pattern = INTEGER if self.kind == "integer" else NUMBER
        if not pattern.fullmatch(text):
            return None
        value = int(text) if self.kind == "integer" else float(text)
        if not math.isfinite(value):
            return None
        if value < self.low or (self.low_open and value == self.low):
            return None
        if self.high is not None and value > self.high:
            return None
        return value


FIELDS = {
    "seed": Field("integer", 0, SEED_LIMIT - 1),
    "z": Field("number", -Z_LIMIT, Z_LIMIT),
    "t": Field("number", 0, TIME_LIMIT),
    "speed": Field("number", 0, SPEED_LIMIT),
    "near": Field("number", 0),
    "far": Field("number", 0, low_open=True),
    "gx": Field("number", -GAZE_LIMIT, GAZE_LIMIT),
    "gy": Field("number", -GAZE_LIMIT, GAZE_LIMIT),
    "w": Field("integer", 1, MAX_SIZE),
    "h": Field("integer", 1, MAX_SIZE),
    "scale": Field("number", *SCALE_RANGE),
    "paused": Field("switch"),
    "pipeline": Field("choice"),
    **{stage: Field("switch") for stage in stage_defines()},  # the manifest's stages
    "fps": Field("number", 0, MAX_FPS, low_open=True),
    "frames": Field("integer", 1),
}
PAIRED = ("w", "h")


@dataclass
class Query:
    values: dict[str, object]  # key -> value, for the keys accepted
    texts: dict[str, str]  # key -> its text as given (the last one)
    problems: list[tuple[str, str]]  # (key, one-line reason), in query order


def query_text(query: str) -> str:
    """The query part of a URL or query string: after the first '?', before '#'."""
    if "?" in query:
        query = query.split("?", 1)[1]
    return query.split("#", 1)[0]


def parse_query(query: str) -> Query:
    """Every pair of the query read by the grammar above; nothing is raised."""
    texts: dict[str, str] = {}
    for key, text in parse_qsl(query_text(query), keep_blank_values=True):
        texts.pop(key, None)  # the last one counts, in its own place
        texts[key] = text
    values, problems = {}, []
    for key, text in texts.items():
        field = FIELDS.get(key)
        if key == "":
            problems.append(
                (key, f"a field without a name; give key=value pairs joined by &, the keys being {', '.join(FIELDS)}")
            )
            continue
        if field is None:
            problems.append((key, f"unknown state field {key!r} (known: {', '.join(FIELDS)})"))
            continue
        value = field.read(text)
        if value is None:
            problems.append((key, f"field {key}: must be {field.rule()}, got {text!r}"))
            continue
        values[key] = value
    given = [key for key in PAIRED if key in texts]
    if len(given) == 1:
        values.pop(given[0], None)
        problems.append(
            (
                given[0],
                f"fields {' and '.join(PAIRED)}: go together (a fixed size is both or neither), got {given[0]} alone",
            )
        )
    return Query(values, texts, problems)


def checked_query(query: str) -> Query:
    """The query, or FieldError (field `state`, the frame state's query) with one line naming
    its field and the field's rule (`state field z: must be in -4096..4096 (a number), got
    '1_0'`; the CLI says --state)."""
    parsed = parse_query(query)
    if parsed.problems:
        message = parsed.problems[0][1]
        raise FieldError("state", message if message.startswith("field") else f": {message}")
    return parsed
