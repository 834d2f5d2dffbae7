"""What the diagnostics' subcommands share beyond cliutil's option groups: the line that
names a JSON file once it is written."""

from __future__ import annotations

from ..diagnostics.common import write_json


def wrote_json(path, result) -> None:
    """Write `result` (a typed result, or a dict of them) to `path` as JSON and say so; no
    path given, nothing."""
    if path:
        print(f"wrote {write_json(path, result)}")
