"""The picture against an earlier commit's film: python tools/film_baseline.py --baseline COMMIT

The cost levers' picture targets (docs/motion.md) hold a change to the film of the release
before them, so that the reference does not move with the lever. This builds COMMIT beside this tree (`git archive`,
as tools/benchmark.py --baseline), and in COMMIT's own process renders its film of the flight
(the raw march, no prefilter, its instants and sub-pixel samples) and its default pipeline;
then this tree's default pipeline (with any --define) over the same frames. It prints, for each
z, PSNR to that film and excess pops for both, and the change. COMMIT's films are cached
(BLOOM_PASSAGE_CACHE) like every film. At 320x180 a film of 12 frames takes about 10 minutes
a view on 2 cores.
"""

from __future__ import annotations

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
for z in request["z"]:
    state = FrameState(width=request["width"], height=request["height"], z=z, seed=request["seed"]).validate()
    out[f"film {z}"] = film_stack(state, request["frames"], 60.0, defines={"BP_PREFILTER": 0})
    out[f"default {z}"] = method_stack(default, state, request["frames"], 60.0)[0]
np.savez(request["out"], **out)
"""


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, metavar="COMMIT")
    parser.add_argument("--width", type=positive_int, default=320)
    parser.add_argument("--height", type=positive_int, default=180)
    parser.add_argument("--frames", type=positive_int, default=12)
    parser.add_argument("--seed", type=seed_int, default=1)
    parser.add_argument("--z", type=float, nargs="+", default=list(BASELINE_POSITIONS))
    add_define_argument(parser)
    args = parser.parse_args()
    if args.frames < 3:
        parser.error(f"argument --frames: pops need at least 3 frames, got {args.frames}")
    try:
        for z in args.z:
            FrameState(width=args.width, height=args.height, z=z, seed=args.seed).validate()
    except ValueError as exc:
        parser.error(str(exc))
    defines = defines_from_args(args)

    from bloom_passage.diagnostics.metrics import compare_with_film
    from bloom_passage.diagnostics.temporal import Method, luminance_stack, method_stack

    sha, folder = _commit_tree(args.baseline, parser)
    scratch = Path(tempfile.mkdtemp(prefix="bloom-film-baseline-"))
    try:
        request = {
            "width": args.width,
            "height": args.height,
            "frames": args.frames,
            "seed": args.seed,
            "z": args.z,
            "out": str(scratch / "baseline.npz"),
        }
        env = {**os.environ, "PYTHONPATH": str(folder)}
        env.pop("BLOOM_PASSAGE_SHADER_DIR", None)  # COMMIT's own shaders
        subprocess.run([sys.executable, "-c", BASELINE_SIDE, json.dumps(request)], env=env, cwd=folder, check=True)
        baseline = np.load(scratch / "baseline.npz")
        print(f"{args.width}x{args.height}, seed {args.seed}, {args.frames} frames, against {sha[:7]}'s film")
        print(f"| z | {sha[:7]}'s default: PSNR, excess pops | this tree's | change |")
        print("|---|---|---|---|")
        for z in args.z:
            state = FrameState(width=args.width, height=args.height, z=z, seed=args.seed).validate()
            film = luminance_stack(baseline[f"film {z}"])
            before = compare_with_film(luminance_stack(baseline[f"default {z}"]), film)
            stack, _ = method_stack(Method("default", "temporal", defines), state, args.frames, 60.0)
            after = compare_with_film(luminance_stack(stack), film)
            print(
                f"| {z:g} | {before.psnr_mean:.2f} dB, {before.excess_pct:.2f}% | {after.psnr_mean:.2f} dB, "
                f"{after.excess_pct:.2f}% | {after.psnr_mean - before.psnr_mean:+.2f} dB, "
                f"{after.excess_pct - before.excess_pct:+.2f} points |"
            )
    finally:
        shutil.rmtree(folder, ignore_errors=True)
        shutil.rmtree(scratch, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
