"""The waiting room: connections that have not yet sent a whole request head wait here, on one
thread's selector, and hold no handler thread. A connection leaves when its head is in (a
blank line, or MAX_HEAD_BYTES read: the handler then answers 414 or 431 as the head deserves)
and is handed to the server's handlers; it is closed when it sends nothing for the idle
timeout, when its head is not in by the header timeout after it began to wait (however it
trickles it), when the client closes it, or, the room being full, when it has waited longest
and a new connection comes in. A kept-alive connection comes back here between requests.

So idle and slow clients cost a file descriptor each, not a thread, and cannot hold the
handlers working clients need. Uses only the standard library."""

from __future__ import annotations

import collections
import selectors
import socket
import sys
import threading
import time

MAX_HEAD_BYTES = 65536  # read here at most; a head still not complete is the handler's to refuse
_READ_SIZE = 16384


class Waiting:
    """A connection in the room: its socket, its client, what it has sent, and its clock."""

    __slots__ = ("_scanned", "address", "buffer", "last", "since", "sock")

    def __init__(self, sock: socket.socket, address, buffer: bytes = b""):
        self.sock = sock
        self.address = address
        self.buffer = bytearray(buffer)
        self.since = self.last = time.monotonic()  # began waiting; last heard from
        self._scanned = 0  # no blank line before this: a head trickled a byte at a time costs linear time

    @property
    def head_is_in(self) -> bool:
        start = max(0, self._scanned - 2)
        self._scanned = len(self.buffer)
        return (
            self.buffer.find(b"\n\r\n", start) >= 0
            or self.buffer.find(b"\n\n", start) >= 0
            or len(self.buffer) >= MAX_HEAD_BYTES
        )


class WaitingRoom:
    """The room and its thread. `server` gives idle_timeout, header_timeout and verbose (read
    at each use, so they may change while serving); `ready(waiting)` takes a connection whose
    head is in. At most `capacity` wait at once."""

    def __init__(self, server, ready, capacity: int):
        self._server = server
        self._ready = ready
        self.capacity = capacity
        self._selector = selectors.DefaultSelector()
        self._wake_read, self._wake_write = socket.socketpair()
        self._wake_read.setblocking(False)
        self._wake_write.setblocking(False)
        self._selector.register(self._wake_read, selectors.EVENT_READ)
        self._incoming: collections.deque[Waiting] = collections.deque()
        self._waiting: dict[socket.socket, Waiting] = {}
        self._stopped = threading.Event()
        self._thread = threading.Thread(target=self._run, name="bloom-waiting", daemon=True)
        self._thread.start()

    def __len__(self) -> int:
        return len(self._waiting) + len(self._incoming)

    def admit(self, sock: socket.socket, address, buffer: bytes = b"") -> None:
        """Let a connection in (from any thread): `buffer`, what it has sent beyond its last request."""
        if self._stopped.is_set():
            _close(sock)
            return
        self._incoming.append(Waiting(sock, address, buffer))
        self._wake()

    def close(self) -> None:
        """Stop the thread and close every connection still waiting."""
        self._stopped.set()
        self._wake()
        if self._thread is not threading.current_thread():
            self._thread.join(5)

    def _wake(self) -> None:
        try:
            self._wake_write.send(b"\0")
        except (BlockingIOError, OSError):
            pass  # already awake, or closed

    def _run(self) -> None:
        try:
            while not self._stopped.is_set():
                for key, _ in self._selector.select(self._next_timeout()):
                    if key.fileobj is self._wake_read:
                        self._drain_wake()
                    else:
                        self._read(key.data)
                self._take_incoming()
                self._expire()
        finally:
            for waiting in list(self._waiting.values()) + list(self._incoming):
                _close(waiting.sock)
            self._waiting.clear()
            self._incoming.clear()
            self._selector.close()
            self._wake_read.close()
            self._wake_write.close()

    def _drain_wake(self) -> None:
        try:
            while self._wake_read.recv(4096):
                pass
        except (BlockingIOError, OSError):
            pass

    def _deadline(self, waiting: Waiting) -> float:
        return min(waiting.last + self._server.idle_timeout, waiting.since + self._server.header_timeout)

    def _next_timeout(self) -> float | None:
        if not self._waiting:
            return None
        return max(0.0, min(self._deadline(w) for w in self._waiting.values()) - time.monotonic())

    def _take_incoming(self) -> None:
        while self._incoming:
            waiting = self._incoming.popleft()
            if waiting.head_is_in:  # a kept-alive connection that already sent its next request
                self._hand_over(waiting, registered=False)
                continue
            if len(self._waiting) >= self.capacity:  # full: the one waiting longest makes room
                oldest = min(self._waiting.values(), key=lambda w: w.last)
                self._drop(oldest, "the waiting room was full")
            try:
                waiting.sock.setblocking(False)
                self._selector.register(waiting.sock, selectors.EVENT_READ, waiting)
            except (OSError, ValueError):
                _close(waiting.sock)
                continue
            self._waiting[waiting.sock] = waiting

    def _read(self, waiting: Waiting) -> None:
        try:
            data = waiting.sock.recv(_READ_SIZE)
        except (BlockingIOError, InterruptedError):
            return
        except OSError:
            data = b""
        if not data:  # the client closed (or reset) the connection
            if waiting.buffer:  # a head followed by the end: the handler answers what there is
                self._hand_over(waiting)
            else:
                self._drop(waiting, None)
            return
        waiting.buffer += data
        waiting.last = time.monotonic()
        if waiting.head_is_in:
            self._hand_over(waiting)

    def _expire(self) -> None:
        now = time.monotonic()
        for waiting in [w for w in self._waiting.values() if self._deadline(w) <= now]:
            idle = now >= waiting.last + self._server.idle_timeout
            self._drop(waiting, "idle" if idle else "its request's head took too long")

    def _unregister(self, waiting: Waiting) -> None:
        if self._waiting.pop(waiting.sock, None) is not None:
            try:
                self._selector.unregister(waiting.sock)
            except (KeyError, ValueError, OSError):
                pass

    def _hand_over(self, waiting: Waiting, registered: bool = True) -> None:
        if registered:
            self._unregister(waiting)
        try:
            waiting.sock.setblocking(True)
        except OSError:
            _close(waiting.sock)
            return
        self._ready(waiting)

    def _drop(self, waiting: Waiting, why: str | None) -> None:
        self._unregister(waiting)
        _close(waiting.sock)
        if why and self._server.verbose:
            client = waiting.address[0] if waiting.address else "?"
            sys.stderr.write(f"{client} closed ({why})\n")


def _close(sock: socket.socket) -> None:
    try:
        sock.close()
    except OSError:
        pass
