"""The picture against an earlier commit's film: python tools/film_baseline.py --baseline COMMIT

The cost levers' picture targets (docs/motion.md) hold a change to the film of the commit
before it, so that the reference does not move with the lever. This builds COMMIT beside this tree (`git archive`, as
tools/benchmark.py --baseline), and in COMMIT's own process renders its film of each view's
flight (the raw march, no prefilter, its instants and sub-pixel samples) and its default
pipeline; then this tree's default pipeline (with any --define, or the shaders of
BLOOM_PASSAGE_SHADER_DIR) over the same frames, each after the same warm-up. It prints, for
each view, PSNR to that film (mean / worst), excess pops, popPct and FLIP (mean / 95th
percentile) for both, the march's field evaluations per pixel for this tree, and the change.

The views: --z (and --seed, time 0), or --view Z,SEED,TIME (repeatable), or --protocol: the
picture protocol, the three views of docs/motion.md's target table (PROTOCOL_VIEWS) at 24
frames. COMMIT's films are cached (BLOOM_PASSAGE_CACHE) like every film, and so is COMMIT's
side of a run (film-baseline/), so a second lever against the same commit renders only this
tree's frames. At 320x180 a film of 24 frames takes about 6 minutes a view on 2 cores alone.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchmark import BASELINE_POSITIONS, _commit_tree

from bloom_passage.cliutil import OneLineParser, add_define_argument, defines_from_args, positive_int, seed_int
from bloom_passage.state import FrameState

# The picture protocol's views (z m, seed, time s): docs/motion.md's target table.
PROTOCOL_VIEWS = ((6.0, 1, 0.0), (31.0, 4, 2.5), (17.0, 2, 1.0))
PROTOCOL_FRAMES = 24

# Run in COMMIT's tree: only what releases since 47c47a7 have (diagnostics.temporal's
# film_stack, method_stack and METHODS; FrameState in state.py or, earlier, renderer.py).
BASELINE_SIDE = r"""
import json, sys
import numpy as np
try:
    from bloom_passage.state import FrameState
except ImportError:
    from bloom_passage.renderer import FrameState
from bloom_passage.diagnostics.temporal import METHODS, film_stack, method_stack
request = json.loads(sys.argv[1])
default = next(m for m in METHODS if m.label == "default")
out = {}
small = request.get("scaled", [request["width"], request["height"]])
for index, (z, seed, time) in enumerate(request["views"]):
    state = FrameState(width=request["width"], height=request["height"], z=z, seed=seed, time=time).validate()
    out[f"film {index}"] = film_stack(state, request["frames"], 60.0, defines={"BP_PREFILTER": 0})
    drawn = FrameState(width=small[0], height=small[1], z=z, seed=seed, time=time).validate()
    out[f"default {index}"] = method_stack(default, drawn, request["frames"], 60.0)[0]
np.savez(request["out"], **out)
"""


def view_triple(text: str) -> tuple[float, int, float]:
    """--view Z,SEED,TIME."""
    import argparse

    parts = text.split(",")
    try:
        if len(parts) != 3:
            raise ValueError
        return float(parts[0]), seed_int(parts[1]), float(parts[2])
    except (ValueError, argparse.ArgumentTypeError):
        raise argparse.ArgumentTypeError(f"expected Z,SEED,TIME (e.g. 31,4,2.5), got {text!r}") from None


def add_view_arguments(parser, positions) -> None:
    """The size and the views of a picture tool: --width, --height, --frames, and --z (default
    `positions`) with --seed, or --view (repeatable), or --protocol."""
    parser.add_argument("--width", type=positive_int, default=320)
    parser.add_argument("--height", type=positive_int, default=180)
    parser.add_argument(
        "--frames", type=positive_int, default=None, help=f"default 12 ({PROTOCOL_FRAMES} with --protocol)"
    )
    parser.add_argument("--seed", type=seed_int, default=1)
    parser.add_argument("--z", type=float, nargs="+", default=list(positions))
    parser.add_argument("--view", type=view_triple, action="append", default=[], metavar="Z,SEED,TIME")
    parser.add_argument("--protocol", action="store_true", help="the picture protocol's three views, 24 frames")


def views_from_args(parser, args) -> tuple[list, int, list[FrameState]]:
    """add_view_arguments' views (z, seed, time), frame count and each view's checked state;
    a bad combination is the parser's one-line error."""
    if args.protocol and args.view:
        parser.error("argument --view: not with --protocol (which names its views)")
    views = list(PROTOCOL_VIEWS) if args.protocol else args.view or [(z, args.seed, 0.0) for z in args.z]
    frames = args.frames or (PROTOCOL_FRAMES if args.protocol else 12)
    if frames < 3:
        parser.error(f"argument --frames: pops need at least 3 frames, got {frames}")
    try:
        states = [
            FrameState(width=args.width, height=args.height, z=z, seed=seed, time=time).validate()
            for z, seed, time in views
        ]
    except ValueError as exc:
        parser.error(str(exc))
    return views, frames, states


