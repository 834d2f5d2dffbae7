"""Frame cost on this machine: python tools/benchmark.py [--width 320 --height 180 --repeats 5]

Prints, for the default march and (with --compare-article) the article's march, and (with
--compare-define) a build with other settings, rendered interleaved in the same run, the
median ms per frame over repeated renders of several camera positions, the mean march
iterations and field evaluations per pixel from the debug target, and the share of rays
that reach the step cap with light left (T > 0.5, T > 0.9).
Timings are this machine's only; iterations and evaluations do not depend on it.

--pipelines measures the pipelines instead: the raw march (with and without the prefilter)
and the temporal default, each flying a few frames from every camera position on the 60 Hz
clock, interleaved, median ms per frame and the ratio to raw (the temporal pipeline's cost, docs/motion.md).

--baseline COMMIT measures this tree against an earlier commit built beside it (git archive
into a temporary folder; each tree renders in its own worker process, tools/bench_worker.py,
their frames interleaved in one run): the raw frame and the displayed frame in flight (each
tree's default pipeline) at z 6, 17.3 and 31, medians, and the ratio of this tree to the
baseline. `--baseline a5d973a` gives README's speed table (the commit before the temporal work).

--tiles measures the tiled draw instead (renderer.py): the time of each tile of one
1024x1024 frame at z 6 (how long Ctrl-C can wait), and the frame time tiled against one
draw at --width x --height.
"""

import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from bloom_passage import settings
from bloom_passage.cliutil import (
    OneLineParser,
    add_define_argument,
    define_pair,
    defines_from_args,
    positive_int,
    seed_int,
)
from bloom_passage.diagnostics import budget
from bloom_passage.gl import renderer_string
from bloom_passage.renderer import Renderer
from bloom_passage.state import DEFAULT_SPEED, FrameState
from bloom_passage.trees import commit_tree

POSITIONS = (0.0, 6.0, 15.0, 31.0, 52.0, 77.0)


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=positive_int, default=320)
    parser.add_argument("--height", type=positive_int, default=180)
    parser.add_argument("--repeats", type=positive_int, default=5)
    parser.add_argument("--seed", type=seed_int, default=1)
    add_define_argument(parser)
    parser.add_argument(
        "--compare-article", action="store_true", help="also measure the article's march, interleaved with the default"
    )
    parser.add_argument(
        "--compare-define",
        type=define_pair,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="also measure a build with these settings (repeatable), interleaved with the "
        "default, e.g. --compare-define BP_ESTIMATED_HEAD_STEPS (the step terms before "
        "the petal, core and calyx bounds)",
    )
    parser.add_argument(
        "--tiles", action="store_true", help="time each tile of a 1024x1024 frame, and tiled against one draw"
    )
    parser.add_argument(
        "--pipelines", action="store_true", help="time the raw and temporal pipelines against each other, interleaved"
    )
    parser.add_argument(
        "--baseline",
        metavar="COMMIT",
        help="time this tree against COMMIT built beside it (raw and default pipeline, "
        "interleaved; --repeats frames of flight from each of z 6, 17.3, 31)",
    )
    args = parser.parse_args()
    if args.baseline:
        return baseline_report(args, parser)
    if args.tiles:
        return tile_report(args, parser)
    if args.pipelines:
        return pipeline_report(args, parser)

    configs = {"this build": defines_from_args(args)}
    if args.compare_define:
        configs["compared build"] = dict(args.compare_define)
    if args.compare_article:
        configs["article's march"] = settings.article_march()
    try:
        states = [FrameState(width=args.width, height=args.height, z=z, seed=args.seed).validate() for z in POSITIONS]
    except ValueError as exc:
        parser.error(str(exc))
    renderers = {name: Renderer(defines=defines) for name, defines in configs.items()}
    for renderer in renderers.values():
        renderer.render(states[0])  # compile and warm up

    times = {name: [] for name in configs}
    for _ in range(args.repeats):  # interleaved: load hits all alike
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
        print(
            f"  rays at the step cap with T > 0.5: {100 * high / pixels:.4f}%, T > 0.9: {100 * near_one / pixels:.4f}%"
        )
    for name in configs:
        if name != "this build":
            print(f"{name} / this build, median frame time: {medians[name] / medians['this build']:.2f}")
    return 0


