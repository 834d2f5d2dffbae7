"""Test support, the one harness for Ctrl-C: start a child, wait for its first sign of work
(a line on stdout or stderr, or a condition such as a file appearing), send it SIGINT after
`settle` seconds more, and time it until it exits. Used by the Ctrl-C tests of render, video
(video_frames.interrupt_video), the tiles (test_ctrl_c.py) and the server, and by
tools/ctrl_c.py.

    with Child([sys.executable, "-m", "bloom_passage", "render", ...], ready="stderr") as child:
        assert child.first.startswith("render 2048x2048: 1/256 tile")
        stopped = child.interrupt(settle=1.0)
    assert stopped.returncode == 130 and stopped.seconds < 8

The child gets SIGINT's default handling (Python's KeyboardInterrupt) even when the tests run
in a background job that ignores it; ignore_sigint=True starts it with SIGINT ignored, as a
job started with `&` from a non-interactive shell is.
"""

from __future__ import annotations

import signal
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass


@dataclass
class Stopped:
    """How an interrupted child ended: its exit status, what it printed after its first line,
    when SIGINT was sent (time.monotonic(), the clock a child on this machine reads too) and
    the seconds from then to its exit."""

    returncode: int
    stdout: str
    stderr: str
    sent: float
    seconds: float


class Child:
    """A child process run to its first sign of work (`ready`: "stdout" or "stderr", the first
    line there, kept as `first`; or a callable polled until it is true, `first` then ""),
    then interrupted. As a context manager it is killed on the way out if still running."""

    def __init__(
        self,
        argv: list[str],
        *,
        ready: str | Callable[[], bool] = "stderr",
        ignore_sigint: bool = False,
        env=None,
        cwd=None,
        ready_within: float = 120.0,
    ):
        handling = signal.SIG_IGN if ignore_sigint else signal.SIG_DFL
        self.process = subprocess.Popen(
            argv,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
            cwd=cwd,
            preexec_fn=lambda: signal.signal(signal.SIGINT, handling),
        )
        try:
            self.first = self._wait_ready(ready, ready_within)
        except BaseException:
            self.kill()
            raise

    def _wait_ready(self, ready, within: float) -> str:
        if ready in ("stdout", "stderr"):
            return getattr(self.process, ready).readline()
        deadline = time.monotonic() + within
        while not ready():
            if self.process.poll() is not None:
                _, stderr = self.process.communicate()
                raise AssertionError(f"the child exited ({self.process.returncode}) before it was ready: {stderr}")
            if time.monotonic() > deadline:
                raise AssertionError(f"the child was not ready within {within:g} s")
            time.sleep(0.05)
        return ""

    @property
    def returncode(self) -> int | None:
        return self.process.returncode

    def interrupt(self, settle: float = 0.0, timeout: float = 60.0) -> Stopped:
        """SIGINT `settle` seconds from now, then wait (at most `timeout` s) for the exit."""
        time.sleep(settle)
        sent = time.monotonic()
        self.process.send_signal(signal.SIGINT)
        stdout, stderr = self.process.communicate(timeout=timeout)
        return Stopped(self.process.returncode, stdout, stderr, sent, time.monotonic() - sent)

    def kill(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.communicate()

    def __enter__(self) -> Child:
        return self

    def __exit__(self, *exc) -> bool:
        self.kill()
        return False
