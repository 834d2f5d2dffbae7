"""The HTTP handler: BloomRequestHandler answers one request of a connection whose head the
waiting room has read, GET and HEAD with a file of a known type (each with an explicit
Content-Type, nothing cached, so an edit is seen on reload), a one-line plain-text error
(the standard handler's own refusals too: send_error), or the live-reload stream. The request
line and headers must all be in within the server's header timeout however a client trickles
them (_RequestReader); a target over MAX_TARGET_LENGTH gets 414; a Host DNS rebinding could
forge gets 403; a --verbose log line quotes at most LOG_LINE_LENGTH characters of a request.

Uses request_checks (the Host check, the target to a file) and live_reload (the stream);
its server (listener.BloomServer) gives the folders, the timeouts and the watcher."""

from __future__ import annotations

import socket
import sys
import time
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler

from .live_reload import EVENTS_PATH, LIVE_RELOAD_HEADER, MAX_EVENT_STREAMS, write_events
from .request_checks import RefusedPath, host_is_allowed, resolve_request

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
MAX_TARGET_LENGTH = 8192  # bytes of request target; longer is 414 (browsers send far less)
LOG_LINE_LENGTH = 200  # a --verbose log line quotes at most this much of a request


class _RequestReader:
    """A connection's request head: what the waiting room read of it, then the socket's reads,
    each waiting at most the idle timeout and, while a deadline is set, no later than it (a
    client trickling a header line now and then cannot hold a handler). Reads no further than
    it must for the lines asked; pending() is what it read beyond them (a pipelined request)."""

    def __init__(self, sock: socket.socket, buffer: bytes, idle_timeout: float, deadline: float | None):
        self._sock = sock
        self._buffer = bytearray(buffer)
        self._idle = idle_timeout
        self.deadline = deadline  # time.monotonic() by which the reads must end
        self.closed = False

    def readline(self, limit: int = -1) -> bytes:
        while True:
            end = self._buffer.find(b"\n")
            if end >= 0 and (limit < 0 or end < limit):
                return self._take(end + 1)
            if 0 <= limit <= len(self._buffer):
                return self._take(limit)
            chunk = self._recv()
            if not chunk:
                return self._take(len(self._buffer))
            self._buffer += chunk

    def _take(self, count: int) -> bytes:
        line = bytes(self._buffer[:count])
        del self._buffer[:count]
        return line

    def _recv(self) -> bytes:
        timeout = self._idle
        if self.deadline is not None:
            timeout = min(timeout, self.deadline - time.monotonic())
            if timeout <= 0:
                raise TimeoutError("the request's headers took too long")
        self._sock.settimeout(timeout)
        return self._sock.recv(16384)

    def pending(self) -> bytes:
        return bytes(self._buffer)

    def close(self) -> None:
        self.closed = True


class _SocketWriter:
    """Writes straight to the socket (an answer is sent as it is written)."""

    def __init__(self, sock: socket.socket):
        self._sock = sock

    def write(self, data) -> int:
        self._sock.sendall(data)
        return len(data)

    def flush(self) -> None:
        pass


class BloomRequestHandler(BaseHTTPRequestHandler):
    """One request a turn (request: a waiting.Waiting, its head in): between requests a kept-
    alive connection goes back to the waiting room and holds no thread."""

    server_version = "BloomPassage"
    sys_version = ""
    protocol_version = "HTTP/1.1"

    def setup(self):
        waiting = self.request
        self.connection = waiting.sock
        self.connection.settimeout(self.server.idle_timeout)  # the answer's writes
        # The request line and headers have the header timeout from when the connection began
        # waiting for them; the body-less methods served here read nothing after them.
        self.rfile = _RequestReader(
            waiting.sock, bytes(waiting.buffer), self.server.idle_timeout, waiting.since + self.server.header_timeout
        )
        self.wfile = _SocketWriter(waiting.sock)

    def handle(self):
        self.close_connection = True
        self.handle_one_request()

    def finish(self):
        pass  # the server closes the connection, or lets it wait for the next request

    def parse_request(self) -> bool:
        if not super().parse_request():
            return False
        self.rfile.deadline = None
        self.connection.settimeout(self.server.idle_timeout)  # the answer's writes: the idle timeout again
        if len(self.path) > MAX_TARGET_LENGTH:
            self.close_connection = True  # one log line (send_error would add a second)
            self._send_text(
                HTTPStatus.REQUEST_URI_TOO_LONG,
                f"the request target is over {MAX_TARGET_LENGTH} bytes",
                self.command == "HEAD",
            )
            return False
        return True

    def send_error(self, code, message=None, explain=None):
        """The standard handler's own refusals (a bad request line 400, a request line over 64 KiB
        414, too many or too long headers 431, an unknown method 501, a bad version 505) in
        one text line like every other answer here, not an HTML page; the connection closes."""
        status = HTTPStatus(code)
        self.close_connection = True
        if self.request_version == "HTTP/0.9":  # a line it could not read: still a status line and headers
            self.request_version = "HTTP/1.0"
        text = " ".join(str(message or status.description).split())
        if len(text) > LOG_LINE_LENGTH:
            text = text[:LOG_LINE_LENGTH] + "..."
        self._send_text(status, text, self.command == "HEAD")

    def log_message(self, format, *args):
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
        if self.close_connection:
            self.send_header("Connection", "close")
        if self.server.watcher is not None:
            self.send_header(LIVE_RELOAD_HEADER, EVENTS_PATH)  # the page opens the stream only then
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
            self._send_text(
                HTTPStatus.FORBIDDEN,
                f"this server answers only to loopback names and IP addresses, not Host {host!r}",
                head,
            )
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
            self._send_text(
                HTTPStatus.SERVICE_UNAVAILABLE, f"more than {MAX_EVENT_STREAMS} pages hold live-reload streams", head
            )
            return
        try:
            self._send_event_headers()
            write_events(self.wfile, watcher)
        finally:
            self.server.event_streams.release()

    def _send_event_headers(self) -> None:
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", "text/event-stream; charset=utf-8")
        self.send_header("Cache-Control", NO_CACHE)
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True

    def do_GET(self):
        self._serve(head=False)

    def do_HEAD(self):
        self._serve(head=True)