def pipeline_report(args, parser) -> int:
    from bloom_passage import sequence
    from bloom_passage.pipeline import Pipeline

    extra = defines_from_args(args)
    builds = {
        "raw, no prefilter (the article's drawing)": ("raw", {**extra, "BP_PREFILTER": 0}),
        "raw": ("raw", extra),
        "temporal (default)": ("temporal", extra),
    }
    try:
        starts = [
            FrameState(width=args.width, height=args.height, z=z, seed=args.seed, speed=DEFAULT_SPEED).validate()
            for z in POSITIONS
        ]
    except ValueError as exc:
        parser.error(str(exc))
    # One pipeline per build and position, so each history follows its own flight.
    draws = {
        name: [Renderer(defines=d).render if kind == "raw" else Pipeline(kind, d).render for _ in starts]
        for name, (kind, d) in builds.items()
    }
    times = {name: [] for name in builds}
    for k in range(-1, args.repeats):  # frame -1 compiles and starts each history
        for i, start in enumerate(starts):
            state = sequence.on_clock(start, k + 1, 60.0)
            for name in builds:
                began = time.perf_counter()
                draws[name][i](state)
                if k >= 0:
                    times[name].append(time.perf_counter() - began)
    print(f"renderer: {renderer_string()}")
    print(
        f"{args.width}x{args.height}, seed {args.seed}, z in {POSITIONS}, speed {DEFAULT_SPEED:g}, dt 1/60, "
        f"{args.repeats} frames each, interleaved"
    )
    base = statistics.median(times["raw"])
    for name in builds:
        median = statistics.median(times[name])
        print(f"{name}: {1000 * median:.0f} ms per frame (median), {median / base:.2f}x raw")
    return 0


BASELINE_POSITIONS = (6.0, 17.3, 31.0)  # the speed table's views
ROOT = Path(__file__).resolve().parents[1]


