"""`bloom-passage botany`: its options, the table it prints and the JSON it writes; the rows are
measured in diagnostics/botany.py (whose header is the help)."""

from __future__ import annotations

from ..cliutil import (
    add_define_argument,
    add_json_argument,
    add_place_arguments,
    add_verbose_argument,
    defines_from_args,
    int_in,
    write_result,
)
from ..diagnostics import botany
from ..diagnostics.botany import DEFAULT_STEP_SAMPLES, MAX_STEP_SAMPLES, BotanyTable, Row, measure


def format_table(rows: list[Row]) -> str:
    header = ("item", "literature", "ours", "verdict")
    cells = [header] + [(r.item, r.literature, r.ours, r.verdict) for r in rows]
    widths = [max(len(c[i]) for c in cells) for i in range(4)]
    lines = [" | ".join(c[i].ljust(widths[i]) for i in range(4)).rstrip() for c in cells]
    lines.insert(1, "-+-".join("-" * w for w in widths))
    return "\n".join(lines)


def run(args) -> int:
    defines = defines_from_args(args)
    table = BotanyTable(measure(args.seed, args.z, args.step_samples, defines))
    others = "; ".join(f"{r.item}: {r.verdict}" for r in table.rows if not r.matches)
    print(
        f"botany: {table.matched} of {len(table.rows)} rows Match"
        + (f" ({others})" if others else "")
        + f", seed {args.seed}, z {args.z:g}"
        + (f", defines {defines}" if defines else "")
    )
    print(format_table(table.rows))
    for r in table.rows:
        if r.note:
            print(f"  {r.item}: {r.note}")
    inputs = {"seed": args.seed, "z": args.z, "step_samples": args.step_samples, "defines": defines}
    write_result(args, inputs, table)
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "botany", help="the article's literature table, each row measured through the probe", description=botany.__doc__
    )
    add_place_arguments(p, time=False, z_note=" for the step row, which sets every flower's bloom")
    p.add_argument(
        "--step-samples",
        type=int_in(4, MAX_STEP_SAMPLES, "one per stratum at least; memory"),
        default=DEFAULT_STEP_SAMPLES,
        help=f"samples of the step row, 4..{MAX_STEP_SAMPLES} (default {DEFAULT_STEP_SAMPLES})",
    )
    add_json_argument(p, "the table")
    add_define_argument(p)
    add_verbose_argument(p)
    p.set_defaults(func=run)
