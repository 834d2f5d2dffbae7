"""How long Ctrl-C takes to stop a large render: python tools/ctrl_c.py [--pipeline raw temporal]
[--size 2048] [--after 1.0] [--tries 3]

For each pipeline and try: starts `bloom-passage render --width S --height S` (this checkout,
off a terminal, so it prints a line as the first tile starts, the programs compiled by then),
waits --after seconds more, sends SIGINT and times until the process exits. Prints each try
and the median per pipeline, and checks the exit status is 130 with nothing left behind.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))  # the tests' Ctrl-C harness
from interrupt import Child


def one_try(pipeline: str, size: int, after: float) -> float:
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "big.png"
        argv = [sys.executable, "-m", "bloom_passage", "render", "--width", str(size), "--height", str(size)]
        with Child([*argv, "--pipeline", pipeline, "--out", str(out)], ready="stderr") as child:
            if " tile" not in child.first:
                raise SystemExit(f"unexpected first line: {child.first!r}")
            stopped = child.interrupt(settle=after, timeout=600)
        if stopped.returncode != 130 or list(Path(folder).iterdir()):
            raise SystemExit(
                f"{pipeline}: exit {stopped.returncode}, left {list(Path(folder).iterdir())}: {stopped.stderr}"
            )
        return stopped.seconds


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pipeline", nargs="+", default=["raw", "temporal"], choices=["raw", "temporal"])
    parser.add_argument("--size", type=int, default=2048)
    parser.add_argument("--after", type=float, default=1.0, help="seconds after the first tile line")
    parser.add_argument("--tries", type=int, default=3)
    args = parser.parse_args()
    for pipeline in args.pipeline:
        times = [one_try(pipeline, args.size, args.after) for _ in range(args.tries)]
        print(
            f"{pipeline} {args.size}x{args.size}, SIGINT {args.after:g} s after the first tile: "
            + ", ".join(f"{t:.2f}" for t in times)
            + f" s to exit, median {statistics.median(times):.2f} s"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