class _Worker:
    """One tree's bench_worker.py process (its own EGL context and shader build)."""

    def __init__(self, tree: Path):
        env = {**os.environ, "PYTHONPATH": str(tree)}
        env.pop("BLOOM_PASSAGE_SHADER_DIR", None)
        self.process = subprocess.Popen(
            [sys.executable, str(ROOT / "tools" / "bench_worker.py")],
            cwd=tree,
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        self.hello = self.ask(op="hello")
        if Path(self.hello["root"]).resolve().parents[1] != tree.resolve():
            raise RuntimeError(f"the worker for {tree} imported {self.hello['root']}")

    def ask(self, **request) -> dict:
        self.process.stdin.write(json.dumps(request) + "\n")
        self.process.stdin.flush()
        line = self.process.stdout.readline()
        if not line:
            raise RuntimeError(f"the benchmark worker stopped (exit {self.process.wait()})")
        answer = json.loads(line)
        if "error" in answer:
            raise RuntimeError(answer["error"])
        return answer

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait(timeout=30)


def _commit_tree(commit: str, parser) -> tuple[str, Path]:
    """COMMIT's whole tree beside this one (bloom_passage.trees.commit_tree); a bad ref is
    the parser's one-line error."""
    try:
        return commit_tree(commit, ROOT)
    except ValueError as exc:
        parser.error(str(exc))


def _describe_this_tree() -> str:
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    dirty = subprocess.run(
        ["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True
    )
    return head.stdout.strip() + (" + uncommitted changes" if dirty.stdout.strip() else "")


def baseline_report(args, parser) -> int:
    try:
        for z in BASELINE_POSITIONS:
            FrameState(width=args.width, height=args.height, z=z, seed=args.seed).validate()
    except ValueError as exc:
        parser.error(str(exc))
    extra = defines_from_args(args)
    sha, folder = _commit_tree(args.baseline, parser)
    workers = {}
    try:
        workers = {"baseline": _Worker(folder), "this tree": _Worker(ROOT)}
        states = [
            dict(width=args.width, height=args.height, z=z, seed=args.seed, speed=DEFAULT_SPEED)
            for z in BASELINE_POSITIONS
        ]
        builds = []  # (tree, row, pipeline)
        for tree, worker in workers.items():
            pipelines = worker.hello["pipelines"]
            default = worker.hello.get("default") or ("temporal" if "temporal" in pipelines else "raw")
            for row, pipeline in (("raw", "raw"), ("default", default)):
                if row == "default" and pipeline == "raw":
                    continue  # the raw build's frames are the default's too
                worker.ask(
                    op="build", name=row, pipeline=pipeline, defines=extra if tree == "this tree" else {}, states=states
                )
                builds.append((tree, row, pipeline))
        times = {build: [] for build in builds}
        for k in range(-1, args.repeats):  # frame -1 compiles and starts each history
            for index in range(len(states)):
                for build in builds:
                    tree, row, _ = build
                    seconds = workers[tree].ask(op="frame", name=row, index=index, k=k)["seconds"]
                    if k >= 0:
                        times[build].append(seconds)
    finally:
        for worker in workers.values():
            worker.close()
        shutil.rmtree(folder, ignore_errors=True)
    medians = {(tree, row): statistics.median(values) for (tree, row, _), values in times.items()}
    pipelines = {(tree, row): pipeline for tree, row, pipeline in builds}
    for tree in workers:
        if (tree, "default") not in medians:
            medians[tree, "default"], pipelines[tree, "default"] = medians[tree, "raw"], "raw"
    print(f"renderer: {renderer_string()}")
    print(
        f"{args.width}x{args.height}, seed {args.seed}, z in {BASELINE_POSITIONS}, speed {DEFAULT_SPEED:g}, "
        f"dt 1/60, {args.repeats} frames of flight from each, interleaved; medians"
    )
    print(f"baseline: {sha[:7]}; this tree: {_describe_this_tree()}")
    print("| what | baseline | this tree | ratio |")
    print("|---|---|---|---|")
    for row, label in (("raw", "raw frame"), ("default", "displayed frame in flight (default pipeline)")):
        base, this = medians["baseline", row], medians["this tree", row]
        print(
            f"| {label} ({pipelines['baseline', row]} / {pipelines['this tree', row]}) | {1000 * base:.0f} ms | "
            f"{1000 * this:.0f} ms | {this / base:.2f}x |"
        )
    return 0


def tile_report(args, parser) -> int:
    from bloom_passage import renderer as frames
    from bloom_passage.gl import get_context
    from bloom_passage.programs import get_program, set_uniforms

    try:
        big = FrameState(width=1024, height=1024, z=6.0, seed=args.seed).validate()
        small = FrameState(width=args.width, height=args.height, z=6.0, seed=args.seed).validate()
    except ValueError as exc:
        parser.error(str(exc))
    tiled = Renderer(defines=defines_from_args(args))
    whole = Renderer(defines=tiled.defines, tile_side=10**6)
    tiled.render(small)
    whole.render(small)  # compile and warm up
    # The tiles of the big frame one at a time, as Renderer._draw runs them.
    ctx = get_context()
    prog = get_program("render", tiled.defines)
    set_uniforms(prog, big.uniforms())
    fbo, _ = tiled._framebuffer(big.width, big.height, False)
    fbo.use()
    fbo.viewport = (0, 0, big.width, big.height)
    vao = ctx.vertex_array(prog, [])
    seconds = []
    for box in frames.tiles(big.width, big.height, tiled.tile_side):
        start = time.perf_counter()
        fbo.scissor = box
        vao.render(vertices=3)
        ctx.finish()
        seconds.append(time.perf_counter() - start)
    fbo.scissor = None
    vao.release()
    print(f"renderer: {renderer_string()}")
    print(
        f"1024x1024, z 6: {len(seconds)} tiles of {tiled.tile_side}x{tiled.tile_side}: median "
        f"{statistics.median(seconds):.2f} s, 90th percentile {np.percentile(seconds, 90):.2f} s, "
        f"longest {max(seconds):.2f} s"
    )
    times = {"tiled": [], "one draw": []}
    for _ in range(args.repeats):  # interleaved
        for name, renderer in (("tiled", tiled), ("one draw", whole)):
            start = time.perf_counter()
            renderer.render(small)
            times[name].append(time.perf_counter() - start)
    print(
        f"{args.width}x{args.height}, z 6, {len(frames.tiles(small.width, small.height, tiled.tile_side))} tiles, "
        f"median of {args.repeats}: tiled {1000 * statistics.median(times['tiled']):.0f} ms, one draw "
        f"{1000 * statistics.median(times['one draw']):.0f} ms"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
