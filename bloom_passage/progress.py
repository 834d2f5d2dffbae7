"""Progress output for long jobs, to stderr so stdout stays clean: a bar on a terminal
(tqdm, left in place when the job ends), plain lines off one (CI logs, a pipe). Core code
(tile loops, warm-up flights) and the commands share it."""

from __future__ import annotations

import sys
import time

# Off a terminal, at most one progress line this often per loop (and one as it starts).
STAGE_LINE_SECONDS = 10.0


def progress(
    iterable, total: int, desc: str, unit: str = "it", stages: bool = False, label=None, percent: bool = False
):
    """A progress bar on a terminal (stderr), which stays when the loop ends. Off a terminal
    lines to stderr instead: with stages=True one per item (label(item) names it); with
    percent=True one per 10% with the rate and the time left; else one as the loop starts,
    then at most one every STAGE_LINE_SECONDS, and a last one saying it reached total/total."""
    if sys.stderr.isatty():
        from tqdm import tqdm

        return tqdm(iterable, total=total, desc=desc, unit=unit, leave=True)
    if percent:
        return _percent_lines(iterable, total, desc, unit)
    return _progress_lines(iterable, total, desc, unit, 0.0 if stages else STAGE_LINE_SECONDS, label)


def _progress_lines(iterable, total: int, desc: str, unit: str, interval: float, label):
    start = last = time.monotonic()
    done = 0
    for index, item in enumerate(iterable):
        now = time.monotonic()
        if index == 0 or now - last >= interval:
            name = f": {label(item)}" if label is not None else ""
            stage_line(f"{desc}: {index + 1}/{total} {unit} ({now - start:.0f} s){name}")
            last = now
        yield item
        done = index + 1
    if done and (total > 1 or interval == 0.0):
        stage_line(f"{desc}: done, {done}/{total} {unit} in {time.monotonic() - start:.0f} s")


def _percent_lines(iterable, total: int, desc: str, unit: str):
    start = time.monotonic()
    reported = 0  # tenths already reported
    for done, item in enumerate(iterable, 1):
        yield item
        tenths = done * 10 // max(total, 1)
        if tenths > reported:
            reported = tenths
            elapsed = time.monotonic() - start
            rate = done / elapsed if elapsed > 0 else float("inf")
            eta = (total - done) / rate if rate > 0 else 0.0
            stage_line(
                f"{desc}: {done * 100 // total:3d}% ({done}/{total} {unit}s, {rate:.2f} {unit}/s, ETA {_clock(eta)})"
            )


def _clock(seconds: float) -> str:
    seconds = round(seconds)
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


def stage_line(message: str) -> None:
    """One line to stderr saying where a long job is, when no progress bar shows it."""
    if not sys.stderr.isatty():
        sys.stderr.write(message + "\n")
        sys.stderr.flush()
