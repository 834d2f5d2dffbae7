"""The page's first reported frame time against an earlier commit's, side by side.

    python tools/page_first_frame.py --baseline a5d973a [--repeats 2] [--size 480 270]

Each tree (the commit built beside this one with `git archive`, as tools/benchmark.py
--baseline does, and this tree) is served by its own `python -m bloom_passage serve` on a
free loopback port and opened in Debian's chromium (SwiftShader), the trees alternating in
each repeat. What is timed: navigation until the overlay first shows a frame time (the
stats line holds "ms"), which both releases print the same way. Prints each pair and the
ratio of the medians (README's page row of the speed table).
"""

from __future__ import annotations

import argparse
import os
import shutil
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchmark import ROOT, _commit_tree

sys.path.insert(0, str(ROOT / "tests"))  # the browser the page tests drive (tests/chromium.py)
from chromium import launch

FIRST_TIME = (
    "() => (document.querySelector('#stats') && /ms/.test(document.querySelector('#stats').textContent))"
    " || bloomPassage.status === 'failed'"
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _first_frame_seconds(playwright, tree: Path, size: tuple[int, int]) -> float:
    port = _free_port()
    env = {**os.environ, "PYTHONPATH": str(tree)}
    env.pop("BLOOM_PASSAGE_SHADER_DIR", None)
    server = subprocess.Popen(
        [sys.executable, "-m", "bloom_passage", "serve", "--port", str(port)],
        cwd=tree,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 30
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise RuntimeError(f"the server of {tree} did not start") from None
                time.sleep(0.1)
        browser = launch(playwright)
        try:
            page = browser.new_page(viewport={"width": size[0], "height": size[1]}, device_scale_factor=1)
            began = time.monotonic()
            page.goto(f"http://127.0.0.1:{port}/?seed=1&z=6")
            page.wait_for_function(FIRST_TIME, timeout=900_000, polling=500)
            seconds = time.monotonic() - began
            if page.evaluate("bloomPassage.status") == "failed":
                raise RuntimeError(f"the page of {tree} failed: {page.evaluate('bloomPassage.shaderError')}")
            return seconds
        finally:
            browser.close()
    finally:
        server.terminate()
        server.wait()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, metavar="COMMIT")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--size", type=int, nargs=2, default=(480, 270), metavar=("W", "H"))
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats must be at least 1, got {args.repeats}")
    from playwright.sync_api import sync_playwright

    sha, folder = _commit_tree(args.baseline, parser)
    trees = {sha[:7]: folder, "this tree": ROOT}
    times = {name: [] for name in trees}
    try:
        with sync_playwright() as playwright:
            for repeat in range(args.repeats):
                order = list(trees) if repeat % 2 == 0 else list(trees)[::-1]
                for name in order:
                    times[name].append(_first_frame_seconds(playwright, trees[name], tuple(args.size)))
                    print(f"{name}: {times[name][-1]:.1f} s", flush=True)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    base, this = (statistics.median(times[name]) for name in trees)
    print(
        f"navigation to the first reported frame time, {args.size[0]}x{args.size[1]}: {sha[:7]} "
        f"{', '.join(f'{t:.1f}' for t in times[sha[:7]])} s; this tree "
        f"{', '.join(f'{t:.1f}' for t in times['this tree'])} s; medians {base:.1f} / {this:.1f} s = {this / base:.2f}x"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
