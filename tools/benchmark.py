"""Frame cost on this machine: python tools/benchmark.py [--width 320 --height 180 --repeats 5]

Prints, for the default march and (with --compare-article) the article's march rendered
interleaved in the same run, the median ms per frame over repeated renders of several
camera positions, the mean march iterations and field evaluations per pixel from the debug
target, and the share of rays that reach the step cap with light left (T > 0.5, T > 0.9).
Timings are this machine's only; iterations and evaluations do not depend on it.
"""

import statistics
import time

import numpy as np

from bloom_passage import settings
from bloom_passage.cliutil import OneLineParser, add_define_argument, defines_from_args, positive_int, seed_int
from bloom_passage.diagnostics import budget
from bloom_passage.gl import renderer_string
from bloom_passage.renderer import Renderer
from bloom_passage.state import FrameState

POSITIONS = (0.0, 6.0, 15.0, 31.0, 52.0, 77.0)


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=positive_int, default=320)
    parser.add_argument("--height", type=positive_int, default=180)
    parser.add_argument("--repeats", type=positive_int, default=5)
    parser.add_argument("--seed", type=seed_int, default=1)
    add_define_argument(parser)
    parser.add_argument("--compare-article", action="store_true",
                        help="also measure the article's march, interleaved with the default")
    args = parser.parse_args()

    configs = {"this build": defines_from_args(args)}
    if args.compare_article:
        configs["article's march"] = settings.article_march()
    try:
        states = [FrameState(width=args.width, height=args.height, z=z, seed=args.seed).validate()
                  for z in POSITIONS]
    except ValueError as exc:
        parser.error(str(exc))
    renderers = {name: Renderer(defines=defines) for name, defines in configs.items()}
    for renderer in renderers.values():
        renderer.render(states[0])                      # compile and warm up

    times = {name: [] for name in configs}
    for _ in range(args.repeats):                       # interleaved: load hits all alike
        for state in states:
            for name, renderer in renderers.items():
                start = time.perf_counter()
                renderer.render(state)
                times[name].append(time.perf_counter() - start)

    print(f"renderer: {renderer_string()}")
    print(f"{args.width}x{args.height}, seed {args.seed}, z in {POSITIONS}, {args.repeats} renders each")
    medians = {}
    for name, renderer in renderers.items():
        views = [budget.measure(state, renderer=renderer).figures for state in states]
        pixels = sum(v.pixels for v in views)
        high = sum(v.exhausted_pixels for v in views)
        near_one = sum(v.exhausted_t09_pixels for v in views)
        medians[name] = statistics.median(times[name])
        print(f"{name} (defines {configs[name] or 'default'}):")
        print(f"  ms per frame (median): {1000 * medians[name]:.0f}")
        print(f"  mean march iterations per pixel: {np.mean([v.mean_iterations for v in views]):.1f}")
        print(f"  mean field evaluations per pixel: {np.mean([v.mean_evaluations for v in views]):.1f}")
        print(f"  rays at the step cap with T > 0.5: {100 * high / pixels:.4f}%, "
              f"T > 0.9: {100 * near_one / pixels:.4f}%")
    if args.compare_article:
        ratio = medians["article's march"] / medians["this build"]
        print(f"article's march / this build, median frame time: {ratio:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
