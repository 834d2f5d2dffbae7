"""The live-reload channel: FolderWatcher polls the served folders (every POLL_SECONDS) and
tells its waiters which group changed, and write_events writes the Server-Sent Events stream
at EVENTS_PATH: `event: shaders` on a shader change (the page recompiles and keeps its
camera), `event: page` on a page change (the page reloads from the state in its URL), a
keep-alive comment every KEEPALIVE_SECONDS. Every response announces the stream with the
LIVE_RELOAD_HEADER (a static host has neither).

Uses only the standard library."""

from __future__ import annotations

import json
import threading
from pathlib import Path

EVENTS_PATH = "/__bloom/events"
LIVE_RELOAD_HEADER = "X-Bloom-Live-Reload"
POLL_SECONDS = 0.25  # a saved file shows in the page within about this
KEEPALIVE_SECONDS = 15.0  # SSE comment so idle proxies and the browser keep the stream
MAX_EVENT_STREAMS = 32  # open pages with live reload; each holds one connection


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
                continue  # removed while we looked
        return prints

    def start(self) -> FolderWatcher:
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
                    changed = sorted(k for k in current.keys() | previous.keys() if current.get(k) != previous.get(k))
                    self._fingerprints[name] = current
                    with self._condition:
                        self.version += 1
                        self.last_change = (name, changed)
                        self._condition.notify_all()

    def wait(self, seen: int, timeout: float) -> tuple[int, tuple[str, list[str]] | None]:
        with self._condition:
            self._condition.wait_for(lambda: self.version != seen or self.stopped, timeout)
            return self.version, self.last_change


def write_events(wfile, watcher: FolderWatcher) -> None:
    """The event stream on an open response (its headers sent) until the watcher stops or
    the page goes away."""
    seen = watcher.version
    try:
        wfile.write(b"retry: 1000\n: live reload\n\n")
        wfile.flush()
        while not watcher.stopped:
            version, change = watcher.wait(seen, KEEPALIVE_SECONDS)
            if watcher.stopped:
                break
            if version != seen and change is not None:
                seen = version
                group, files = change
                data = json.dumps({"version": version, "files": files})
                wfile.write(f"event: {group}\ndata: {data}\n\n".encode())
            else:
                wfile.write(b": keep-alive\n\n")
            wfile.flush()
    except OSError:
        pass  # the page went away, or stopped reading for the idle timeout
