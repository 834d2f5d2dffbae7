"""`bloom-passage serve`: content types, 404s, traversal refused, concurrency, CLI behaviour,
live-reload events, and a quiet server: client aborts, an ignored SIGINT, idle sockets, foreign
Host headers, HEAD on the events path, IPv6 loopback."""

from __future__ import annotations

import http.client
import json
import os
import re
import socket
import struct
import subprocess
import sys
import threading
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from http import HTTPStatus
from urllib.parse import urlsplit

import pytest
from interrupt import Child

from bloom_passage.resources import shader_dir, web_dir
from bloom_passage.server import make_server

SECRET = "TOP-SECRET-NOT-SERVED"


def start(server):
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    thread.start()
    return server


def stop(server):
    server.shutdown()
    server.server_close()


@pytest.fixture(scope="module")
def real_server():
    """The package's own web/ and shaders/."""
    server = start(make_server("127.0.0.1", 0, live_reload=False))
    yield server
    stop(server)


@pytest.fixture
def site(tmp_path):
    """web/ and shaders/ in a temporary tree, with a secret beside them and symlinks out."""
    web = tmp_path / "site" / "web"
    shaders = tmp_path / "site" / "shaders"
    outside = tmp_path / "outside"
    for folder in (web, shaders, outside):
        folder.mkdir(parents=True)
    (tmp_path / "secret.txt").write_text(SECRET)
    (tmp_path / "site" / "secret.json").write_text(json.dumps(SECRET))
    (outside / "secret.js").write_text(SECRET)
    (web / "index.html").write_text("<!doctype html><title>t</title>")
    (web / "main.js").write_text("export {};\n")
    (web / "notes.txt").write_text("plain text is not a served type")
    (web / ".hidden.js").write_text(SECRET)
    (shaders / "manifest.json").write_text("{}")
    (shaders / "common.glsl").write_text("float f();\n")
    (web / "escape.js").symlink_to(outside / "secret.js")
    (web / "outside").symlink_to(outside, target_is_directory=True)
    (shaders / "escape.glsl").symlink_to(tmp_path / "secret.txt")
    (web / "inside.js").symlink_to(web / "main.js")  # a link that stays inside is fine
    server = start(make_server("127.0.0.1", 0, web_root=web, shader_root=shaders, live_reload=True))
    server.paths = {"web": web, "shaders": shaders}
    yield server
    stop(server)


def raw_get(server, target: str, method: str = "GET") -> tuple[int, dict, bytes]:
    """Send the request line exactly as given (http.client would normalise or refuse it)."""
    host, port = server.server_address[:2]
    with socket.create_connection((host, port), timeout=10) as sock:
        sock.sendall(
            f"{method} ".encode()
            + target.encode("latin-1")
            + b" HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n"
        )
        data = b""
        while chunk := sock.recv(65536):
            data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    status = int(lines[0].split()[1])
    headers = {k.strip().lower(): v.strip() for k, v in (line.split(":", 1) for line in lines[1:])}
    return status, headers, body


# --------------------------------------------------------------------------- content types


@pytest.mark.parametrize(
    "path,content_type,source",
    [
        ("/", "text/html; charset=utf-8", ("web", "index.html")),
        ("/index.html", "text/html; charset=utf-8", ("web", "index.html")),
        ("/main.js", "text/javascript; charset=utf-8", ("web", "main.js")),
        ("/render-scale.js", "text/javascript; charset=utf-8", ("web", "render-scale.js")),
        ("/style.css", "text/css; charset=utf-8", ("web", "style.css")),
        ("/shaders/manifest.json", "application/json; charset=utf-8", ("shaders", "manifest.json")),
        ("/shaders/common.glsl", "text/plain; charset=utf-8", ("shaders", "common.glsl")),
        ("/shaders/quad.vert", "text/plain; charset=utf-8", ("shaders", "quad.vert")),
        ("/shaders/render.frag", "text/plain; charset=utf-8", ("shaders", "render.frag")),
        ("/main.js?v=3", "text/javascript; charset=utf-8", ("web", "main.js")),
    ],
)
def test_content_types_and_bodies(real_server, path, content_type, source):
    status, headers, body = raw_get(real_server, path)
    folder = web_dir() if source[0] == "web" else shader_dir()
    assert status == 200
    assert headers["content-type"] == content_type
    assert body == (folder / source[1]).read_bytes()
    assert headers["content-length"] == str(len(body))
    assert "no-store" in headers["cache-control"] and "no-cache" in headers["cache-control"]
    assert headers["x-content-type-options"] == "nosniff"


