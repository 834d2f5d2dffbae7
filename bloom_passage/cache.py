"""Cached arrays on disk: the one home of BLOOM_PASSAGE_CACHE (default ~/.cache/bloom-passage).

cached(kind, key, make, shape=, dtype=) returns the array stored under KIND/KEY.bpa, or
make()'s array, stored there for the next run. The callers (diagnostics/temporal/) and
what their keys cover:
- film/KEY: a film (sequence.render_film), KEY hashing the assembled render program's whole
  text (so any shader edit, even a comment, renders a new film), the frame state, frames,
  fps, instants, supersample, the instants' offsets, the shutter angle and the defines;
- film/KEY-doubled: its convergence frame at twice the instants and samples, the same key;
- still/KEY: the still camera's converged reference, the same key over its march defines.

An entry proves it is whole and is what its name says. It is one line MAGIC, one line of
JSON {"key", "shape", "dtype", "sha256"} and then the array's bytes (C order); it is read
only when the magic, the key (the file's name), the shape and dtype the caller expects, the
byte count and the sha256 of the bytes all agree. Anything else (truncated, empty, other
bytes, another entry copied over it, an older format) is rendered again and replaced, with
one line on stderr saying so. Entries are written to a unique temporary name in the same
folder and renamed over the entry (os.replace), so a reader sees the old entry or the new
one, whole, and concurrent writers of one key do not share a file.

An unusable location (a file, a folder under a file, one that cannot be made) is found by
usable(), which `temporal` calls before any work: the run goes on without the cache, with one
warning line (once per location and process). A folder that exists but cannot be written in
(read-only) is still read: its valid entries are served, new ones are not stored, and one
warning line says so. The figures are the same either way, so a cache problem does not stop a
run; it only costs the renders again. A write that fails later (the disk full) is one warning
too, and the array is still returned.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

ENV = "BLOOM_PASSAGE_CACHE"
MAGIC = b"bloom-passage cached array 1\n"
SUFFIX = ".bpa"
MAX_HEADER = 4096  # bytes of the JSON line; a longer one is not an entry
DTYPES = ("uint8", "float32", "float64")

_verdicts: dict[str, str] = {}  # location -> USABLE, READ_ONLY or UNUSABLE, decided (and warned about) once
USABLE, READ_ONLY, UNUSABLE = "usable", "read-only", "unusable"


def location() -> Path:
    """The cache folder: $BLOOM_PASSAGE_CACHE (unset or empty: ~/.cache/bloom-passage)."""
    return Path(os.environ.get(ENV) or Path.home() / ".cache" / "bloom-passage")


def warn(message: str) -> None:
    sys.stderr.write(f"bloom-passage: cache: {message}\n")
    sys.stderr.flush()


def _problem(root: Path) -> tuple[str, str | None]:
    """(USABLE, None), or what `root` can do and why not more: made if missing, then written
    in (a temporary file, removed at once). A real write, so it answers what the OS allows;
    a folder that cannot be written in is READ_ONLY: its entries can still be read."""
    try:
        root.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        return UNUSABLE, "is a file, not a folder"
    except OSError as exc:
        return UNUSABLE, f"cannot be made ({exc.strerror or exc})"
    if not root.is_dir():
        return UNUSABLE, "is not a folder"
    try:
        handle, name = tempfile.mkstemp(dir=root, prefix=".check-")
    except OSError as exc:
        return READ_ONLY, f"cannot be written in ({exc.strerror or exc})"
    os.close(handle)
    os.unlink(name)
    return USABLE, None


def verdict() -> str:
    """What the cache location can do (USABLE, READ_ONLY, UNUSABLE), decided once per location
    in this process, with one warning line when it is not USABLE."""
    root = location()
    if str(root) not in _verdicts:
        state, problem = _problem(root)
        if state == UNUSABLE:
            warn(f"{root} ({ENV}) {problem}; running without the cache")
        elif state == READ_ONLY:
            warn(f"{root} ({ENV}) {problem}; its entries are read, new ones are not stored")
        _verdicts[str(root)] = state
    return _verdicts[str(root)]


def usable() -> bool:
    """Whether the cache location can serve entries (a read-only folder can, and only warns
    that it stores nothing); when not, one warning line and the callers run without it."""
    return verdict() != UNUSABLE


def entry_path(kind: str, key: str) -> Path:
    return location() / kind / f"{key}{SUFFIX}"


def _header(key: str, array: np.ndarray) -> bytes:
    fields = {
        "key": key,
        "shape": list(array.shape),
        "dtype": array.dtype.name,
        "sha256": hashlib.sha256(array.data).hexdigest(),
    }
    return MAGIC + json.dumps(fields, sort_keys=True).encode() + b"\n"


def read(path: Path, key: str, shape: tuple | None = None, dtype=None) -> tuple[np.ndarray | None, str]:
    """(the entry's array, "") when it verifies, else (None, why not)."""
    try:
        data = bytearray(path.read_bytes())
    except OSError as exc:
        return None, f"unreadable ({exc.strerror or exc})"
    if not data.startswith(MAGIC):
        return None, "not an entry (empty, truncated or another format)" if len(data) < len(
            MAGIC
        ) else "not an entry (another format)"
    end = data.find(b"\n", len(MAGIC), len(MAGIC) + MAX_HEADER)
    if end < 0:
        return None, "its header is cut short"
    try:
        fields = json.loads(data[len(MAGIC) : end])
        stored_key, stored_shape, name, digest = fields["key"], fields["shape"], fields["dtype"], fields["sha256"]
    except (ValueError, TypeError, KeyError, RecursionError):
        return None, "its header is damaged"
    if stored_key != key:
        return None, f"holds the entry {str(stored_key)[:40]!r}, not this one"
    if (
        name not in DTYPES
        or not isinstance(stored_shape, list)
        or not all(isinstance(n, int) and not isinstance(n, bool) and n >= 0 for n in stored_shape)
    ):
        return None, "its header is damaged"
    if shape is not None and tuple(stored_shape) != tuple(shape):
        return None, f"holds shape {tuple(stored_shape)}, expected {tuple(shape)}"
    if dtype is not None and np.dtype(name) != np.dtype(dtype):
        return None, f"holds {name}, expected {np.dtype(dtype).name}"
    payload = memoryview(data)[end + 1 :]
    expected = math.prod(stored_shape) * np.dtype(name).itemsize
    if len(payload) != expected:
        return None, f"holds {len(payload)} bytes of data, its header says {expected} (truncated?)"
    if hashlib.sha256(payload).hexdigest() != digest:
        return None, "its data do not match its checksum"
    return np.frombuffer(data, dtype=name, offset=end + 1).reshape(stored_shape), ""


def _write(handle, header: bytes, array: np.ndarray) -> None:
    handle.write(header)
    handle.write(array.data)


def write(path: Path, key: str, array: np.ndarray) -> None:
    """Store `array` as the entry `path` for `key`: a unique temporary file in the same
    folder, flushed to disk, then renamed over the entry. Raises OSError; leaves no
    temporary file behind, also on Ctrl-C."""
    array = np.ascontiguousarray(array)
    if array.dtype.name not in DTYPES:
        raise TypeError(f"cache entries hold {', '.join(DTYPES)}, not {array.dtype.name}")
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as out:
            _write(out, _header(key, array), array)
            out.flush()
            os.fsync(out.fileno())
        os.chmod(name, 0o644)
        os.replace(name, path)
    except BaseException:
        try:
            os.unlink(name)
        except OSError:
            pass
        raise


def cached(
    kind: str, key: str, make: Callable[[], np.ndarray], *, shape: tuple | None = None, dtype=None, enabled: bool = True
) -> np.ndarray:
    """The entry KIND/KEY if it verifies (the `shape` and `dtype` expected, when given),
    else make()'s array, stored as that entry (not in a read-only location). enabled=False,
    or an unusable location (usable()), calls make() alone."""
    if not enabled or not usable():
        return make()
    path = entry_path(kind, key)
    if path.exists():
        array, why = read(path, key, shape, dtype)
        if array is not None:
            return array
        warn(f"{path}: {why}; rendering it again")
    array = make()
    if verdict() == READ_ONLY:
        return array  # said once, by verdict()
    try:
        write(path, key, array)
    except OSError as exc:
        warn(f"{path}: not stored ({exc.strerror or exc})")
    return array
