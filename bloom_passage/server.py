"""`bloom-passage serve`: the page's development server.

Serves web/ at `/` and shaders/ at `/shaders/`, nothing else: a request path is decoded once,
refused if it holds a NUL, a backslash or a `..` segment, and the file it names must resolve
(symlinks followed) inside the folder it is served from. Only known file types are served,
each with an explicit Content-Type, and nothing is cached, so an edit is seen on reload.

Live reload: `/__bloom/events` is a Server-Sent Events stream, announced to the page by an
`X-Bloom-Live-Reload` header on every response (a static host has neither). A watcher thread polls the two
folders; a shader change sends `event: shaders` (the page recompiles and keeps its camera),
a page change sends `event: page` (the page reloads from the state in its URL).
"""

from __future__ import annotations

import errno
import json
import sys
import threading
import webbrowser
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import unquote, urlsplit

from .cliutil import host_name, port_number
from .resources import shader_dir, web_dir

CONTENT_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".mjs": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".json": "application/json; charset=utf-8",
    ".glsl": "text/plain; charset=utf-8",
    ".vert": "text/plain; charset=utf-8",
    ".frag": "text/plain; charset=utf-8",
    ".png": "image/png",
    ".svg": "image/svg+xml",
}
NO_CACHE = "no-store, no-cache, must-revalidate, max-age=0"
EVENTS_PATH = "/__bloom/events"
LIVE_RELOAD_HEADER = "X-Bloom-Live-Reload"
SHADER_PREFIX = "/shaders/"
POLL_SECONDS = 0.25          # a saved file shows in the page within about this
KEEPALIVE_SECONDS = 15.0     # SSE comment so idle proxies and the browser keep the stream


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
        root, relative = shader_root, decoded[len(SHADER_PREFIX):]
    else:
        root, relative = web_root, decoded[1:]
    if relative == "" and root is web_root:
        relative = "index.html"
    if relative == "" or relative.endswith("/"):
        return None                                   # no directory listings
    if any(segment.startswith(".") for segment in relative.split("/")):
        return None                                   # no dotfiles (.git, editor swap files)
    root = root.resolve()
    candidate = (root / relative).resolve()
    if not candidate.is_relative_to(root):
        raise RefusedPath("outside the served folder")  # e.g. a symlink pointing out
    if not candidate.is_file():
        return None
    return candidate


class FolderWatcher:
    """Polls folders for changed files; waiters learn which group changed."""

    def __init__(self, groups: dict[str, Path], interval: float = POLL_SECONDS):
        self.groups = groups
        self.interval = interval
        self.version = 0
        self.last_change: tuple[str, list[str]] | None = None
        self._condition = threading.Condition()
        self._stop = threading.Event()
        self._fingerprints = {name: self._fingerprint(folder) for name, folder in groups.items()}
        self._thread = threading.Thread(target=self._run, name="bloom-watch", daemon=True)

    @staticmethod
    def _fingerprint(folder: Path) -> dict[str, tuple[int, int]]:
        prints = {}
        for path in folder.rglob("*"):
            try:
                if path.is_file():
                    stat = path.stat()
                    prints[str(path.relative_to(folder))] = (stat.st_mtime_ns, stat.st_size)
            except OSError:
                continue                               # removed while we looked
        return prints

    def start(self) -> "FolderWatcher":
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        with self._condition:
            self._condition.notify_all()

    @property
    def stopped(self) -> bool:
        return self._stop.is_set()

    def _run(self) -> None:
        while not self._stop.wait(self.interval):
            for name, folder in self.groups.items():
                current = self._fingerprint(folder)
                previous = self._fingerprints[name]
                if current != previous:
                    changed = sorted(k for k in current.keys() | previous.keys()
                                     if current.get(k) != previous.get(k))
                    self._fingerprints[name] = current
                    with self._condition:
                        self.version += 1
                        self.last_change = (name, changed)
                        self._condition.notify_all()

    def wait(self, seen: int, timeout: float) -> tuple[int, tuple[str, list[str]] | None]:
        with self._condition:
            self._condition.wait_for(lambda: self.version != seen or self.stopped, timeout)
            return self.version, self.last_change


