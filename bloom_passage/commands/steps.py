"""`bloom-passage steps`: its options, their checks before any sampling, and its summary line or
factor table; the step test is diagnostics/steps.py (whose header is the help)."""

from __future__ import annotations

from .. import settings
from ..cliutil import (
    add_cluster_arguments,
    add_define_argument,
    add_json_argument,
    add_place_arguments,
    add_verbose_argument,
    backend_from_args,
    defines_from_args,
    int_in,
    setting_value,
    write_result,
)
from ..diagnostics import steps
from ..diagnostics.steps import DEFAULT_SAMPLES, MAX_SAMPLES, STRATA, SWEEP_FACTORS, StepReport, run_factor, run_many
from ..progress import progress


def _ratio_text(value) -> str:
    return "—" if value is None else f"{value:.3f}"


def _line(r: StepReport) -> str:
    mats = ", ".join(f"{k} {v}" for k, v in r.by_material.items() if v)
    return (
        f"factor {r.factor:.2f}: {r.violations} of {r.samples} samples ({r.violation_pct:.2f}%) violate the "
        f"claimed distance (tunnels {r.tunnel_pct:.2f}%), worst ratio {_ratio_text(r.worst_ratio)}"
        + (f"; material hit: {mats}" if mats else "")
        + f"; {r.estimate_claims} claims set by estimates"
        + f"; apart from that, the 7 mm minimum step lands in material at {r.min_step_pct:.2f}%"
    )


def _print_run(r: StepReport) -> None:
    """One run of several, as it arrives."""
    print("steps: " + _line(r) + f" (seed {r.seed}, z {r.z:g})", flush=True)


def run(args) -> int:
    defines = defines_from_args(args)
    if "BP_STEP_FACTOR" in defines:
        raise ValueError("set the step factor with --factor, not --define BP_STEP_FACTOR")
    seeds, zs = list(dict.fromkeys(args.seed)), list(dict.fromkeys(args.z))
    if args.factor is None:
        args.factor = settings.value("BP_STEP_FACTOR")
    several = len(seeds) * len(zs) > 1
    if args.ray is not None and (not several or args.factors is not None):
        raise ValueError(
            "--ray runs the step test over several --seed or --z values, a task each; "
            "one run (or --factors compared on one set of points) renders here"
        )
    if args.factors is not None and several:
        raise ValueError("--factors compares factors on one set of points: give one --seed and one --z")
    if args.factors is not None:
        args.factors = args.factors or list(SWEEP_FACTORS)
    with backend_from_args(args) as runner:  # one run, or --factors, renders here (refused on Ray above)
        results = _measure(args, defines, seeds, zs, several, runner)
    inputs = {
        "seed": seeds,
        "z": zs,
        "time": args.time,
        "factor": args.factor,
        "factors": args.factors,
        "samples": args.samples,
        "defines": defines,
    }
    write_result(args, inputs, results)
    return 0


def _measure(args, defines, seeds, zs, several, runner):
    if args.factors is not None:
        seed, z = seeds[0], zs[0]
        rows, points = [], None
        for factor in progress(
            args.factors, len(args.factors), "steps", unit="factor", stages=True, label=lambda f: f"{f:g}"
        ):
            result, points = run_factor(factor, args.samples, seed, z, args.time, defines, points)
            rows.append(result)
        print(
            f"step violations, {args.samples} samples (same points and directions for each factor), "
            f"seed {seed}, z {z:g}" + (f", defines {defines}" if defines else "")
        )
        print(
            "factor | claim violated          tunnel  worst | material hit: wall petal core calyx stem |"
            " min step lands | mean claim"
        )
        for r in rows:
            m = r.by_material
            print(
                f" {r.factor:.2f}  | {r.violations:7d} ({r.violation_pct:5.2f}%) {r.tunnel_pct:7.2f}%  "
                f"{_ratio_text(r.worst_ratio):>5} |               {m['wall']:4d} {m['petal']:5d} {m['core']:4d}"
                f" {m['calyx']:5d} {m['stem']:4d} | {r.min_step_pct:13.2f}% | {r.mean_claimed:.3f} m"
            )
        print("article: factor 0.60 0.29% after the wall fix (8.06%, worst 0.016, before it); 0.85 breaks")
        return rows
    if several:
        payload = run_many(args.factor, args.samples, seeds, zs, args.time, defines, runner, on_run=_print_run)
        t = payload.total
        mats = ", ".join(f"{k} {v}" for k, v in t.by_material.items() if v)
        print(
            f"steps: {t.violations} violations in {t.samples} samples at factor {args.factor:g} "
            f"({len(payload.runs)} runs: seeds {' '.join(map(str, seeds))}, z {' '.join(f'{z:g}' for z in zs)})"
            + (f"; material hit: {mats}" if mats else "")
            + f"; {t.estimate_claims} claims set by estimates"
        )
        return payload
    payload, _ = run_factor(args.factor, args.samples, seeds[0], zs[0], args.time, defines)
    print("steps: " + _line(payload) + f" (seed {seeds[0]}, z {zs[0]:g}; article 0.29% at 0.60)")
    return payload


def register(sub) -> None:
    p = sub.add_parser(
        "steps",
        help="step violations: material inside the distance the march claims empty (factor * d_macro)",
        description=steps.__doc__,
    )
    p.add_argument(
        "--samples",
        type=int_in(len(STRATA), MAX_SAMPLES, "one per stratum at least"),
        default=DEFAULT_SAMPLES,
        help=f"empty sample points, {len(STRATA)}..{MAX_SAMPLES} (default {DEFAULT_SAMPLES})",
    )
    p.add_argument(
        "--factor",
        type=setting_value("BP_STEP_FACTOR"),
        help="BP_STEP_FACTOR, in its range in shaders/settings.glsl (default: its default there, 0.60)",
    )
    add_place_arguments(
        p,
        several=True,
        seed_note=", which also seeds the sampling (a run for each seed and z, the counts summed)",
        z_note=", which sets every flower's bloom; the points span z-1..z+11",
    )
    p.add_argument(
        "--factors",
        type=setting_value("BP_STEP_FACTOR"),
        nargs="*",
        metavar="F",
        help=f"compare these factors on the same points (none given: {' '.join(map(str, SWEEP_FACTORS))})",
    )
    add_json_argument(p)
    add_define_argument(p)
    add_cluster_arguments(p, "runs over several --seed or --z (a task each)")
    add_verbose_argument(p)
    p.set_defaults(func=run)