def test_head_has_headers_and_no_body(real_server):
    status, headers, body = raw_get(real_server, "/main.js", method="HEAD")
    assert status == 200
    assert body == b""
    assert int(headers["content-length"]) == (web_dir() / "main.js").stat().st_size


@pytest.mark.parametrize(
    "path",
    ["/nope.js", "/shaders/nope.glsl", "/shaders/", "/shaders", "/notes.txt", "/.hidden.js", "/sub/", "/etc/passwd"],
)
def test_missing_unserved_and_directories_are_404(site, path):
    status, headers, body = raw_get(site, path)
    assert status == 404, body
    assert SECRET.encode() not in body
    assert headers["content-type"].startswith("text/plain")


def test_other_methods_are_refused(real_server):
    status, _, _ = raw_get(real_server, "/index.html", method="POST")
    assert status == 501


# --------------------------------------------------------------------------- traversal

# Every form must be refused; 400 where the path itself is malformed, 404 where it is a
# well-formed name of something that is not in the served folders.
TRAVERSALS = [
    ("/../secret.txt", 400),
    ("/../../secret.txt", 400),
    ("/shaders/../../secret.txt", 400),
    ("/shaders/../secret.json", 400),
    ("/./index.html", 400),
    ("/%2e%2e/secret.txt", 400),
    ("/%2E%2E/%2E%2E/secret.txt", 400),
    ("/shaders/%2e%2e/%2e%2e/secret.txt", 400),
    ("/.%2e/secret.txt", 400),
    ("/%2e%2e%2fsecret.txt", 400),
    ("/..%2Fsecret.txt", 400),
    ("/%252e%252e/secret.txt", 404),  # decoded once only: a literal '%2e%2e' folder
    ("/..%5csecret.txt", 400),
    ("/..\\secret.txt", 400),
    ("//etc/passwd", 404),  # http.server folds a leading // to /: web/etc/passwd
    ("/%2Fetc%2Fpasswd", 400),
    ("/%2fetc/passwd", 400),
    ("http://localhost/../secret.txt", 400),  # absolute-form request target
    ("etc/passwd", 400),
    ("/index.html%00.js", 400),
    ("/index.html%00", 400),
    ("/main.js\x00", 400),
    ("/escape.js", 400),  # symlinked file pointing outside
    ("/outside/secret.js", 400),  # symlinked folder pointing outside
    ("/shaders/escape.glsl", 400),
    ("/%ff%fe.js", 400),  # not UTF-8
]


@pytest.mark.parametrize("target,expected", TRAVERSALS, ids=[repr(t) for t, _ in TRAVERSALS])
def test_traversal_forms_are_refused(site, target, expected):
    status, _, body = raw_get(site, target)
    assert status == expected, body
    assert SECRET.encode() not in body


def test_symlink_inside_the_folder_is_served(site):
    status, _, body = raw_get(site, "/inside.js")
    assert status == 200
    assert body == b"export {};\n"


# --------------------------------------------------------------------------- concurrency


def test_200_concurrent_gets(real_server):
    paths = ["/", "/main.js", "/style.css", "/shaders/manifest.json", "/shaders/flower.glsl"]
    expected = {p: urllib.request.urlopen(real_server.url + p.lstrip("/"), timeout=10).read() for p in paths}
    barrier = threading.Barrier(200, timeout=30)

    def fetch(i):
        path = paths[i % len(paths)]
        barrier.wait()  # all 200 connect at the same moment
        with urllib.request.urlopen(real_server.url + path.lstrip("/"), timeout=30) as response:
            return path, response.status, response.read()

    started = time.monotonic()
    with ThreadPoolExecutor(max_workers=200) as pool:
        results = list(pool.map(fetch, range(200)))
    elapsed = time.monotonic() - started
    assert len(results) == 200
    for path, status, body in results:
        assert status == 200
        assert body == expected[path]
    assert elapsed < 20, f"200 GETs took {elapsed:.1f} s"  # measured 0.4 s on 2 cores