class BloomRequestHandler(BaseHTTPRequestHandler):
    server_version = "BloomPassage"
    sys_version = ""
    protocol_version = "HTTP/1.1"

    def log_message(self, format, *args):  # noqa: A002 - http.server API
        if self.server.verbose:
            sys.stderr.write(f"{self.address_string()} {format % args}\n")

    def _send_headers(self, status: HTTPStatus, content_type: str, length: int | None) -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        if length is not None:
            self.send_header("Content-Length", str(length))
        self.send_header("Cache-Control", NO_CACHE)
        self.send_header("Pragma", "no-cache")
        self.send_header("Expires", "0")
        self.send_header("X-Content-Type-Options", "nosniff")
        if self.server.watcher is not None:
            self.send_header(LIVE_RELOAD_HEADER, EVENTS_PATH)   # the page opens the stream only then
        self.end_headers()

    def _send_text(self, status: HTTPStatus, text: str, head: bool) -> None:
        body = f"{status.value} {status.phrase}: {text}\n".encode()
        self._send_headers(status, "text/plain; charset=utf-8", len(body))
        if not head:
            self.wfile.write(body)

    def _serve(self, head: bool) -> None:
        if self.path.split("?", 1)[0] == EVENTS_PATH and not head:
            self._stream_events()
            return
        try:
            target = resolve_request(self.path, self.server.web_root, self.server.shader_root)
        except (RefusedPath, UnicodeDecodeError):
            self._send_text(HTTPStatus.BAD_REQUEST, "this path is not served", head)
            return
        if target is None:
            self._send_text(HTTPStatus.NOT_FOUND, "no such file", head)
            return
        content_type = CONTENT_TYPES.get(target.suffix.lower())
        if content_type is None:
            self._send_text(HTTPStatus.NOT_FOUND, "this file type is not served", head)
            return
        try:
            body = target.read_bytes()
        except OSError:
            self._send_text(HTTPStatus.NOT_FOUND, "no such file", head)
            return
        self._send_headers(HTTPStatus.OK, content_type, len(body))
        if not head:
            self.wfile.write(body)

    def _stream_events(self) -> None:
        watcher = self.server.watcher
        if watcher is None:
            self._send_text(HTTPStatus.NOT_FOUND, "live reload is off", head=False)
            return
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", "text/event-stream; charset=utf-8")
        self.send_header("Cache-Control", NO_CACHE)
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True
        seen = watcher.version
        try:
            self.wfile.write(b"retry: 1000\n: live reload\n\n")
            self.wfile.flush()
            while not watcher.stopped:
                version, change = watcher.wait(seen, KEEPALIVE_SECONDS)
                if watcher.stopped:
                    break
                if version != seen and change is not None:
                    seen = version
                    group, files = change
                    data = json.dumps({"version": version, "files": files})
                    self.wfile.write(f"event: {group}\ndata: {data}\n\n".encode())
                else:
                    self.wfile.write(b": keep-alive\n\n")
                self.wfile.flush()
        except (BrokenPipeError, ConnectionResetError):
            pass                                          # the page went away

    def do_GET(self):  # noqa: N802 - http.server API
        self._serve(head=False)

    def do_HEAD(self):  # noqa: N802 - http.server API
        self._serve(head=True)


class BloomServer(ThreadingHTTPServer):
    daemon_threads = True
    request_queue_size = 256          # 200 simultaneous connections must not be refused
    allow_reuse_address = True

    def __init__(self, address, web_root: Path, shader_root: Path, live_reload: bool = True,
                 verbose: bool = False):
        self.web_root = Path(web_root)
        self.shader_root = Path(shader_root)
        self.verbose = verbose
        self.watcher = None
        super().__init__(address, BloomRequestHandler)
        if live_reload:
            self.watcher = FolderWatcher({"shaders": self.shader_root, "page": self.web_root}).start()

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        if ":" in host:
            host = f"[{host}]"
        return f"http://{host}:{port}/"

    def server_close(self) -> None:
        if self.watcher is not None:
            self.watcher.stop()
        super().server_close()


def make_server(host: str = "127.0.0.1", port: int = 8000, web_root: Path | None = None,
                shader_root: Path | None = None, live_reload: bool = True,
                verbose: bool = False) -> BloomServer:
    """A bound server (not yet serving); port 0 picks a free port (see .url)."""
    return BloomServer((host, port), web_root or web_dir(), shader_root or shader_dir(),
                       live_reload=live_reload, verbose=verbose)


def run_serve(args) -> int:
    try:
        server = make_server(args.host, args.port, verbose=args.verbose)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            sys.stderr.write(f"bloom-passage serve: error: port {args.port} on {args.host} is already "
                             "in use (stop the other server, or pick another with --port; "
                             "--port 0 picks a free one)\n")
        else:
            reason = exc.strerror or str(exc)
            sys.stderr.write(f"bloom-passage serve: error: cannot listen on {args.host}:{args.port}: "
                             f"{reason}\n")
        return 1
    url = server.url
    try:                                   # Ctrl-C can land anywhere from here on
        print(f"Serving Bloom Passage at {url}  (web/ and shaders/, live reload on; Ctrl-C stops)",
              flush=True)
        if args.host not in ("127.0.0.1", "localhost", "::1"):
            print(f"note: {args.host} is not loopback; other machines on the network can load the page",
                  flush=True)
        if args.open:
            threading.Thread(target=webbrowser.open, args=(url,), daemon=True).start()
        server.serve_forever(poll_interval=0.2)
    except KeyboardInterrupt:
        print("stopped", flush=True)
    finally:
        server.server_close()
    return 0


def register(sub) -> None:
    p = sub.add_parser("serve", help="serve the page (web/ and shaders/) with live reload",
                       description="Serve the page on a loopback address with shader live reload.")
    p.add_argument("--host", type=host_name, default="127.0.0.1",
                   help="address to bind (default 127.0.0.1, this machine only)")
    p.add_argument("--port", type=port_number, default=8000,
                   help="port (default 8000; 0 picks a free one)")
    p.add_argument("--open", action="store_true", help="open the page in the default browser")
    p.add_argument("--verbose", action="store_true", help="log every request to stderr")
    p.set_defaults(func=run_serve)