def view_label(view) -> str:
    z, seed, time = view
    return f"z {z:g}, seed {seed}, t {time:g}"


def _baseline_cache(sha: str, request: dict) -> Path:
    from bloom_passage.cache import location

    key = hashlib.sha256(json.dumps({"commit": sha, **request}, sort_keys=True).encode()).hexdigest()[:24]
    return location() / "film-baseline" / f"{sha[:12]}-{key}.npz"


def baseline_stacks(sha: str, folder: Path, request: dict, scratch: Path):
    """COMMIT's films and defaults for the request, from the cache or rendered in COMMIT's tree."""
    cached = _baseline_cache(sha, request)
    if cached.is_file():
        try:
            with np.load(cached) as data:
                return {name: data[name] for name in data.files}
        except (OSError, ValueError):
            pass  # unreadable: render it again
    out = scratch / "baseline.npz"
    env = {**os.environ, "PYTHONPATH": str(folder)}
    env.pop("BLOOM_PASSAGE_SHADER_DIR", None)  # COMMIT's own shaders
    subprocess.run(
        [sys.executable, "-c", BASELINE_SIDE, json.dumps({**request, "out": str(out)})], env=env, cwd=folder, check=True
    )
    with np.load(out) as data:
        stacks = {name: data[name] for name in data.files}
    try:
        cached.parent.mkdir(parents=True, exist_ok=True)
        partial = cached.with_suffix(f".{os.getpid()}.tmp.npz")
        np.savez(partial, **stacks)
        os.replace(partial, cached)
    except OSError:
        pass  # no cache: the next run renders COMMIT's side again
    return stacks


def figures(stack: np.ndarray, film: np.ndarray) -> dict:
    """A stack's figures against its film (8-bit RGB stacks)."""
    from bloom_passage.diagnostics.metrics import compare_with_film, flicker_metrics, flip_figures
    from bloom_passage.diagnostics.temporal import luminance_stack

    lum, film_lum = luminance_stack(stack), luminance_stack(film)
    comparison = compare_with_film(lum, film_lum)
    flip = flip_figures(film, stack)
    return {
        "psnr_mean": comparison.psnr_mean,
        "psnr_worst": comparison.psnr_worst,
        "excess_pct": comparison.excess_pct,
        "pop_pct": flicker_metrics(lum).pop_pct,
        "flip_mean": flip.mean,
        "flip_p95": flip.percentile,
    }


