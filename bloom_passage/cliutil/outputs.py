"""The output-path types: a file or folder the command will write is checked before any work
starts (its folder exists or can be made, and can be written in)."""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path


def _check_can_create_in(folder: Path) -> None:
    """The nearest existing folder at or above `folder` is a folder we can write in (tried
    with a temporary file that is removed at once), so the path can be made after the work."""
    existing = folder
    while not existing.exists():
        if existing.is_symlink():
            raise argparse.ArgumentTypeError(f"{existing} is a broken symbolic link")
        if existing.parent == existing:  # "." or "/" gone: the working folder was removed
            raise argparse.ArgumentTypeError(f"{existing} does not exist")
        existing = existing.parent
    if not existing.is_dir():
        raise argparse.ArgumentTypeError(f"{existing} is a file, not a folder")
    try:
        handle, name = tempfile.mkstemp(dir=existing, prefix=".bloom-passage-check-")
    except OSError as exc:
        raise argparse.ArgumentTypeError(f"cannot write in {existing} ({exc.strerror or exc})") from None
    os.close(handle)
    os.unlink(name)


def _output_file(text: str, suffix: str | None, kind: str) -> str:
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path")
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a folder; give a file name")
    if suffix is not None and path.suffix.lower() != suffix:
        raise argparse.ArgumentTypeError(
            f"{kind} is written as {suffix[1:].upper()} only: give a file name ending in {suffix}, got {text!r}"
        )
    _check_can_create_in(path.parent if str(path.parent) else Path("."))
    if path.exists() and not os.access(path, os.W_OK):
        raise argparse.ArgumentTypeError(f"{text} exists and cannot be overwritten")
    return text


def png_path(text: str) -> str:
    """An image output: PNG only (the name must end in .png), writable before any work starts."""
    return _output_file(text, ".png", "the image")


def output_file(text: str) -> str:
    """An output file of any kind (the command checks the extension), writable before any work starts."""
    return _output_file(text, None, "the file")


def json_path(text: str) -> str:
    """A JSON output (any name), writable before any work starts."""
    return _output_file(text, None, "JSON")


def output_folder(text: str) -> str:
    """A folder for outputs: an existing folder, or one that can be made (it is made only
    when the first file is written)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path")
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a file, not a folder")
    _check_can_create_in(path)
    return text
