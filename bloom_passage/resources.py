"""Where the shader and page files are, for a source checkout and for an installed wheel,
and the one way a file of the shader folder is read (read_folder_text): a plain name inside
the folder, a regular file, at most MAX_FILE_BYTES, UTF-8 text without NUL bytes.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent
MAX_FILE_BYTES = 1 << 20  # 1 MiB per shader-folder file; the largest, flower.glsl, is 54 KB


class ShaderFolderError(RuntimeError):
    """The shader folder, or a file in it, is missing or malformed: an environment problem
    (the CLI exits 1 with this one line), not a bad option."""


def _locate(name: str) -> Path:
    # An installed wheel carries the folders inside the package (pyproject force-include);
    # a checkout or an editable install keeps them at the repository root.
    for candidate in (_PACKAGE / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise ShaderFolderError(f"bloom_passage: cannot find the '{name}' folder next to {_PACKAGE}")


def packaged_file(name: str) -> Path:
    """A file the package ships from the repository's top (check.toml): inside the package
    in a wheel, at the top in a checkout."""
    for candidate in (_PACKAGE / name, _PACKAGE.parent / name):
        if candidate.is_file():
            return candidate
    raise ShaderFolderError(f"bloom_passage: cannot find '{name}' next to {_PACKAGE}")


def shader_dir() -> Path:
    """The GLSL folder; BLOOM_PASSAGE_SHADER_DIR points it at a working copy to try edits."""
    override = os.environ.get("BLOOM_PASSAGE_SHADER_DIR")
    if override:
        path = Path(override)
        if not path.is_dir():
            raise ShaderFolderError(f"BLOOM_PASSAGE_SHADER_DIR={override}: no such folder")
        if not (path / "manifest.json").is_file():
            raise ShaderFolderError(f"BLOOM_PASSAGE_SHADER_DIR={override}: no manifest.json there")
        return path
    return shipped_shader_dir()


def shipped_shader_dir() -> Path:
    """The package's own GLSL folder, whatever BLOOM_PASSAGE_SHADER_DIR says."""
    return _locate("shaders")


def web_dir() -> Path:
    return _locate("web")


def plain_name_problem(name: object) -> str | None:
    """Why a manifest entry is not a plain file name inside the folder, or None if it is."""
    if not isinstance(name, str):
        return f"{name!r} is not a file name (a string)"
    if name in ("", ".", "..") or any(c in name for c in "/\\") or not name.isprintable():
        return f"{name!r} is not a plain file name in the folder (no separators, '..' or control characters)"
    return None


def read_folder_text(directory: Path, name: str, limit: int = MAX_FILE_BYTES) -> str:
    """The text of the file `name` in the shader folder, or ShaderFolderError with one line
    naming it: the name must be plain, the file (symlinks followed) inside the folder and
    regular (a FIFO is refused without waiting on it), at most `limit` bytes, UTF-8, no NUL."""
    problem = plain_name_problem(name)
    if problem is not None:
        raise ShaderFolderError(f"{directory}: {problem}")
    path = Path(directory) / name
    root = os.path.realpath(directory)
    real = os.path.realpath(path)
    if os.path.commonpath([root, real]) != root:
        raise ShaderFolderError(f"{path}: leads outside the shader folder (to {real})")
    try:
        fd = os.open(real, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise ShaderFolderError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ShaderFolderError(f"{path}: not a regular file")
        if info.st_size > limit:
            raise ShaderFolderError(
                f"{path}: {info.st_size} bytes, over the {limit >> 10} KiB a shader-folder file may hold"
            )
        with os.fdopen(fd, "rb", closefd=False) as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise ShaderFolderError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)
    if len(data) > limit:
        raise ShaderFolderError(f"{path}: over the {limit >> 10} KiB a shader-folder file may hold")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ShaderFolderError(f"{path}:{line}: not UTF-8 text (byte 0x{data[exc.start]:02x})") from None
    if "\x00" in text:
        raise ShaderFolderError(
            f"{path}:{text[: text.index(chr(0))].count(chr(10)) + 1}: holds a NUL byte (shader files are text)"
        )
    return text
