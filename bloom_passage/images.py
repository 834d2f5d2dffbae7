"""Outputs written through, never replaced (writing), and PNG images written that way
(save_png), for `render` and the diagnostics alike.

Where an output's bytes go (destination):
- a regular file, or a new name: a temporary file beside it, renamed over it only when the
  write has finished, so an interrupted or failed write leaves no partial file;
- a symbolic link: its final target, the same way; the link stays a link;
- a FIFO or a character device: the file itself, opened and written (a rename would put a
  regular file in its place); any other kind of file (a block device, a socket) is refused;
- STDOUT (`-`): standard output (the diagnostics' --json), while the command's own lines go to
  standard error (data_on_stdout).
"""

from __future__ import annotations

import contextlib
import os
import secrets
import stat
import sys
from pathlib import Path

import numpy as np

STDOUT = "-"  # the output name that means standard output

_data_stream = None  # the real stdout while data_on_stdout holds it (print() goes to stderr)


class NotAnOutput(OSError):
    """The path names a file an output must not be written into (a block device, a socket)."""


def file_kind(mode: int) -> str:
    """The kind of file a stat mode is, in words."""
    for test, name in (
        (stat.S_ISREG, "regular file"),
        (stat.S_ISDIR, "folder"),
        (stat.S_ISFIFO, "FIFO"),
        (stat.S_ISCHR, "character device"),
        (stat.S_ISBLK, "block device"),
        (stat.S_ISSOCK, "socket"),
    ):
        if test(mode):
            return name
    return "special file"


def destination(path) -> tuple[Path, bool]:
    """(the file `path`'s bytes go to, whether they are written into it in place): a symlink's
    final target, else the path; in place for a FIFO or a character device. NotAnOutput for a
    folder, a block device or a socket."""
    target = Path(os.path.realpath(path))  # every link followed, a dangling one to the name it points at
    try:
        mode = os.stat(target).st_mode
    except (FileNotFoundError, NotADirectoryError):  # a new name (or one under a file: its write says so)
        return target, False
    if stat.S_ISREG(mode):
        return target, False
    if stat.S_ISFIFO(mode) or stat.S_ISCHR(mode):
        return target, True
    raise NotAnOutput(0, f"a {file_kind(mode)}: an output is a file, a FIFO or a character device", str(path))


def refusal(path) -> str | None:
    """Why `path` cannot be an output, in words, or None (the check outputs make before any work)."""
    try:
        destination(path)
    except NotAnOutput as exc:
        return exc.strerror
    return None


@contextlib.contextmanager
def data_on_stdout(active: bool = True):
    """While the block runs, print() goes to standard error and the STDOUT output to standard
    output, so `--json -` gives JSON alone on stdout. Not active: nothing changes."""
    global _data_stream
    if not active:
        yield
        return
    saved, _data_stream = _data_stream, sys.stdout
    try:
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        _data_stream = saved


@contextlib.contextmanager
def writing(path, text: bool = False):
    """An open file (binary, or text with newline="" when `text`) whose bytes become the
    output `path` if the block finishes (destination says where they go). On an error or
    Ctrl-C a temporary file is removed and the target left as it was."""
    if str(path) == STDOUT:
        stream = _data_stream or sys.stdout
        yield stream if text else stream.buffer
        stream.flush()
        return
    target, in_place = destination(path)
    if in_place:
        try:
            with open(target, "w" if text else "wb", **({"newline": ""} if text else {})) as handle:
                yield handle
        except OSError as exc:  # a write's error names no file (a full device: "No space left")
            if exc.filename is None:
                raise OSError(exc.errno, exc.strerror, str(path)) from None
            raise
        return
    target.parent.mkdir(parents=True, exist_ok=True)
    # Not mkstemp: its file is private (0600); this one gets the usual permissions, or the
    # permissions of the file it replaces.
    part = target.parent / f".{target.name}.{os.getpid()}-{secrets.token_hex(4)}.part"
    try:
        with open(part, "x" if text else "xb", **({"newline": ""} if text else {})) as handle:
            yield handle
        with contextlib.suppress(FileNotFoundError):
            os.chmod(part, stat.S_IMODE(os.stat(target).st_mode))
        os.replace(part, target)
    except BaseException:
        with contextlib.suppress(OSError):
            part.unlink()
        raise


def save_png(image: np.ndarray, path) -> Path:
    """The image as PNG (the commands accept only .png names for images), written through."""
    from PIL import Image

    path = Path(path)
    with writing(path) as handle:
        Image.fromarray(np.ascontiguousarray(image)).save(handle, format="PNG")
    return path