def _cell(f: dict) -> str:
    return (
        f"{f['psnr_mean']:.2f} / {f['psnr_worst']:.2f} dB, {f['excess_pct']:.2f}%, {f['pop_pct']:.2f}%, "
        f"{f['flip_mean']:.4f} / {f['flip_p95']:.4f}"
    )


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, metavar="COMMIT")
    add_view_arguments(parser, BASELINE_POSITIONS)
    parser.add_argument("--json", type=Path, metavar="PATH", help="write every figure there")
    parser.add_argument(
        "--scale",
        type=float,
        default=1.0,
        help="a render scale below 1: COMMIT's default drawn at that share of the size and scaled up "
        "(the page's scale before temporal upsampling), this tree's as the page draws it now",
    )
    add_define_argument(parser)
    args = parser.parse_args()
    views, frames, _ = views_from_args(parser, args)
    defines = defines_from_args(args)
    from bloom_passage.pipeline import check_scale, march_size, scaled_size, scaled_up, upsamples

    try:
        check_scale(args.scale)
    except ValueError as exc:
        parser.error(f"argument --scale: {exc}")

    from bloom_passage.diagnostics.temporal import Method, evaluations_per_pixel, march_defines, method_stack

    sha, folder = _commit_tree(args.baseline, parser)
    scratch = Path(tempfile.mkdtemp(prefix="bloom-film-baseline-"))
    report = {"baseline": sha, "width": args.width, "height": args.height, "frames": frames, "defines": defines}
    report["views"], report["scale"] = [], args.scale
    small = scaled_size(args.width, args.height, args.scale)
    try:
        request = {"width": args.width, "height": args.height, "frames": frames, "views": [list(v) for v in views]}
        if args.scale != 1:
            request["scaled"] = list(small)
        baseline = baseline_stacks(sha, folder, request, scratch)
        print(f"{args.width}x{args.height}, {frames} frames, against {sha[:7]}'s film")
        if args.scale != 1:
            marched = march_size(args.width, args.height, 1.0 / args.scale) if upsamples("temporal", defines) else small
            print(
                f"scale {args.scale:g}: {sha[:7]}'s default drawn at {small[0]}x{small[1]} and scaled up; "
                f"this tree's marches {marched[0]}x{marched[1]}"
            )
        print("(each cell: PSNR mean / worst, excess pops, popPct, FLIP mean / 95th percentile)")
        print(f"| view | {sha[:7]}'s default | this tree's | evals/px | ms/frame | change |")
        print("|---|---|---|---|---|---|")
        for index, view in enumerate(views):
            z, seed, time = view
            state = FrameState(width=args.width, height=args.height, z=z, seed=seed, time=time).validate()
            film = baseline[f"film {index}"]
            drawn = baseline[f"default {index}"]
            if args.scale != 1:
                drawn = np.stack([scaled_up(image, args.width, args.height) for image in drawn])
            before = figures(drawn, film)
            if upsamples("temporal", defines):
                stack, ms = method_stack(Method("default", "temporal", defines), state, frames, 60.0, scale=args.scale)
            else:  # without the accumulation the page scales a smaller image up
                low = FrameState(width=small[0], height=small[1], z=z, seed=seed, time=time)
                stack, ms = method_stack(Method("default", "temporal", defines), low, frames, 60.0)
                stack = np.stack([scaled_up(image, args.width, args.height) for image in stack])
            after = figures(stack, film)
            # per displayed pixel: a reduced scale marches its share of them (the march's
            # steps follow the output's pixel either way)
            evaluations = evaluations_per_pixel(state, march_defines(defines, "temporal"))
            if args.scale != 1:
                marched = (
                    march_size(args.width, args.height, 1.0 / args.scale) if upsamples("temporal", defines) else small
                )
                evaluations *= marched[0] * marched[1] / (args.width * args.height)
            change = (
                f"{after['psnr_mean'] - before['psnr_mean']:+.2f} dB, "
                f"{after['excess_pct'] - before['excess_pct']:+.2f} points, "
                f"FLIP {after['flip_mean'] - before['flip_mean']:+.4f}"
            )
            print(
                f"| {view_label(view)} | {_cell(before)} | {_cell(after)} | {evaluations:.1f} | {ms:.0f} | {change} |",
                flush=True,
            )
            report["views"].append(
                {"view": list(view), "baseline": before, "this_tree": after, "evaluations": evaluations, "ms": ms}
            )
        if args.json:
            args.json.write_text(json.dumps(report, indent=1) + "\n")
    finally:
        shutil.rmtree(folder, ignore_errors=True)
        shutil.rmtree(scratch, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
