"""`bloom-passage serve`: the page's development server.

Serves web/ at `/` and shaders/ at `/shaders/`, nothing else: a request path is decoded once,
refused if it holds a NUL, a backslash or a `..` segment, and the file it names must resolve
(symlinks followed) inside the folder it is served from. Only known file types are served,
each with an explicit Content-Type, and nothing is cached, so an edit is seen on reload.

Live reload: `/__bloom/events` is a Server-Sent Events stream, announced to the page by an
`X-Bloom-Live-Reload` header on every response (a static host has neither). A watcher thread polls the two
folders; a shader change sends `event: shaders` (the page recompiles and keeps its camera),
a page change sends `event: page` (the page reloads from the state in its URL).

A quiet server: only Host names that cannot be DNS-rebound are answered (loopback names, IP
literals, the --host given; others get 403, as Vite and webpack-dev-server do); a connection
that sends nothing for IDLE_TIMEOUT_SECONDS is closed (the event stream sends keep-alives, so
it stays), and so is one that has not finished a request's headers HEADER_TIMEOUT_SECONDS after
it began waiting for them, however it trickles them in; a target over MAX_TARGET_LENGTH gets
414, a name the OS cannot open (a segment over 255 bytes) 404; at most MAX_CONNECTIONS are served at once (the rest wait in the listen backlog);
a client that goes away is not an error, and nothing prints a traceback unless --verbose.
"""

from __future__ import annotations

import errno
import io
import ipaddress
import json
import socket
import sys
import threading
import time
import traceback
import webbrowser
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import unquote, urlsplit

from .cliutil import add_verbose_argument, host_name, port_number
from .resources import ShaderFolderError, shader_dir, web_dir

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
IDLE_TIMEOUT_SECONDS = 10.0  # a connection silent this long is closed (a browser reconnects)
HEADER_TIMEOUT_SECONDS = 10.0  # a request line and headers not all in by then: closed (slowloris)
MAX_TARGET_LENGTH = 8192     # bytes of request target; longer is 414 (browsers send far less)
LOG_LINE_LENGTH = 200        # a --verbose log line quotes at most this much of a request
MAX_CONNECTIONS = 128        # handler threads at once; 3000 idle sockets once cost 3003 threads
MAX_EVENT_STREAMS = 32       # open pages with live reload; each holds one connection
LOOPBACK_NAMES = ("localhost",)


def host_is_allowed(header: str | None, extra_names: tuple[str, ...] = ()) -> bool:
    """Whether a request's Host header is one DNS rebinding cannot forge: a loopback name
    (localhost, *.localhost), an IP literal (a rebinding needs a DNS name), or one of
    extra_names (the --host given). No header at all (HTTP/1.0) is allowed: a browser
    always sends one."""
    if header is None:
        return True
    text = header.strip().lower()
    if text.startswith("["):                                  # [v6]:port
        name = text[1:text.find("]")] if "]" in text else ""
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


def address_family(host: str, port: int) -> socket.AddressFamily:
    """IPv4 where the host has an IPv4 address (localhost stays 127.0.0.1), else IPv6
    (::1, ::, a v6-only name)."""
    try:
        families = {info[0] for info in socket.getaddrinfo(host, port, type=socket.SOCK_STREAM,
                                                            flags=socket.AI_PASSIVE)}
    except (socket.gaierror, UnicodeError):
        return socket.AF_INET                      # binding reports the real problem
    if socket.AF_INET in families or socket.AF_INET6 not in families:
        return socket.AF_INET
    return socket.AF_INET6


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
    try:
        root = root.resolve()
        candidate = (root / relative).resolve()
        if not candidate.is_relative_to(root):
            raise RefusedPath("outside the served folder")  # e.g. a symlink pointing out
        if not candidate.is_file():
            return None
    except OSError:
        return None              # a name the OS cannot open (ENAMETOOLONG, ELOOP, EACCES): no such file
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


