"""`bloom-passage serve`: the subcommand (register) and its run (run_serve): the folders are
checked first (a missing one is not a port problem), a port in use or an address that
cannot be bound is one line and exit 1, the URL is printed (with a note when the address is
not loopback), --open opens it in the default browser, and Ctrl-C stops the server.

Uses listener.make_server, resources (the folders) and cliutil (the argument types and
--verbose)."""

from __future__ import annotations

import errno
import sys
import threading
import webbrowser

from ..cliutil import add_verbose_argument, host_name, port_number
from ..resources import ShaderFolderError, shader_dir, web_dir
from .listener import make_server


def run_serve(args) -> int:
    try:  # the folders first: a missing one is not a port problem
        web_root, shader_root = web_dir(), shader_dir()
    except ShaderFolderError as exc:
        sys.stderr.write(f"bloom-passage serve: error: {exc}\n")
        return 1
    try:
        server = make_server(args.host, args.port, web_root, shader_root, verbose=args.verbose)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            sys.stderr.write(
                f"bloom-passage serve: error: port {args.port} on {args.host} is already "
                "in use (stop the other server, or pick another with --port; "
                "--port 0 picks a free one)\n"
            )
        else:
            reason = exc.strerror or str(exc)
            sys.stderr.write(f"bloom-passage serve: error: cannot listen on {args.host}:{args.port}: {reason}\n")
        return 1
    url = server.url
    try:  # Ctrl-C can land anywhere from here on
        print(f"Serving Bloom Passage at {url}  (web/ and shaders/, live reload on; Ctrl-C stops)", flush=True)
        if not server.is_loopback:
            print(f"note: {args.host} is not loopback; other machines on the network can load the page", flush=True)
        if args.open:
            threading.Thread(target=webbrowser.open, args=(url,), daemon=True).start()
        server.serve_forever(poll_interval=0.2)
    except KeyboardInterrupt:
        print("stopped", flush=True)
    finally:
        server.server_close()
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "serve",
        help="serve the page (web/ and shaders/) with live reload",
        description="Serve the page on a loopback address with shader live reload.",
    )
    p.add_argument(
        "--host",
        type=host_name,
        default="127.0.0.1",
        help="address or name to bind (default 127.0.0.1, this machine only; ::1 for IPv6). "
        "Requests must name a loopback host, an IP address or this --host",
    )
    p.add_argument("--port", type=port_number, default=8000, help="port (default 8000; 0 picks a free one)")
    p.add_argument("--open", action="store_true", help="open the page in the default browser")
    add_verbose_argument(
        p, "log every request and every client that goes away to stderr, and print the traceback of any error"
    )
    p.set_defaults(func=run_serve)