# --------------------------------------------------------------------------- live reload


def read_event(response, deadline: float) -> tuple[str, dict]:
    event = None
    while time.monotonic() < deadline:
        line = response.fp.readline().decode().rstrip("\n")
        if line.startswith("event: "):
            event = line[len("event: ") :]
        elif line.startswith("data: ") and event:
            return event, json.loads(line[len("data: ") :])
    raise AssertionError("no event before the deadline")


def open_events(server):
    host, port = server.server_address[:2]
    connection = http.client.HTTPConnection(host, port, timeout=10)
    connection.request("GET", "/__bloom/events")
    response = connection.getresponse()
    assert response.status == 200
    assert response.getheader("Content-Type").startswith("text/event-stream")
    assert response.fp.readline() == b"retry: 1000\n"
    return connection, response


def test_live_reload_reports_shader_and_page_changes(site):
    connection, response = open_events(site)
    try:
        time.sleep(0.3)
        (site.paths["shaders"] / "common.glsl").write_text("float f(); // edited\n")
        event, data = read_event(response, time.monotonic() + 5)
        assert event == "shaders"
        assert data["files"] == ["common.glsl"]
        (site.paths["web"] / "main.js").write_text("export const edited = 1;\n")
        event, data = read_event(response, time.monotonic() + 5)
        assert event == "page"
        assert "main.js" in data["files"]
    finally:
        connection.close()


def test_events_are_404_without_live_reload(real_server):
    status, _, _ = raw_get(real_server, "/__bloom/events")
    assert status == 404
    _, headers, _ = raw_get(real_server, "/shaders/manifest.json")
    assert "x-bloom-live-reload" not in headers  # so the page does not open the stream


def test_live_reload_is_announced_to_the_page(site):
    _, headers, _ = raw_get(site, "/shaders/manifest.json")
    assert headers["x-bloom-live-reload"] == "/__bloom/events"


# --------------------------------------------------------------------------- the CLI

CLI = [sys.executable, "-m", "bloom_passage"]