class _DeadlineReader(io.RawIOBase):
    """A socket's reads, each waiting at most the idle timeout and, while a deadline is set,
    no later than it: a client trickling a header line now and then cannot hold a slot."""

    def __init__(self, sock: socket.socket, idle_timeout: float):
        self._sock = sock
        self._idle = idle_timeout
        self.deadline: float | None = None      # time.monotonic() by which the reads must end

    def readable(self) -> bool:
        return True

    def readinto(self, buffer) -> int:
        timeout = self._idle
        if self.deadline is not None:
            timeout = min(timeout, self.deadline - time.monotonic())
            if timeout <= 0:
                raise TimeoutError("the request's headers took too long")
        self._sock.settimeout(timeout)
        return self._sock.recv_into(buffer)


class BloomRequestHandler(BaseHTTPRequestHandler):
    server_version = "BloomPassage"
    sys_version = ""
    protocol_version = "HTTP/1.1"

    def setup(self):
        self.timeout = self.server.idle_timeout     # StreamRequestHandler sets it on the socket
        super().setup()
        self._reader = _DeadlineReader(self.connection, self.server.idle_timeout)
        self.rfile = io.BufferedReader(self._reader)

    def handle_one_request(self):
        # The request line and headers have HEADER_TIMEOUT_SECONDS in all; the body-less
        # methods served here read nothing after them.
        self._reader.deadline = time.monotonic() + self.server.header_timeout
        try:
            super().handle_one_request()
        finally:
            self._reader.deadline = None

    def parse_request(self) -> bool:
        if not super().parse_request():
            return False
        self._reader.deadline = None
        self.connection.settimeout(self.server.idle_timeout)   # the answer's writes: the idle timeout again
        if len(self.path) > MAX_TARGET_LENGTH:
            self.close_connection = True        # one log line (send_error would add a second)
            self._send_text(HTTPStatus.REQUEST_URI_TOO_LONG, f"the request target is over "
                            f"{MAX_TARGET_LENGTH} bytes", self.command == "HEAD")
            return False
        return True

    def log_message(self, format, *args):  # noqa: A002 - http.server API
        if self.server.verbose:
            text = (format % args).replace("\n", " ")
            if len(text) > LOG_LINE_LENGTH:
                text = text[:LOG_LINE_LENGTH] + f"... ({len(text)} characters)"
            sys.stderr.write(f"{self.address_string()} {text}\n")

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
        host = self.headers.get("Host")
        if not host_is_allowed(host, self.server.host_names):
            # DNS rebinding: a page on evil.example whose name now points here.
            self._send_text(HTTPStatus.FORBIDDEN, f"this server answers only to loopback names and IP "
                                                  f"addresses, not Host {host!r}", head)
            return
        if self.path.split("?", 1)[0] == EVENTS_PATH:
            self._stream_events(head)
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

    def _stream_events(self, head: bool) -> None:
        watcher = self.server.watcher
        if watcher is None:
            self._send_text(HTTPStatus.NOT_FOUND, "live reload is off", head)
            return
        if head:
            self._send_event_headers()
            return
        if not self.server.event_streams.acquire(blocking=False):
            self._send_text(HTTPStatus.SERVICE_UNAVAILABLE,
                            f"more than {MAX_EVENT_STREAMS} pages hold live-reload streams", head)
            return
        try:
            self._send_event_headers()
            self._send_events(watcher)
        finally:
            self.server.event_streams.release()

    def _send_event_headers(self) -> None:
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", "text/event-stream; charset=utf-8")
        self.send_header("Cache-Control", NO_CACHE)
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True

    def _send_events(self, watcher: "FolderWatcher") -> None:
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
        except OSError:
            pass            # the page went away, or stopped reading for IDLE_TIMEOUT_SECONDS

    def do_GET(self):  # noqa: N802 - http.server API
        self._serve(head=False)

    def do_HEAD(self):  # noqa: N802 - http.server API
        self._serve(head=True)


