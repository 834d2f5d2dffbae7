"""What a request may name, decided before any file is read: host_is_allowed (the Host
header DNS rebinding cannot forge: loopback names, IP literals, the --host given) and
resolve_request (a request target to the file it names, or RefusedPath). A path is decoded
once, refused if it holds a NUL, a backslash, an encoded separator or a `..` segment, and the
file it names must resolve (symlinks followed) inside the folder it is served from: web/ at
`/`, shaders/ at SHADER_PREFIX. No directory listings, no dotfiles.

Uses only the standard library."""

from __future__ import annotations

import ipaddress
from pathlib import Path
from urllib.parse import unquote, urlsplit

SHADER_PREFIX = "/shaders/"
LOOPBACK_NAMES = ("localhost",)


def host_is_allowed(header: str | None, extra_names: tuple[str, ...] = ()) -> bool:
    """Whether a request's Host header is one DNS rebinding cannot forge: a loopback name
    (localhost, *.localhost), an IP literal (a rebinding needs a DNS name), or one of
    extra_names (the --host given). No header at all (HTTP/1.0) is allowed: a browser
    always sends one."""
    if header is None:
        return True
    text = header.strip().lower()
    if text.startswith("["):  # [v6]:port
        name = text[1 : text.find("]")] if "]" in text else ""
    elif text.count(":") == 1:
        name = text.rsplit(":", 1)[0]
    else:
        name = text
    name = name.rstrip(".")
    if not name:
        return False
    if name in LOOPBACK_NAMES or name.endswith(".localhost") or name in extra_names:
        return True
    try:
        ipaddress.ip_address(name)
    except ValueError:
        return False
    return True


class RefusedPath(Exception):
    """The request path may not name a file (traversal, NUL, encoded separators)."""


def request_path(target: str) -> str:
    """The still-encoded path of a request target (origin-form `/a/b?q`, or absolute-form)."""
    if target.startswith("/"):
        return target.split("?", 1)[0].split("#", 1)[0]
    parts = urlsplit(target)
    if parts.scheme in ("http", "https") and parts.netloc:
        return parts.path or "/"
    raise RefusedPath("not an origin-relative or absolute http path")


def resolve_request(target: str, web_root: Path, shader_root: Path) -> Path | None:
    """The file a request target names, or None if there is none; RefusedPath if not allowed."""
    raw = request_path(target)
    lowered = raw.lower()
    if "\x00" in raw or "%00" in lowered:
        raise RefusedPath("NUL in path")
    if "%2f" in lowered or "%5c" in lowered:
        raise RefusedPath("encoded separator in path")
    decoded = unquote(raw, errors="strict")
    if "\x00" in decoded or "\\" in decoded:
        raise RefusedPath("NUL or backslash in path")
    if not decoded.startswith("/") or decoded.startswith("//"):
        raise RefusedPath("not a path below the site root")
    segments = decoded.split("/")[1:]
    if any(segment in ("..", ".") for segment in segments):
        raise RefusedPath("dot segment in path")
    if decoded.startswith(SHADER_PREFIX):
        root, relative = shader_root, decoded[len(SHADER_PREFIX) :]
    else:
        root, relative = web_root, decoded[1:]
    if relative == "" and root is web_root:
        relative = "index.html"
    if relative == "" or relative.endswith("/"):
        return None  # no directory listings
    if any(segment.startswith(".") for segment in relative.split("/")):
        return None  # no dotfiles (.git, editor swap files)
    try:
        root = root.resolve()
        candidate = (root / relative).resolve()
        if not candidate.is_relative_to(root):
            raise RefusedPath("outside the served folder")  # e.g. a symlink pointing out
        if not candidate.is_file():
            return None
    except OSError:
        return None  # a name the OS cannot open (ENAMETOOLONG, ELOOP, EACCES): no such file
    return candidate
