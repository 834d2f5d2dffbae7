"""--json, the output every measuring command shares: the option (add_json_argument) and the
one envelope it writes (write_result): {"command", "version", "inputs", "results"}, the
results being the diagnostic's typed results as diagnostics/common.write_json writes them
(docs/architecture.md, "JSON output")."""

from __future__ import annotations

import argparse
from dataclasses import asdict

from .. import version
from ..diagnostics.common import write_json
from .outputs import json_path


def add_json_argument(parser, what: str = "the figures") -> None:
    """--json FILE on `parser` (or an argument group)."""
    parser.add_argument(
        "--json",
        type=json_path,
        metavar="FILE",
        help=f"write {what} to this JSON file: command, version, inputs, results",
    )


def state_inputs(state) -> dict:
    """A frame state's fields as a command's inputs (gaze as a list)."""
    return {**asdict(state), "gaze": list(state.gaze)}


def envelope(command: str, inputs: dict, results) -> dict:
    """The one shape of every command's JSON: what ran (the subcommand and the package's
    version), what it was asked (`inputs`: the options after their defaults, the frame state
    resolved) and what it measured (`results`: typed results)."""
    return {"command": command, "version": version(), "inputs": inputs, "results": results}


def write_result(args: argparse.Namespace, inputs: dict, results, path=None):
    """The envelope of this run to `path` (default --json; none given: nothing), and one line
    saying where; returns the path written, or None."""
    path = path or getattr(args, "json", None)
    if not path:
        return None
    written = write_json(path, envelope(args.command, inputs, results))
    print(f"wrote {written}")
    return written