class BloomServer(ThreadingHTTPServer):
    daemon_threads = True
    request_queue_size = 256          # 200 simultaneous connections must not be refused
    allow_reuse_address = True

    def __init__(self, address, web_root: Path, shader_root: Path, live_reload: bool = True,
                 verbose: bool = False, idle_timeout: float = IDLE_TIMEOUT_SECONDS,
                 header_timeout: float = HEADER_TIMEOUT_SECONDS, max_connections: int = MAX_CONNECTIONS):
        self.web_root = Path(web_root)
        self.shader_root = Path(shader_root)
        self.verbose = verbose
        self.idle_timeout = idle_timeout
        self.header_timeout = header_timeout
        self.watcher = None
        self.address_family = address_family(address[0], address[1])
        self.host_names = (str(address[0]).strip("[]").lower(),)
        self.event_streams = threading.BoundedSemaphore(MAX_EVENT_STREAMS)
        self._slots = threading.BoundedSemaphore(max_connections)
        self._slot_holders: set = set()          # requests that hold a slot
        self._slot_lock = threading.Lock()
        self._closing = threading.Event()
        super().__init__(address, BloomRequestHandler)
        if live_reload:
            self.watcher = FolderWatcher({"shaders": self.shader_root, "page": self.web_root}).start()

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        if ":" in host:
            host = f"[{host}]"
        return f"http://{host}:{port}/"

    @property
    def is_loopback(self) -> bool:
        try:
            return ipaddress.ip_address(self.server_address[0]).is_loopback
        except ValueError:
            return False

    def process_request(self, request, client_address):
        # A thread per connection, at most max_connections at once: beyond that the accept
        # loop waits for one to finish (idle ones time out) and the backlog holds the rest.
        while not self._slots.acquire(timeout=0.2):
            if self._closing.is_set():
                self.shutdown_request(request)
                return
        with self._slot_lock:
            self._slot_holders.add(request)
        try:
            super().process_request(request, client_address)
        except BaseException:
            # The thread may have started before this (a Ctrl-C arriving while start() waits
            # for it): whichever of the two comes first gives the slot back, once, and the
            # KeyboardInterrupt goes on up (a second release would replace it by a ValueError
            # that handle_error swallows, and the server would not stop).
            self._release_slot(request)
            raise

    def process_request_thread(self, request, client_address):
        try:
            super().process_request_thread(request, client_address)
        finally:
            self._release_slot(request)

    def _release_slot(self, request) -> None:
        with self._slot_lock:
            if request not in self._slot_holders:
                return
            self._slot_holders.discard(request)
        self._slots.release()

    def handle_error(self, request, client_address):
        """A client that went away (reset, broken pipe, timed out) is not an error: one line
        with --verbose, else nothing. Anything else is one line; --verbose adds the traceback."""
        error = sys.exc_info()[1]
        client = client_address[0] if client_address else "?"
        if isinstance(error, (ConnectionError, TimeoutError)):
            if self.verbose:
                sys.stderr.write(f"{client} went away ({type(error).__name__})\n")
            return
        sys.stderr.write(f"bloom-passage serve: error answering {client}: {type(error).__name__}: {error}\n")
        if self.verbose:
            traceback.print_exc()

    def shutdown(self) -> None:
        self._closing.set()
        super().shutdown()

    def server_close(self) -> None:
        self._closing.set()
        if self.watcher is not None:
            self.watcher.stop()
        super().server_close()


def make_server(host: str = "127.0.0.1", port: int = 8000, web_root: Path | None = None,
                shader_root: Path | None = None, live_reload: bool = True,
                verbose: bool = False, **limits) -> BloomServer:
    """A bound server (not yet serving); port 0 picks a free port (see .url). limits:
    idle_timeout, header_timeout, max_connections (BloomServer)."""
    return BloomServer((host, port), web_root or web_dir(), shader_root or shader_dir(),
                       live_reload=live_reload, verbose=verbose, **limits)


def run_serve(args) -> int:
    try:                                   # the folders first: a missing one is not a port problem
        web_root, shader_root = web_dir(), shader_dir()
    except ShaderFolderError as exc:
        sys.stderr.write(f"bloom-passage serve: error: {exc}\n")
        return 1
    try:
        server = make_server(args.host, args.port, web_root, shader_root, verbose=args.verbose)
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
        if not server.is_loopback:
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
                   help="address or name to bind (default 127.0.0.1, this machine only; ::1 for IPv6). "
                        "Requests must name a loopback host, an IP address or this --host")
    p.add_argument("--port", type=port_number, default=8000,
                   help="port (default 8000; 0 picks a free one)")
    p.add_argument("--open", action="store_true", help="open the page in the default browser")
    add_verbose_argument(p, "log every request and every client that goes away to stderr, and print "
                            "the traceback of any error")
    p.set_defaults(func=run_serve)
