"""How near the film a film of fewer samples comes: python tools/film_floor.py --protocol

The excess pops and PSNR of docs/motion.md measure a pipeline against the film (8 instants x
2x2 samples a pixel, each instant at its own sub-pixel offset). This renders the same flight
as films of fewer samples (--estimate INSTANTS,SUPERSAMPLE, repeatable; default 1,1 1,2 4,1
2,2) and prints each one's figures against the full film: what a given number of the film's
own rays a pixel reaches, and so how many an estimate of the film needs for a given excess
pops. 1,1 is the raw march (the prefilter off); 1,2 spatial samples without the shutter; 4,1
the shutter without the supersample. The full film is cached like every film
(BLOOM_PASSAGE_CACHE); the estimates are rendered each run. At 320x180 a view's four default
estimates take about 4 minutes on 2 cores alone, its film (once) about 6.

--flow also draws the default pipeline over the same frames (after its warm-up) and prints
where its excess pops lie by the film's own optical flow: each pixel's frame-to-frame change
(central, over two frames) over the film's spatial gradient there (central differences),
where that gradient exceeds FLOW_GRADIENT of 255; the rest is "flat"; and how large the error to
the film is where a pixel pops beyond it (the median over those triples of the largest of
their three frames' errors). It locates slow edges
(tests/test_tools_cli.py: an edge at 0.1 and at 0.6 pixels a frame); a one-pixel edge that
moves a pixel or more a frame has left a pixel's gradient before it changes it, so part of
its excess counts as flat or in a slower bin.

--pipelines also draws the temporal pipeline at PIPELINE_SUPERSAMPLE (2) times the size and
box-filters it down (each 2x2 block's mean, rounded once): 4 rays a pixel a frame, each with
its history at their own grid; its diagonal pair of each block alone (2 rays a pixel a frame);
and the motion blur alone (BP_TAA=0) the same way (4 rays a pixel at the frame's instant, no
history). What a pipeline that keeps today's history and blur needs for a given excess pops.
At 320x180 the two pipelines at 640x360 take about 6 minutes a view on 2 cores alone.

The views: --z (and --seed, time 0), --view Z,SEED,TIME (repeatable) or --protocol (the
picture protocol's three views, 24 frames), as tools/film_baseline.py.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from film_baseline import add_view_arguments, figures, view_label, views_from_args

from bloom_passage.cliutil import OneLineParser
from bloom_passage.diagnostics.metrics import excess_pops
from bloom_passage.sequence import FILM_INSTANTS, FILM_SUPERSAMPLE, film_settings

DEFAULT_ESTIMATES = ((1, 1), (1, 2), (4, 1), (2, 2))
FLOW_GRADIENT = 8.0  # of 255 a pixel: below it, the film's flow there is not measured ("flat")
PIPELINE_SUPERSAMPLE = 2  # --pipelines: the pipelines drawn at this many times the size per side
DIAGONAL = ((0, 0), (1, 1))  # the cells of a 2x2 block --pipelines' pair keeps (row, column)
FLOW_BINS = (0.0, 0.25, 0.5, 1.0, 2.0, 4.0, float("inf"))  # pixels a frame


def excess_by_flow(sequence, film) -> list[tuple[str, float, float]]:
    """(bin, % of the pixel triples, % of the excess pops) for each of FLOW_BINS' speeds of the
    film's optical flow, then "flat"; sequence and film: (F, H, W) luminance stacks."""
    excess = excess_pops(sequence, film)
    middle = film[1:-1]
    gy, gx = np.gradient(middle, axis=(1, 2))
    gradient = np.hypot(gx, gy)
    flow = np.abs(film[2:] - film[:-2]) / 2.0 / np.maximum(gradient, 1e-6)
    measured = gradient > FLOW_GRADIENT
    total = max(int(excess.sum()), 1)
    rows = []
    for low, high in itertools.pairwise(FLOW_BINS):
        inside = measured & (flow >= low) & (flow < high)
        rows.append((f"{low:g}-{high:g} px/frame", 100.0 * inside.mean(), 100.0 * (excess & inside).sum() / total))
    rows.append(("flat", 100.0 * (~measured).mean(), 100.0 * (excess & ~measured).sum() / total))
    return rows


def excess_error_size(sequence, film) -> float:
    """The median over excess triples of the largest error to the film (of 255) among the
    triple's three frames: how far from the film a pixel is when it pops beyond it."""
    error = np.abs(sequence - film)
    excess = excess_pops(sequence, film)
    largest = np.maximum(np.maximum(error[:-2], error[1:-1]), error[2:])
    return float(np.median(largest[excess])) if excess.any() else 0.0


def box_down(stack, factor: int, cells=None) -> np.ndarray:
    """An (F, factor*H, factor*W, C) 8-bit stack as (F, H, W, C): each factor x factor block's
    mean over all its cells, or over `cells` ((row, column) pairs within the block) only,
    rounded once."""
    stack = np.asarray(stack, dtype=np.float64)
    frames, height, width = stack.shape[0], stack.shape[1] // factor, stack.shape[2] // factor
    if stack.shape[1] != height * factor or stack.shape[2] != width * factor:
        size = f"{stack.shape[2]}x{stack.shape[1]}"
        raise ValueError(f"a stack of {size} is not a whole number of {factor}x{factor} blocks")
    blocks = stack.reshape(frames, height, factor, width, factor, -1)
    chosen = cells or [(r, c) for r in range(factor) for c in range(factor)]
    mean = np.mean([blocks[:, :, r, :, c] for r, c in chosen], axis=0)
    return np.clip(np.rint(mean), 0, 255).astype(np.uint8)


