"""`bloom-passage serve`: the page's development server, one job a module.

Serves web/ at `/` and shaders/ at `/shaders/`, nothing else (request_checks: a request path
is decoded once, refused if it holds a NUL, a backslash or a `..` segment, and the file it
names must resolve, symlinks followed, inside the folder it is served from). Only known file
types are served, each with an explicit Content-Type, and nothing is cached, so an edit is
seen on reload (handler).

Live reload (live_reload): `/__bloom/events` is a Server-Sent Events stream, announced to the
page by an `X-Bloom-Live-Reload` header on every response (a static host has neither). A
watcher thread polls the two folders; a shader change sends `event: shaders` (the page
recompiles and keeps its camera), a page change sends `event: page` (the page reloads from
the state in its URL).

A quiet server (listener, waiting, handler): only Host names that cannot be DNS-rebound are
answered (loopback names, IP literals, the --host given; others get 403, as Vite and
webpack-dev-server do); a connection waits for its request in the waiting room, on one
selector thread, holding no handler, so idle and slow clients cannot hold the handlers working
clients need; there, one that sends nothing for IDLE_TIMEOUT_SECONDS is closed, and so is one
that has not finished a request's headers HEADER_TIMEOUT_SECONDS after it began waiting for
them, however it trickles them in, and when MAX_WAITING_CONNECTIONS wait, the one waiting
longest makes room for a new one (the event stream sends keep-alives and holds its handler);
at most MAX_CONNECTIONS requests are answered at once (the rest queue for a handler); every
error is one text line (the standard handler's 400, 414, 431, 501 and 505 too); a target over
MAX_TARGET_LENGTH gets 414, a name the OS cannot open (a segment over 255 bytes) 404; a
client that goes away is not an error, and nothing prints a traceback unless --verbose. The
subcommand itself, its port and folder checks: command.

Every public name of the modules is importable from here.
"""

from .command import register, run_serve
from .handler import CONTENT_TYPES, LOG_LINE_LENGTH, MAX_TARGET_LENGTH, NO_CACHE, BloomRequestHandler
from .listener import (
    HEADER_TIMEOUT_SECONDS,
    IDLE_TIMEOUT_SECONDS,
    MAX_CONNECTIONS,
    MAX_WAITING_CONNECTIONS,
    BloomServer,
    address_family,
    make_server,
    waiting_capacity,
)
from .live_reload import (
    EVENTS_PATH,
    KEEPALIVE_SECONDS,
    LIVE_RELOAD_HEADER,
    MAX_EVENT_STREAMS,
    POLL_SECONDS,
    FolderWatcher,
    write_events,
)
from .request_checks import LOOPBACK_NAMES, SHADER_PREFIX, RefusedPath, host_is_allowed, request_path, resolve_request
from .waiting import MAX_HEAD_BYTES, WaitingRoom

__all__ = [
    "CONTENT_TYPES",
    "EVENTS_PATH",
    "HEADER_TIMEOUT_SECONDS",
    "IDLE_TIMEOUT_SECONDS",
    "KEEPALIVE_SECONDS",
    "LIVE_RELOAD_HEADER",
    "LOG_LINE_LENGTH",
    "LOOPBACK_NAMES",
    "MAX_CONNECTIONS",
    "MAX_EVENT_STREAMS",
    "MAX_HEAD_BYTES",
    "MAX_TARGET_LENGTH",
    "MAX_WAITING_CONNECTIONS",
    "NO_CACHE",
    "POLL_SECONDS",
    "SHADER_PREFIX",
    "BloomRequestHandler",
    "BloomServer",
    "FolderWatcher",
    "RefusedPath",
    "WaitingRoom",
    "address_family",
    "host_is_allowed",
    "make_server",
    "register",
    "request_path",
    "resolve_request",
    "run_serve",
    "waiting_capacity",
    "write_events",
]
