"""The listening server: BloomServer (an HTTPServer of BloomRequestHandler) binds IPv4 where
the host has an IPv4 address, else IPv6 (address_family). Its accept loop only lets each
connection into the waiting room (waiting.WaitingRoom: one selector thread, no thread a
connection), which closes one silent for IDLE_TIMEOUT_SECONDS or whose request head is not in
after HEADER_TIMEOUT_SECONDS, and, holding MAX_WAITING_CONNECTIONS, the one waiting longest
when another comes; a connection whose head is in is answered by one of at most
MAX_CONNECTIONS handler threads (the rest queue for the next free one), then comes back to the
waiting room if kept alive. So idle and slow clients hold no handler: with 300 idle sockets
open a GET is answered at once (it waited 18.5 s when each connection held a thread for the
idle timeout). It runs the live-reload watcher over web/ and shaders/ and treats a client that
goes away as no error (one line with --verbose). make_server builds one bound and not yet
serving.

Uses handler (the requests), waiting (the waiting room), live_reload (the watcher, the stream
limit) and resources (the folders served by default)."""

from __future__ import annotations

import ipaddress
import queue
import resource
import socket
import sys
import threading
import traceback
from http.server import HTTPServer
from pathlib import Path

from ..resources import shader_dir, web_dir
from .handler import BloomRequestHandler
from .live_reload import MAX_EVENT_STREAMS, FolderWatcher
from .waiting import Waiting, WaitingRoom

IDLE_TIMEOUT_SECONDS = 10.0  # a connection silent this long is closed (a browser reconnects)
HEADER_TIMEOUT_SECONDS = 10.0  # a request line and headers not all in by then: closed (slowloris)
MAX_CONNECTIONS = 128  # requests answered at once (handler threads); 3000 idle sockets once cost 3003 threads
# Connections waiting for a request, a file descriptor each and no thread; beyond, the one
# waiting longest is closed. At most half the process's descriptor limit (1024 on many systems).
MAX_WAITING_CONNECTIONS = 1024


def waiting_capacity() -> int:
    """MAX_WAITING_CONNECTIONS, or half the open-file limit where that is lower."""
    soft, _ = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft == resource.RLIM_INFINITY:
        return MAX_WAITING_CONNECTIONS
    return max(16, min(MAX_WAITING_CONNECTIONS, soft // 2))


def address_family(host: str, port: int) -> socket.AddressFamily:
    """IPv4 where the host has an IPv4 address (localhost stays 127.0.0.1), else IPv6
    (::1, ::, a v6-only name)."""
    try:
        families = {
            info[0] for info in socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
        }
    except (socket.gaierror, UnicodeError):
        return socket.AF_INET  # binding reports the real problem
    if socket.AF_INET in families or socket.AF_INET6 not in families:
        return socket.AF_INET
    return socket.AF_INET6


class BloomServer(HTTPServer):
    request_queue_size = 256  # 200 simultaneous connections must not be refused
    allow_reuse_address = True

    def __init__(
        self,
        address,
        web_root: Path,
        shader_root: Path,
        live_reload: bool = True,
        verbose: bool = False,
        idle_timeout: float = IDLE_TIMEOUT_SECONDS,
        header_timeout: float = HEADER_TIMEOUT_SECONDS,
        max_connections: int = MAX_CONNECTIONS,
        max_waiting: int | None = None,
    ):
        self.web_root = Path(web_root)
        self.shader_root = Path(shader_root)
        self.verbose = verbose
        self.idle_timeout = idle_timeout
        self.header_timeout = header_timeout
        self.watcher = None
        self.address_family = address_family(address[0], address[1])
        self.host_names = (str(address[0]).strip("[]").lower(),)
        self.event_streams = threading.BoundedSemaphore(MAX_EVENT_STREAMS)
        self._handlers = _Handlers(max_connections, self._answer)
        self.waiting = WaitingRoom(self, self._handlers.submit, max_waiting or waiting_capacity())
        super().__init__(address, BloomRequestHandler)  # a failed bind calls server_close, which closes both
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
        # The accept loop starts no thread: the connection waits for its request in the
        # waiting room, which hands it to a handler once its head is in.
        self.waiting.admit(request, client_address)

    def _answer(self, waiting: Waiting) -> None:
        """One request on a handler thread, then the connection back to the waiting room
        (kept alive, with whatever it sent beyond the request) or closed."""
        sock = waiting.sock
        try:
            handler = self.RequestHandlerClass(waiting, waiting.address, self)
        except Exception:  # noqa: BLE001 - handle_error says what, in one line
            self.handle_error(sock, waiting.address)
            self.shutdown_request(sock)
            return
        if handler.close_connection:
            self.shutdown_request(sock)
        else:
            self.waiting.admit(sock, waiting.address, handler.rfile.pending())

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

    def server_close(self) -> None:
        if self.watcher is not None:
            self.watcher.stop()  # the event streams end
        super().server_close()
        self.waiting.close()
        self._handlers.close()


class _Handlers:
    """At most `limit` daemon threads running `answer` on what is submitted, started as needed
    and kept for the next; what finds them all busy queues in order."""

    def __init__(self, limit: int, answer):
        self._limit = limit
        self._answer = answer
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._idle = threading.Semaphore(0)
        self._lock = threading.Lock()
        self._count = 0

    def submit(self, item) -> None:
        self._queue.put(item)
        if self._idle.acquire(blocking=False):
            return  # a thread waiting for work takes it
        with self._lock:
            if self._count < self._limit:
                self._count += 1
                threading.Thread(target=self._work, name=f"bloom-request-{self._count}", daemon=True).start()

    def _work(self) -> None:
        while (item := self._queue.get()) is not None:
            try:
                self._answer(item)
            finally:
                self._idle.release()

    def close(self) -> None:
        with self._lock:
            for _ in range(self._count):
                self._queue.put(None)


def make_server(
    host: str = "127.0.0.1",
    port: int = 8000,
    web_root: Path | None = None,
    shader_root: Path | None = None,
    live_reload: bool = True,
    verbose: bool = False,
    **limits,
) -> BloomServer:
    """A bound server (not yet serving); port 0 picks a free port (see .url). limits:
    idle_timeout, header_timeout, max_connections, max_waiting (BloomServer)."""
    return BloomServer(
        (host, port),
        web_root or web_dir(),
        shader_root or shader_dir(),
        live_reload=live_reload,
        verbose=verbose,
        **limits,
    )
