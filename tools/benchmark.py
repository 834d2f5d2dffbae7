"""Frame cost on this machine: python tools/benchmark.py [--width 320 --height 180 --repeats 5]
[--define BP_FOG_CONE=0 ...]

Prints the median ms per frame over repeated renders of several camera positions, and the
mean march iterations and field evaluations per pixel from the debug target.
"""

import argparse
import statistics
import time

import numpy as np

from bloom_passage.gl import renderer_string
from bloom_passage.renderer import FrameState, Renderer

POSITIONS = (0.0, 6.0, 15.0, 31.0, 52.0, 77.0)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=180)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--define", action="append", default=[], metavar="NAME=VALUE",
                        help="a march define for this run, e.g. BP_EXACT_BOUNDS=0 (repeatable)")
    args = parser.parse_args()

    defines = {}
    for item in args.define:
        name, _, value = item.partition("=")
        defines[name] = float(value) if "." in value else int(value)
    renderer = Renderer(defines=defines)
    renderer.render(FrameState(width=args.width, height=args.height))   # compile, warm up
    times, iterations, evaluations, exhausted = [], [], [], []
    for z in POSITIONS:
        state = FrameState(width=args.width, height=args.height, z=z, seed=args.seed)
        for _ in range(args.repeats):
            start = time.perf_counter()
            renderer.render(state)
            times.append(time.perf_counter() - start)
        _, debug = renderer.render_debug(state)
        iterations.append(debug.iterations.mean())
        evaluations.append((debug.iterations + debug.material_samples).mean())
        exhausted.append(((debug.end_reason == 2) & (debug.transmittance > 0.5)).mean())
    print(f"renderer: {renderer_string()}")
    print(f"{args.width}x{args.height}, seed {args.seed}, z in {POSITIONS}, {args.repeats} renders each, "
          f"defines {defines or 'default'}")
    print(f"ms per frame (median): {1000 * statistics.median(times):.0f}")
    print(f"mean march iterations per pixel: {np.mean(iterations):.1f}")
    print(f"mean field evaluations per pixel: {np.mean(evaluations):.1f}")
    print(f"budget-exhausted pixels: {100 * np.mean(exhausted):.3f}%")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
