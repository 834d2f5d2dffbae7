"""Trees to compare against: a shader folder, or a git commit, branch or tag of the
repository the command runs in, built beside the working tree with `git archive` (nothing
is checked out, the working tree is left alone).

- commit_tree(ref): the whole tree of a commit in a new temporary folder (the tools that run
  an earlier commit's own Python: tools/benchmark.py --baseline, tools/film_baseline.py,
  tools/page_first_frame.py);
- committed_shaders(ref): only its shader folder, extracted once under the cache
  ($BLOOM_PASSAGE_CACHE/trees/SHA/) and read from there afterwards (bloom-passage check);
- shader_digest(folder): the one identity of a shader folder, a hash over its files' names
  and bytes, so two folders with the same text are the same tree wherever they lie.

A ref that is not a commit, or a folder with no manifest.json, is a ValueError naming
`option` (the CLI's bad input, exit 2); git missing, or no repository, the same.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from .cache import location as cache_location
from .resources import shipped_shader_dir

SHADERS = "shaders"  # the shader folder's place in the repository (and in a git archive of it)


def _git(args: list[str], cwd: Path | None = None, **kwargs) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(["git", *args], cwd=cwd, capture_output=True, **kwargs)
    except FileNotFoundError:
        raise ValueError("git is not installed") from None


def repository_root(start: Path | None = None) -> Path | None:
    """The top of the git work tree holding `start` (default: the working folder), or None."""
    found = _git(["rev-parse", "--show-toplevel"], cwd=start or Path.cwd(), text=True)
    return Path(found.stdout.strip()) if found.returncode == 0 and found.stdout.strip() else None


def resolve_commit(
    ref: str, root: Path | None = None, option: str = "--baseline", what: str = "a commit, branch or tag"
) -> tuple[str, Path]:
    """(the full sha of `ref`, the repository's top) or ValueError naming `option` and saying
    the ref is not `what`."""
    root = root or repository_root()
    if root is None:
        raise ValueError(f"{option} {ref}: not {what}, and {Path.cwd()} is not in a git repository")
    found = _git(["rev-parse", "--verify", "--quiet", f"{ref}^{{commit}}"], cwd=root, text=True)
    if ref.startswith("-") or not ref.strip() or found.returncode != 0:
        raise ValueError(f"{option} {ref}: not {what} of {root}")
    return found.stdout.strip(), root


def _extract(sha: str, root: Path, folder: Path, paths: tuple[str, ...] = ()) -> None:
    archive = _git(["archive", "--format=tar", sha, *paths], cwd=root)
    if archive.returncode != 0:
        message = archive.stderr.decode(errors="replace").strip().splitlines()
        raise ValueError(f"git archive {sha[:12]} {' '.join(paths)}: {message[-1] if message else 'failed'}")
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive.stdout, check=True)


def commit_tree(ref: str, root: Path | None = None, option: str = "--baseline") -> tuple[str, Path]:
    """(sha, a new temporary folder holding the commit's whole tree); the caller removes it."""
    sha, root = resolve_commit(ref, root, option)
    folder = Path(tempfile.mkdtemp(prefix=f"bloom-baseline-{sha[:7]}-"))
    try:
        _extract(sha, root, folder)
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)
        raise
    return sha, folder


def committed_shaders(
    ref: str, root: Path | None = None, option: str = "--baseline", what: str = "a commit, branch or tag"
) -> tuple[str, Path]:
    """(sha, the commit's shader folder), extracted once into the cache and reused (a
    commit's files never change); without a usable cache, into a temporary folder."""
    sha, root = resolve_commit(ref, root, option, what)
    home = cache_location() / "trees" / sha
    if (home / SHADERS / "manifest.json").is_file():
        return sha, home / SHADERS
    try:
        home.parent.mkdir(parents=True, exist_ok=True)
        scratch = Path(tempfile.mkdtemp(prefix=f".{sha[:12]}-", dir=home.parent))
    except OSError:
        scratch = Path(tempfile.mkdtemp(prefix=f"bloom-shaders-{sha[:7]}-"))
        home = scratch
    try:
        _extract(sha, root, scratch, (SHADERS,))
        if home != scratch:
            try:
                os.rename(scratch, home)  # atomic: a reader sees all of it or none
            except OSError:  # another run put it there first
                shutil.rmtree(scratch, ignore_errors=True)
    except BaseException:
        shutil.rmtree(scratch, ignore_errors=True)
        raise
    if not (home / SHADERS / "manifest.json").is_file():
        raise ValueError(f"{option} {ref}: commit {sha[:12]} has no {SHADERS}/manifest.json")
    return sha, home / SHADERS


def shader_folder(text: str, option: str = "--baseline") -> tuple[str | None, Path]:
    """(the commit's sha or None, the shader folder) for a folder path or a git ref."""
    path = Path(text).expanduser()
    if path.is_dir():
        if not (path / "manifest.json").is_file():
            raise ValueError(f"{option} {text}: a folder without manifest.json is not a shader folder")
        return None, path.resolve()
    return committed_shaders(text, option=option, what="a shader folder, nor a commit, branch or tag")


def shader_digest(folder: Path) -> str:
    """sha256 over the sorted names and bytes of the folder's regular files (its text)."""
    digest = hashlib.sha256()
    for path in sorted(Path(folder).iterdir()):
        if path.is_file() and not path.name.startswith("."):
            digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def head_shaders_digest(root: Path) -> tuple[str, str] | None:
    """(HEAD's sha, the digest of HEAD's shader folder), or None without a HEAD."""
    found = _git(["rev-parse", "--verify", "--quiet", "HEAD^{commit}"], cwd=root, text=True)
    if found.returncode != 0:
        return None
    sha, folder = committed_shaders(found.stdout.strip(), root)
    return sha, shader_digest(folder)


def package_shaders_in(root: Path) -> bool:
    """Whether the package's shader folder is `root`'s (a checkout or an editable install)."""
    try:
        return shipped_shader_dir().resolve() == (root / SHADERS).resolve()
    except OSError:
        return False
