"""The listening server: BloomServer (a ThreadingHTTPServer of BloomRequestHandler) binds
IPv4 where the host has an IPv4 address, else IPv6 (address_family), serves at most
MAX_CONNECTIONS connections at once (the rest wait in the listen backlog), closes a
connection silent for IDLE_TIMEOUT_SECONDS or whose headers are not in after
HEADER_TIMEOUT_SECONDS, runs the live-reload watcher over web/ and shaders/, and treats a
client that goes away as no error (one line with --verbose). make_server builds one bound
and not yet serving.

Uses handler (the requests), live_reload (the watcher, the stream limit) and resources
(the folders served by default)."""

from __future__ import annotations

import ipaddress
import socket
import sys
import threading
import traceback
from http.server import ThreadingHTTPServer
from pathlib import Path

from ..resources import shader_dir, web_dir
from .handler import BloomRequestHandler
from .live_reload import MAX_EVENT_STREAMS, FolderWatcher

IDLE_TIMEOUT_SECONDS = 10.0  # a connection silent this long is closed (a browser reconnects)
HEADER_TIMEOUT_SECONDS = 10.0  # a request line and headers not all in by then: closed (slowloris)
MAX_CONNECTIONS = 128  # handler threads at once; 3000 idle sockets once cost 3003 threads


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


class BloomServer(ThreadingHTTPServer):
    daemon_threads = True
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
        self._slots = threading.BoundedSemaphore(max_connections)
        self._slot_holders: set = set()  # requests that hold a slot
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
    idle_timeout, header_timeout, max_connections (BloomServer)."""
    return BloomServer(
        (host, port),
        web_root or web_dir(),
        shader_root or shader_dir(),
        live_reload=live_reload,
        verbose=verbose,
        **limits,
    )
