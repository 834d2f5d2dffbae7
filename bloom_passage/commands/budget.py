"""`bloom-passage budget`: its options, their checks before any render, its summary lines and
the budget map; the measurement is diagnostics/budget.py (whose header is the help)."""

from __future__ import annotations

import argparse

from .. import settings
from ..cliutil import (
    add_define_argument,
    add_json_argument,
    add_state_arguments,
    add_verbose_argument,
    defines_from_args,
    png_path,
    state_from_args,
    state_inputs,
    unit_interval,
    write_result,
)
from ..diagnostics import budget
from ..diagnostics.budget import DEFAULT_T_HIGH, BudgetFigures, budget_map, measure, measure_views
from ..diagnostics.common import upscale
from ..images import save_png


def exhausted_text(r: BudgetFigures) -> str:
    """Four decimals and the count: one pixel in 345600 is 0.0003%, which 0.00% would hide."""
    return (
        f"exhausted {r.exhausted_pct:.4f}% ({r.exhausted_pixels} of {r.pixels} px; "
        f"{r.exhausted_t09_pixels} with T > 0.9)"
    )


def run(args) -> int:
    state = state_from_args(args)
    defines = defines_from_args(args)
    if args.views is not None:
        raise ValueError("--views: the views are given as --z Z [Z ...], as in steps and sweep")
    views = list(dict.fromkeys(args.z))
    inputs = {**state_inputs(state), "z": views, "t_high": args.t_high, "defines": defines}
    if len(views) > 1:
        if args.map:
            raise ValueError("--map draws one view: give one --z or leave out --map")
        result = measure_views(state, views, defines, args.t_high)
        print(
            f"budget: {exhausted_text(result)} (step cap with T > {args.t_high:g}; article 0.00%, 17.21% "
            f"before the fix), step cap reached {result.step_cap_pct:.2f}%, mean iterations "
            f"{result.mean_iterations:.1f}, evaluations/pixel {result.mean_evaluations:.1f} "
            f"({len(views)} views {state.width}x{state.height}, z {' '.join(f'{z:g}' for z in views)}, "
            f"seed {state.seed})"
        )
        for v in result.views:
            print(
                f"  z {v.z:g}: {exhausted_text(v)}, mean iterations {v.mean_iterations:.1f}, "
                f"evaluations/pixel {v.mean_evaluations:.1f}"
            )
        write_result(args, inputs, result)
        return 0
    frame = measure(state, defines, args.t_high)
    result = frame.figures
    d, b = result.dark_bright.dark, result.dark_bright.bright
    print(
        f"budget: {exhausted_text(result)} (step cap with T > {args.t_high:g}; article 0.00%, "
        f"17.21% before the fix), step cap reached {result.step_cap_pct:.2f}%, "
        f"mean iterations {result.mean_iterations:.1f}, evaluations/pixel {result.mean_evaluations:.1f}; "
        f"dark vs bright quarter: T {d.transmittance:.3f} vs {b.transmittance:.3f}, "
        f"material samples {d.material_samples:.1f} vs {b.material_samples:.1f} "
        f"({state.width}x{state.height}, z {state.z:g}, seed {state.seed})"
    )
    if args.map:
        max_steps = settings.value("BP_MAX_STEPS", defines)
        path = save_png(
            upscale(budget_map(frame.rgb, frame.exhausted, frame.debug.iterations, max_steps), 640), args.map
        )
        print(f"wrote {path} (left: exhausted pixels in red; right: iterations, yellow = {max_steps})")
    write_result(args, inputs, result)
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "budget", help="march budget: exhausted rays, iterations, dark vs bright statistics", description=budget.__doc__
    )
    add_state_arguments(p, width=192, height=108, views=True)
    p.add_argument(
        "--t-high",
        type=unit_interval,
        default=DEFAULT_T_HIGH,
        help=f"transmittance above which a capped ray counts as exhausted (default {DEFAULT_T_HIGH})",
    )
    outputs = p.add_argument_group("outputs (each checked before any work starts)")
    add_json_argument(outputs)
    outputs.add_argument("--map", type=png_path, help="write a PNG (.png): exhausted pixels, and iterations per pixel")
    p.add_argument("--views", nargs="+", help=argparse.SUPPRESS)  # refused with a hint: the views are --z
    add_define_argument(p)
    add_verbose_argument(p)
    p.set_defaults(func=run)
