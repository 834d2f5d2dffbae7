"""`bloom-passage sweep`: its options, their checks before any render, its table and the files
it writes (sweep.csv, sweep.json, sweep.png, sweep-views.png); the sweep is
diagnostics/sweep.py (whose header is the help), its chart diagnostics/sweep_chart.py."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..cliutil import (
    add_cluster_arguments,
    add_define_argument,
    add_json_argument,
    add_state_arguments,
    add_verbose_argument,
    backend_from_args,
    defines_from_args,
    envelope,
    nonnegative_int,
    state_from_args,
    state_inputs,
    write_result,
)
from ..cliutil.outputs import output_folder_for
from ..diagnostics import sweep
from ..diagnostics.common import upscale, write_json
from ..diagnostics.sweep import run_sweep, settings, write_csv
from ..diagnostics.sweep_chart import plot
from ..images import save_png


def run(args) -> int:
    state = state_from_args(args)
    defines = defines_from_args(args)
    views = list(dict.fromkeys(args.z))
    states = [replace(state, z=z).validate() for z in views]
    out_dir = Path(args.out_dir)  # made only once the states are known to be good
    with backend_from_args(args) as runner:
        result = run_sweep(
            states,
            settings(args.quick),
            repeats=args.repeats,
            check_reference=args.check_reference,
            runner=runner,
            defines=defines,
        )
    images = result.images
    rows = result.rows
    print(
        f"sweep: {len(rows)} settings, {len(states)} views {state.width}x{state.height}, seed {state.seed}; "
        f"reference {result.reference['evaluations']:.0f} evaluations/pixel"
        + (f", its PSNR to a finer one {result.reference_check['psnr']:.1f} dB" if result.reference_check else "")
        + (f", defines {defines}" if defines else "")
    )
    print("setting                 evals/px   ms/frame   PSNR dB   SSIM    exhausted  front")
    for r in rows:
        print(
            f"{r.label:<22} {r.evaluations:8.1f} {r.ms:9.1f} {r.psnr:9.2f} {r.ssim:7.4f}"
            f" {r.exhausted_pct:8.2f}%  {'*' if r.on_front else ''}"
        )
    out_dir.mkdir(parents=True, exist_ok=True)
    write_csv(out_dir / "sweep.csv", rows)
    inputs = {
        **state_inputs(state),
        "z": views,
        "repeats": args.repeats,
        "quick": args.quick,
        "check_reference": args.check_reference,
        "defines": defines,
    }
    written = [out_dir / "sweep.csv", write_json(out_dir / "sweep.json", envelope(args.command, inputs, result))]
    plot(
        out_dir / "sweep.png",
        result,
        f"March settings against a converged reference: {len(states)} views {state.width}x{state.height}, "
        f"seed {state.seed}, z {', '.join(f'{z:g}' for z in views)}",
    )
    written.append(out_dir / "sweep.png")
    if images and "default" in images:
        # Top: the default march; middle (when swept): the thin-sheet guard off, the
        # shredding it fixed; bottom: the reference both are measured against.
        strips = [np.concatenate(images[k], axis=1) for k in ("default", "thin guard off", "reference") if k in images]
        gap = np.full((2, strips[0].shape[1], 3), 255, np.uint8)
        stacked = [part for strip in strips for part in (strip, gap)][:-1]
        written.append(save_png(upscale(np.concatenate(stacked, axis=0), 960), out_dir / "sweep-views.png"))
    print("wrote " + ", ".join(str(p) for p in written))
    write_result(args, inputs, result)
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "sweep", help="march settings: cost (evaluations, ms) against error to a reference", description=sweep.__doc__
    )
    add_state_arguments(p, width=128, height=72, z=(6.0, 14.0, 23.0), views=True)
    p.add_argument(
        "--repeats", type=nonnegative_int, default=5, help="timed renders per view, median kept (default 5; 0 skips)"
    )
    p.add_argument("--quick", action="store_true", help="four settings only (a smoke run)")
    p.add_argument(
        "--check-reference",
        action="store_true",
        help="also render a reference with half the step and report its PSNR to the reference",
    )
    outputs = p.add_argument_group("outputs (each checked before any work starts)")
    outputs.add_argument(
        "--out-dir",
        type=output_folder_for("sweep.csv", "sweep.json", "sweep.png", "sweep-views.png"),
        required=True,
        help="folder for sweep.csv, sweep.json (what --json writes), sweep.png and sweep-views.png "
        "(made when they are written)",
    )
    add_json_argument(outputs, "the figures (as sweep.json)")
    add_define_argument(p)
    add_cluster_arguments(p, "settings and timing passes (a task each)")
    add_verbose_argument(p)
    p.set_defaults(func=run)
