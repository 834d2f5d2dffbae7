"""The parser every subcommand uses: argparse that reports a bad value in one line and exits
2, reading negative numbers as values and refusing two outputs that are one file
(outputs.check_outputs); --verbose, the one switch every command has; and option_error, the
core's refusals (worded in fields) said with the option's name."""

from __future__ import annotations

import argparse
import re
import sys

from .outputs import check_outputs

# A command-line word that is a number, negative ones included: argparse's own pattern
# (-1, -.5) takes `-1e5`, `-inf` and `-nan` for options ("expected one argument"), so they
# never reached the value checks.
_NUMBER_WORD = re.compile(r"^-(?:(?:\d+\.?\d*|\.\d+)(?:e[+-]?\d+)?|inf(?:inity)?|nan)$", re.IGNORECASE)


class OneLineParser(argparse.ArgumentParser):
    """argparse that reports a bad value as one line and exits 2, and reads every negative
    number (-1e5, -inf, -nan) as a value for the option before it."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NUMBER_WORD

    def parse_known_args(self, args=None, namespace=None):
        namespace, extras = super().parse_known_args(args, namespace)
        problem = check_outputs(self, namespace)  # each parser its own options: a subcommand's outputs
        if problem:
            self.error(problem)
        return namespace, extras

    def error(self, message):
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def add_verbose_argument(parser: argparse.ArgumentParser, help_text: str | None = None) -> None:
    parser.add_argument(
        "--verbose", action="store_true", help=help_text or "on an error, print the Python traceback too"
    )


def option_of(field: str) -> str:
    """The option a field of the core is given by: its name as a long option (shutter_angle:
    --shutter-angle)."""
    return "--" + field.replace("_", "-")


def option_error(exc) -> str:
    """A core FieldError (state.FieldError: "FIELD REASON") as the command line says it,
    naming the option that takes the field instead ("--FIELD REASON")."""
    return f"{option_of(exc.field)}{'' if exc.reason.startswith(':') else ' '}{exc.reason}"
