"""The output-path types and the rule over a command's outputs, each checked before any work
starts: a file or folder the command will write can be made there (its folder exists or can be
made, and can be written in), is no kind of file an output may not be written into
(images.destination: a folder, a block device, a socket), and no two outputs of one command
are one file (distinct_outputs: the same name, `./x` against `x`, a symlink to the other, a
hard link). `-` is standard output for --json (images.STDOUT).

The outputs of a command are the options whose type is one of OUTPUT_TYPES, and the files a
folder type made by output_folder_for names; OneLineParser checks them once its arguments are
parsed, so a new output option is covered by its type alone."""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from ..images import STDOUT, refusal

# The attribute of a parsed namespace naming the option whose output is standard output, if any.
STDOUT_OPTION = "output_on_stdout"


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
    why = refusal(path)
    if why:
        raise argparse.ArgumentTypeError(f"{text} is {why}")
    _check_can_create_in(path.parent if str(path.parent) else Path("."))
    if path.is_symlink():  # its target is written, its temporary file beside it: that folder too
        _check_can_create_in(Path(os.path.realpath(path)).parent)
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
    """A JSON output (any name, `-` for standard output), writable before any work starts."""
    return text if text == STDOUT else _output_file(text, None, "JSON")


OUTPUT_TYPES = (png_path, output_file, json_path)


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


def output_folder_for(*names: str):
    """output_folder for a command that writes the files `names` into it: each must be one
    an output may be written to, and no two of them one file (links left in the folder)."""

    def folder(text: str) -> str:
        output_folder(text)
        files = [("", str(Path(text) / name)) for name in names]
        for _, path in files:
            why = refusal(path)
            if why or Path(path).is_dir():
                raise argparse.ArgumentTypeError(f"{path} is {why or 'a folder'}")
        problem = distinct_outputs(files)
        if problem:
            raise argparse.ArgumentTypeError(problem)
        return text

    folder.files = names
    return folder


def _identity(text: str) -> tuple[str, tuple[int, int] | None]:
    """The file an output names: its path with every link followed, and (device, inode) if it exists."""
    if text == STDOUT:
        return "<stdout>", None
    real = os.path.realpath(text)
    try:
        info = os.stat(real)
    except OSError:
        return real, None
    return real, (info.st_dev, info.st_ino)


def distinct_outputs(named) -> str | None:
    """Why two of the outputs `named` ((label, path) pairs) are one file, in one line, or None."""
    seen: list[tuple[str, str, str, tuple | None]] = []
    for label, text in named:
        real, inode = _identity(text)
        for other_label, other_text, other_real, other_inode in seen:
            if real == other_real or (inode is not None and inode == other_inode):
                if text == STDOUT:
                    where = "standard output"
                elif real != other_real:
                    where = f"one file ({other_real} and {real} are hard links to it)"
                else:
                    where = "one file" if text == other_text else real
                first, second = (f"{lab} {val}".strip() for lab, val in ((other_label, other_text), (label, text)))
                return f"{first} and {second} name {where}: give each output its own file"
        seen.append((label, text, real, inode))
    return None


def check_outputs(parser: argparse.ArgumentParser, namespace: argparse.Namespace) -> str | None:
    """The rule over a parsed command's outputs (its options typed OUTPUT_TYPES): why two are
    one file, or None; records on the namespace (STDOUT_OPTION) the option given `-`."""
    named = []
    for action in parser._actions:
        if action.type in OUTPUT_TYPES and action.option_strings:
            value = getattr(namespace, action.dest, None)
            if isinstance(value, str):
                named.append((action.option_strings[0], value))
    for label, value in named:
        if value == STDOUT:
            setattr(namespace, STDOUT_OPTION, label)
    return distinct_outputs(named)