@pytest.mark.parametrize(
    "args,message",
    [
        (["--port", "70000"], "port must be in 0..65535"),
        (["--port", "-1"], "port must be in 0..65535"),
        (["--port", "http"], "not a port number"),
        (["--host", ""], "not a host name"),
        (["--host", "a b"], "not a host name"),
        (["--bogus"], "unrecognized arguments"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(cli_in_process, args, message):
    result = cli_in_process("serve", *args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert message in lines[0] and "error" in lines[0]


def test_port_in_use_is_a_one_line_error():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        result = subprocess.run([*CLI, "serve", "--port", str(port)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert result.stderr.strip().count("\n") == 0, result.stderr
    assert f"port {port}" in result.stderr and "already in use" in result.stderr
    assert "Traceback" not in result.stderr


def test_unresolvable_host_is_a_one_line_error():
    result = subprocess.run(
        [*CLI, "serve", "--host", "no-such-host.invalid", "--port", "0"], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 1
    assert result.stderr.startswith("bloom-passage serve: error: cannot listen on no-such-host.invalid:0")
    assert "Traceback" not in result.stderr


def test_serve_binds_loopback_prints_url_and_stops_cleanly_on_ctrl_c():
    with Child([*CLI, "serve", "--port", "0"], ready="stdout") as child:
        match = re.match(r"Serving Bloom Passage at (http://127\.0\.0\.1:(\d+)/)", child.first)
        assert match, child.first
        with urllib.request.urlopen(match.group(1), timeout=10) as response:
            assert b"main.js" in response.read()
        with socket.socket() as probe:  # bound to loopback only, not every interface
            assert probe.connect_ex(("127.0.0.1", int(match.group(2)))) == 0
        stopped = child.interrupt(timeout=20)
    assert stopped.returncode == 0, stopped.stderr
    assert "Traceback" not in stopped.stderr
    assert "stopped" in stopped.stdout


def test_open_starts_the_browser_with_the_url():
    # webbrowser honours $BROWSER; echo stands in for a browser and prints what it was given.
    env = dict(os.environ, BROWSER="echo opened %s")
    with Child([*CLI, "serve", "--port", "0", "--open"], ready="stdout", env=env) as child:
        url = child.first.split(" at ", 1)[1].split()[0]
        assert child.process.stdout.readline().strip() == f"opened {url}"
        assert child.interrupt(timeout=20).returncode == 0


def test_default_host_is_loopback():
    from bloom_passage.cli import build_parser

    args = build_parser().parse_args(["serve"])
    assert (args.host, args.port, args.open) == ("127.0.0.1", 8000, False)


@pytest.mark.parametrize("target", ["//etc/passwd", "/etc/../../x", "ftp://host/index.html", "*"])
def test_resolver_refuses_what_http_server_might_pass_through(target):
    from bloom_passage.server import RefusedPath, resolve_request

    with pytest.raises(RefusedPath):
        resolve_request(target, web_dir(), shader_dir())


# --------------------------------------------------------------------------- a quiet server


def _serve_process(*args, parent_ignores_sigint=False, env=None):
    """`serve --port 0` in a child (tests/interrupt.Child); returns (child, url) once it prints
    its URL."""
    child = Child([*CLI, "serve", "--port", "0", *args], ready="stdout", ignore_sigint=parent_ignores_sigint, env=env)
    match = re.match(r"Serving Bloom Passage at (http://(\S+):(\d+)/)", child.first)
    assert match, child.first + child.process.stderr.read()
    return child, match.group(1)


def _stop(child) -> tuple[str, str]:
    try:
        stopped = child.interrupt(timeout=20)
        return stopped.stdout, stopped.stderr
    finally:
        child.kill()


def _address(url: str) -> tuple[str, int]:
    parts = urlsplit(url)
    return parts.hostname, parts.port


def _reset(sock: socket.socket) -> None:
    """Close with a TCP reset, as a browser that cancels a load can."""
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    sock.close()


@pytest.mark.slow  # 1.5 s each alone (--durations, docs/testing.md)
@pytest.mark.parametrize("verbose", [False, True], ids=["quiet", "verbose"])
def test_client_aborts_print_no_traceback(verbose):
    """Twenty resets once printed twenty 27-line tracebacks, half-sent requests BrokenPipeError.
    Now an abort is nothing, or one line with --verbose."""
    process, url = _serve_process(*(["--verbose"] if verbose else []))
    address = _address(url)
    aborts = 0
    try:
        for _ in range(20):  # full request, reset before the answer
            sock = socket.create_connection(address, timeout=10)
            sock.sendall(b"GET /main.js HTTP/1.1\r\nHost: localhost\r\n\r\n")
            _reset(sock)
            aborts += 1
        for i in range(50):  # half-sent requests, reset or closed
            sock = socket.create_connection(address, timeout=10)
            sock.sendall(b"GET /main.js HTTP/1.1\r\nHost: loc")
            _reset(sock) if i % 2 else sock.close()
            aborts += 1
        for _ in range(5):  # a live-reload stream dropped mid-way
            sock = socket.create_connection(address, timeout=10)
            sock.sendall(b"GET /__bloom/events HTTP/1.1\r\nHost: localhost\r\n\r\n")
            assert sock.recv(100).startswith(b"HTTP/1.1 200")
            _reset(sock)
            aborts += 1
        time.sleep(1.0)  # let the handler threads finish
        with urllib.request.urlopen(url, timeout=10) as response:  # still serving
            assert response.status == 200
    finally:
        _, stderr = _stop(process)
    assert process.returncode == 0
    assert "Traceback" not in stderr and "Error:" not in stderr, stderr[:2000]
    lines = [line for line in stderr.splitlines() if "went away" in line or "error" in line.lower()]
    assert len(lines) <= aborts
    if not verbose:
        assert lines == [], stderr[:2000]


@pytest.mark.parametrize("args", [[], ["--open"]], ids=["serve", "serve-open"])
def test_ctrl_c_stops_the_server_when_the_parent_ignored_sigint(args):
    """A job started with & from a non-interactive shell inherits SIGINT as ignored; serve
    restores the default handler, so Ctrl-C (SIGINT) still stops it cleanly."""
    env = dict(os.environ, BROWSER="true")
    process, url = _serve_process(*args, parent_ignores_sigint=True, env=env)
    with urllib.request.urlopen(url, timeout=10) as response:
        assert response.status == 200
    stdout, stderr = _stop(process)
    assert process.returncode == 0, stderr
    assert "stopped" in stdout and "Traceback" not in stderr


def _threads_of(prefix: str) -> int:
    return sum(1 for t in threading.enumerate() if t.name.startswith(prefix))


@pytest.mark.slow  # 4.0 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_idle_connections_time_out_and_threads_are_capped():
    """3000 silent sockets once cost 3003 threads and were never closed. Here 60 idle sockets
    against a server capped at 8 connections with a 0.5 s idle timeout."""
    server = start(make_server("127.0.0.1", 0, live_reload=False, idle_timeout=0.5, max_connections=8))
    address = server.server_address[:2]
    idle = []
    try:
        before = threading.active_count()
        idle = [socket.create_connection(address, timeout=15) for _ in range(60)]
        time.sleep(0.3)
        peak = threading.active_count() - before
        assert peak <= 8, f"{peak} threads for 60 idle sockets"
        started = time.monotonic()
        with urllib.request.urlopen(server.url + "main.js", timeout=30) as response:  # waits its turn
            assert response.status == 200
        waited = time.monotonic() - started
        for sock in idle:  # the server closed every one of them
            assert sock.recv(1) == b""
        assert waited < 15, waited  # 60 / 8 batches of 0.5 s: about 4 s
    finally:
        for sock in idle:
            sock.close()
        stop(server)


def test_the_accept_loop_starts_no_thread(monkeypatch):
    """A Ctrl-C that arrived while process_request waited for a new thread to start once
    released a connection slot twice, and the server kept running (seen under load in the
    suite). Now the accept loop, on the main thread where a Ctrl-C lands, only lets the
    connection into the waiting room; handler threads start on the waiting room's thread.
    Here a thread started from the main thread raises KeyboardInterrupt, as a Ctrl-C at that
    moment would: none is, and the request is answered."""
    server = make_server("127.0.0.1", 0, live_reload=False, max_connections=2)
    start_thread = threading.Thread.start

    def start_unless_main(thread):
        if threading.current_thread() is threading.main_thread():
            raise KeyboardInterrupt
        start_thread(thread)

    client, served = socket.socketpair()
    try:
        client.sendall(b"GET /main.js HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n")
        monkeypatch.setattr(threading.Thread, "start", start_unless_main)
        server.process_request(served, ("127.0.0.1", 0))
        client.settimeout(10)
        assert client.recv(12).endswith(b" 200")
    finally:
        monkeypatch.undo()
        client.close()
        server.server_close()


def test_the_event_stream_outlives_the_idle_timeout(site):
    site.idle_timeout = 0.3  # the stream never reads, so never idles out
    connection, response = open_events(site)
    try:
        time.sleep(1.0)
        (site.paths["shaders"] / "common.glsl").write_text("float f(); // later\n")
        event, _ = read_event(response, time.monotonic() + 5)
        assert event == "shaders"
    finally:
        connection.close()


def _request(server, host_header: str | None, target: str = "/main.js", method: str = "GET"):
    host, port = server.server_address[:2]
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family) as sock:
        sock.settimeout(10)
        sock.connect((host, port))
        head = f"{method} {target} HTTP/1.1\r\n"
        if host_header is not None:
            head += f"Host: {host_header}\r\n"
        sock.sendall((head + "Connection: close\r\n\r\n").encode())
        data = b""
        while chunk := sock.recv(65536):
            data += chunk
    status = int(data.split(b" ", 2)[1])
    return status, data.partition(b"\r\n\r\n")[2]


@pytest.mark.parametrize(
    "host_header,expected",
    [
        ("evil.example", 403),  # DNS rebinding: a foreign name now pointing here
        ("evil.example:8000", 403),
        ("127.0.0.1.evil.example", 403),
        ("localhost.evil.example", 403),
        ("localhost", 200),
        ("LOCALHOST:8000", 200),
        ("app.localhost:8000", 200),
        ("127.0.0.1:8000", 200),
        ("[::1]:8000", 200),
        ("192.168.1.20:8000", 200),  # IP literals cannot rebind
    ],
)
def test_only_hosts_that_cannot_be_rebound_are_served(real_server, host_header, expected):
    status, body = _request(real_server, host_header)
    assert status == expected, body
    if expected == 403:
        assert b"export" not in body and b"loopback" in body


def test_a_foreign_host_gets_no_event_stream(site):
    status, _ = _request(site, "evil.example", "/__bloom/events")
    assert status == 403


def test_head_on_the_event_stream(site, real_server):
    started = time.monotonic()
    status, _, body = raw_get(site, "/__bloom/events", method="HEAD")
    assert (status, body) == (200, b"") and time.monotonic() - started < 5  # headers only, then closed
    _, headers, _ = raw_get(site, "/__bloom/events", method="HEAD")
    assert headers["content-type"].startswith("text/event-stream")
    assert raw_get(real_server, "/__bloom/events", method="HEAD")[0] == 404  # live reload off


def _ipv6_loopback() -> bool:
    try:
        with socket.socket(socket.AF_INET6) as sock:
            sock.bind(("::1", 0))
        return True
    except OSError:
        return False


@pytest.mark.skipif(not _ipv6_loopback(), reason="this machine has no IPv6 loopback (::1)")
def test_serve_on_ipv6_loopback():
    process, url = _serve_process("--host", "::1")
    try:
        assert url.startswith("http://[::1]:")
        with urllib.request.urlopen(url + "main.js", timeout=10) as response:
            assert response.status == 200
    finally:
        stdout, stderr = _stop(process)
    assert process.returncode == 0, stderr
    assert "not loopback" not in stdout


def test_a_missing_shader_folder_is_named_not_a_port():
    env = dict(os.environ, BLOOM_PASSAGE_SHADER_DIR="/nope")
    result = subprocess.run([*CLI, "serve", "--port", "0"], capture_output=True, text=True, env=env, timeout=60)
    assert result.returncode == 1
    assert result.stderr.strip() == "bloom-passage serve: error: BLOOM_PASSAGE_SHADER_DIR=/nope: no such folder"


def test_live_reload_streams_are_capped(site):
    """Each open page holds one connection for its stream; past the cap a page gets 503 (and
    works without live reload) instead of taking the threads files are served from."""
    site.event_streams = threading.BoundedSemaphore(1)
    connection, _ = open_events(site)
    try:
        status, _, body = raw_get(site, "/__bloom/events")
        assert status == 503 and b"live-reload streams" in body
        assert raw_get(site, "/main.js")[0] == 200
    finally:
        connection.close()


# --------------------------------------------------------------------------- names the OS cannot open


@pytest.mark.parametrize(
    "target,expected",
    [
        ("/shaders/" + "a" * 260 + ".glsl", 404),  # a segment over NAME_MAX (255 bytes)
        ("/" + "a" * 260 + ".js", 404),
        ("/shaders/" + "/".join(["b" * 200] * 30) + ".glsl", 404),  # a path over PATH_MAX in all
        ("/" + "c" * 20000 + ".js", 414),  # a target over MAX_TARGET_LENGTH
    ],
    ids=["shader-segment", "web-segment", "deep", "over-long"],
)
def test_names_the_os_cannot_open_get_a_status(site, target, expected):
    """A 260-byte segment once got an empty reply (an OSError 'File name too long' escaped)."""
    status, _, body = raw_get(site, target)
    assert status == expected, body[:200]


@pytest.mark.parametrize("verbose", [False, True], ids=["quiet", "verbose"])
def test_an_unopenable_name_prints_at_most_one_short_line(verbose):
    """The same request once printed the whole path in an OSError line (60 KB for a long URL)."""
    process, url = _serve_process(*(["--verbose"] if verbose else []))
    host, port = _address(url)
    try:
        for target in ("/shaders/" + "a" * 260 + ".glsl", "/" + "/".join(["d" * 250] * 200) + ".js"):
            with socket.create_connection((host, port), timeout=10) as sock:
                sock.sendall(f"GET {target} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n".encode())
                reply = b""
                while chunk := sock.recv(65536):
                    reply += chunk
            assert reply.split(b"\r\n", 1)[0] in (b"HTTP/1.1 404 Not Found", b"HTTP/1.1 414 Request-URI Too Long"), (
                reply[:100]
            )
    finally:
        _, stderr = _stop(process)
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert "Traceback" not in stderr and "OSError" not in stderr, stderr[:2000]
    if verbose:
        assert len(lines) == 2 and all(len(line) < 400 for line in lines), stderr[:2000]
    else:
        assert lines == [], stderr[:2000]


@pytest.mark.slow  # 1.5 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_slow_headers_do_not_hold_every_slot():
    """140 connections sending one header line every 4 s once held all 128 slots for ever: the
    idle timeout counted each read. Here 6 slow senders (a line every 0.2 s, well inside the
    0.5 s idle timeout) against 4 slots and a 1 s deadline for a request's headers; a normal GET
    is then answered once the deadline frees a slot, where before it waited as long as the
    senders kept going (here 6 s, past the GET's 4 s timeout)."""
    server = start(
        make_server("127.0.0.1", 0, live_reload=False, idle_timeout=0.5, header_timeout=1.0, max_connections=4)
    )
    address = server.server_address[:2]
    stop_sending = threading.Event()
    closed_by_server = []

    def slow_sender():
        with socket.create_connection(address, timeout=10) as sock:
            try:
                sock.sendall(b"GET /main.js HTTP/1.1\r\n")
                started = time.monotonic()
                while not stop_sending.is_set() and time.monotonic() - started < 6.0:
                    sock.sendall(b"X-Slow: 1\r\n")
                    time.sleep(0.2)
                sock.settimeout(3.0)  # a deadline frees each slot within 1 s more
                closed = sock.recv(1) == b""
            except OSError:
                closed = True
            closed_by_server.append(closed)

    senders = [threading.Thread(target=slow_sender, daemon=True) for _ in range(6)]
    try:
        for thread in senders:
            thread.start()
        time.sleep(0.3)
        started = time.monotonic()
        with urllib.request.urlopen(server.url + "main.js", timeout=4) as response:
            assert response.status == 200
        waited = time.monotonic() - started
        assert waited < 3.5, waited  # two rounds of 1 s deadlines at most, plus slack
    finally:
        stop_sending.set()
        for thread in senders:
            thread.join(10)
        stop(server)
    assert closed_by_server == [True] * 6, closed_by_server


# --------------------------------------------------------------------------- idle sockets


def _get_seconds(server, path: str = "main.js", timeout: float = 5.0) -> float:
    started = time.monotonic()
    with urllib.request.urlopen(server.url + path, timeout=timeout) as response:
        assert response.status == 200
        response.read()
    return time.monotonic() - started


# 300 idle sockets and then a GET, with the server's own limits: measured 0.003 s on 2 cores
# shared with other sessions (18.5 s before the waiting room: 128 threads, each held for the
# 10 s idle timeout). Re-measure: python -m pytest -q -s tests/test_server.py -k 300_idle
IDLE_GET_BOUND_SECONDS = 1.0  # what the page needs; over 300x the time measured


def test_300_idle_sockets_do_not_delay_a_get():
    server = start(make_server("127.0.0.1", 0, live_reload=False))
    idle = []
    try:
        idle = [socket.create_connection(server.server_address[:2], timeout=15) for _ in range(300)]
        time.sleep(0.3)  # all accepted, none sent a byte
        seconds = _get_seconds(server)
        print(f"300 idle sockets: a GET answered in {seconds:.3f} s")
        assert seconds < IDLE_GET_BOUND_SECONDS, seconds
        assert len(server.waiting) == 300  # they wait, each a descriptor, no thread
        assert server._handlers._count == 1  # the GET's handler thread, the only one started
    finally:
        for sock in idle:
            sock.close()
        stop(server)


def _keep_alive_get(sock: socket.socket, path: str = "/main.js") -> bytes:
    """One HTTP/1.1 GET on an open connection, kept alive; the body read by its length."""
    sock.sendall(f"GET {path} HTTP/1.1\r\nHost: localhost\r\n\r\n".encode())
    data = b""
    while b"\r\n\r\n" not in data:
        data += sock.recv(65536)
    head, _, body = data.partition(b"\r\n\r\n")
    length = int(re.search(rb"Content-Length: (\d+)", head).group(1))
    while len(body) < length:
        body += sock.recv(65536)
    assert head.startswith(b"HTTP/1.1 200") and b"Connection: close" not in head, head
    return body


def test_kept_alive_connections_hold_no_handler():
    """20 connections each make a keep-alive GET and then say nothing, against 2 handlers:
    before, each held a handler for the 10 s idle timeout and a new GET waited about 100 s.
    Each connection still serves its next request."""
    server = start(make_server("127.0.0.1", 0, live_reload=False, max_connections=2))
    kept = []
    try:
        for _ in range(20):
            kept.append(socket.create_connection(server.server_address[:2], timeout=5))
            _keep_alive_get(kept[-1])
        assert _get_seconds(server) < IDLE_GET_BOUND_SECONDS
        assert _keep_alive_get(kept[0], "/style.css") == (web_dir() / "style.css").read_bytes()
    finally:
        for sock in kept:
            sock.close()
        stop(server)


def test_pipelined_requests_are_answered_in_order(real_server):
    with socket.create_connection(real_server.server_address[:2], timeout=5) as sock:
        sock.sendall(
            b"GET /main.js HTTP/1.1\r\nHost: localhost\r\n\r\nHEAD /style.css HTTP/1.1\r\nHost: localhost\r\n\r\n"
        )
        body = b""
        while b"text/css" not in body:
            chunk = sock.recv(65536)
            assert chunk, body[-300:]
            body += chunk
    assert body.startswith(b"HTTP/1.1 200") and body.count(b"HTTP/1.1 200 OK") == 2


def test_a_full_waiting_room_closes_the_connection_waiting_longest():
    server = start(make_server("127.0.0.1", 0, live_reload=False, max_waiting=4))
    address = server.server_address[:2]
    idle = []
    try:
        for _ in range(4):
            idle.append(socket.create_connection(address, timeout=5))
            time.sleep(0.05)  # one after another: the first waits longest
        time.sleep(0.2)
        assert _get_seconds(server) < IDLE_GET_BOUND_SECONDS  # the GET's connection made room
        assert idle[0].recv(1) == b""  # closed for it
        idle[1].settimeout(0.3)
        with pytest.raises(TimeoutError):
            idle[1].recv(1)  # still open
    finally:
        for sock in idle:
            sock.close()
        stop(server)


@pytest.mark.parametrize(
    "request_bytes,status",
    [
        (b"GARBAGE\r\n\r\n", 400),
        (b"GET / HTTP/2.0\r\nHost: localhost\r\n\r\n", 505),
        (b"GET /" + b"a" * 70000 + b" HTTP/1.1\r\nHost: localhost\r\n\r\n", 414),
        (b"GET / HTTP/1.1\r\n" + b"".join(b"X-%d: 1\r\n" % i for i in range(101)) + b"\r\n", 431),
        (b"GET / HTTP/1.1\r\nX-Long: " + b"b" * 70000 + b"\r\n\r\n", 431),
        (b"POST / HTTP/1.1\r\nHost: localhost\r\nContent-Length: 0\r\n\r\n", 501),
    ],
    ids=["bad-request-line", "bad-version", "long-request-line", "many-headers", "long-header", "post"],
)
def test_the_standard_refusals_are_one_text_line(real_server, request_bytes, status):
    """Python's own refusals were HTML pages; every answer here is one text line."""
    with socket.create_connection(real_server.server_address[:2], timeout=10) as sock:
        sock.sendall(request_bytes)
        data = b""
        while chunk := sock.recv(65536):
            data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    assert head.split(b"\r\n", 1)[0].startswith(b"HTTP/1.1 %d " % status), head[:200]
    assert b"Content-Type: text/plain; charset=utf-8" in head and b"Connection: close" in head
    phrase = HTTPStatus(status).phrase.encode()
    assert body.startswith(b"%d %s: " % (status, phrase)) and body.endswith(b"\n"), body[:300]
    assert body.count(b"\n") == 1 and b"<" not in body and len(body) < 400, body[:300]