def pipeline_rows(state, frames: int) -> list[tuple[str, int, np.ndarray]]:
    """--pipelines: (what, rays a pixel a frame, the (F, H, W, 3) stack at the view's size) of
    the default pipeline and of the motion blur alone, drawn at PIPELINE_SUPERSAMPLE times the
    size after the default's warm-up, box-filtered down; and the default's diagonal pair."""
    from dataclasses import replace

    from bloom_passage.diagnostics.temporal import DEFAULT_METHOD, Method, method_stack

    s = PIPELINE_SUPERSAMPLE
    big = replace(state, width=state.width * s, height=state.height * s).validate()
    drawn = method_stack(DEFAULT_METHOD, big, frames, 60.0)[0]
    blur = method_stack(Method("motion blur alone", "temporal", {"BP_TAA": 0}), big, frames, 60.0)[0]
    grid = f"{state.width * s}x{state.height * s}"
    return [
        (f"the default pipeline at {grid}, each {s}x{s} block's mean", s * s, box_down(drawn, s)),
        (f"the default pipeline at {grid}, each block's diagonal pair", len(DIAGONAL), box_down(drawn, s, DIAGONAL)),
        (f"the motion blur alone (no history) at {grid}, each block's mean", s * s, box_down(blur, s)),
    ]


def _figure_cell(f: dict) -> str:
    """The table's last cell: PSNR mean / worst, excess pops, popPct, FLIP mean / p95."""
    return (
        f"{f['psnr_mean']:.2f} / {f['psnr_worst']:.2f} dB, {f['excess_pct']:.2f}%, {f['pop_pct']:.2f}%, "
        f"{f['flip_mean']:.4f} / {f['flip_p95']:.4f}"
    )


def estimate_pair(text: str) -> tuple[int, int]:
    """--estimate INSTANTS,SUPERSAMPLE, each within the film's own ranges."""
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        instants, supersample = int(parts[0]), int(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected INSTANTS,SUPERSAMPLE (e.g. 4,1), got {text!r}") from None
    try:
        film_settings(instants, supersample)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return instants, supersample


def main() -> int:
    parser = OneLineParser(description=__doc__.splitlines()[0])
    add_view_arguments(parser, (6.0,))
    parser.add_argument("--estimate", type=estimate_pair, action="append", default=[], metavar="INSTANTS,SUPERSAMPLE")
    parser.add_argument(
        "--flow", action="store_true", help="also the default pipeline's excess pops by the film's optical flow"
    )
    parser.add_argument(
        "--pipelines",
        action="store_true",
        help=f"also the temporal pipeline and the motion blur alone at {PIPELINE_SUPERSAMPLE}x the size, box-filtered",
    )
    parser.add_argument("--no-estimates", action="store_true", help="with --flow or --pipelines: their figures alone")
    args = parser.parse_args()
    views, frames, states = views_from_args(parser, args)
    if args.no_estimates and (args.estimate or not (args.flow or args.pipelines)):
        parser.error("argument --no-estimates: only with --flow or --pipelines, and without --estimate")
    estimates = [] if args.no_estimates else args.estimate or list(DEFAULT_ESTIMATES)

    from bloom_passage.diagnostics.temporal import film_stack

    size = f"{FILM_SUPERSAMPLE}x{FILM_SUPERSAMPLE}"
    print(f"{args.width}x{args.height}, {frames} frames, against this tree's film ({FILM_INSTANTS} instants x {size})")
    print("| view | instants x supersample | rays a pixel | PSNR mean / worst, excess pops, popPct, FLIP mean / p95 |")
    print("|---|---|---|---|")
    for view, state in zip(views, states):
        film = film_stack(state, frames, 60.0, defines={"BP_PREFILTER": 0})
        for instants, supersample in estimates:
            estimate = film_stack(
                state,
                frames,
                60.0,
                instants=instants,
                supersample=supersample,
                defines={"BP_PREFILTER": 0},
                cache=False,
                desc=f"{instants}x{supersample}",
            )
            f = figures(estimate, film)
            print(
                f"| {view_label(view)} | {instants} x {supersample}x{supersample} | {instants * supersample**2} | "
                f"{_figure_cell(f)} |",
                flush=True,
            )
        if args.pipelines:
            for what, rays, stack in pipeline_rows(state, frames):
                f = figures(stack, film)
                print(
                    f"| {view_label(view)} | {what} | {rays} a frame | {_figure_cell(f)} |",
                    flush=True,
                )
        if args.flow:
            from bloom_passage.diagnostics.temporal import DEFAULT_METHOD, luminance_stack, method_stack

            drawn = method_stack(DEFAULT_METHOD, state, frames, 60.0)[0]
            lum, film_lum = luminance_stack(drawn), luminance_stack(film)
            rows = excess_by_flow(lum, film_lum)
            cells = "; ".join(
                f"{name}: {pixels:.0f}% of pixels, {share:.0f}% of the excess" for name, pixels, share in rows
            )
            size = excess_error_size(lum, film_lum)
            cells += f"; the error at an excess pop: median {size:.1f} of 255"
            print(f"| {view_label(view)} | the default's excess pops by the film's flow | | {cells} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
