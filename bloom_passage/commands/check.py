"""`bloom-passage check`: is this shader edit worse than the accepted scene, beyond noise, and
where? A render-regression gate: the candidate (the shader folder in use,
BLOOM_PASSAGE_SHADER_DIR or the package's) against a baseline (--baseline: a shader folder, or
a git commit, branch or tag of the repository the command runs in; without it, the accepted
baseline of check-baseline.json), on the views and tolerances of the suite (check.toml). Each
measure is taken on every view for both trees: popPct of raw and of the default pipeline;
against each tree's own film: excess pops, luminance PSNR and FLIP (mean and 95th percentile);
step violations; budget exhaustion; field evaluations a pixel; and ms a displayed frame, the
two trees' frames interleaved in one run. A measure regresses when its change is worse than
its tolerance and significant across the views (docs/check.md). Exit 0: pass; 3: a regression;
2: bad input; 1: a shader that does not compile, or a missing environment.
"""

from __future__ import annotations

import argparse
import datetime
import sys
from pathlib import Path

from ..check.baseline import BASELINE_FILE, Accepted, load_accepted, view_key, write_accepted
from ..check.report import markdown, regression_lines, terminal_table, verdict_line, write_html
from ..check.run import Baseline, run_check
from ..check.suite import PICTURE_CHANGE, default_suite_path, load_suite
from ..cliutil import (
    add_cluster_arguments,
    add_json_argument,
    add_verbose_argument,
    backend_from_args,
    output_file,
    output_folder,
    write_result,
)
from ..images import writing
from ..resources import shader_dir
from ..trees import committed_shaders, head_shaders_digest, repository_root, shader_digest, shader_folder

REGRESSION_EXIT = 3
MAX_REASON = 200


def _reason(text: str) -> str:
    text = text.strip()
    if not text or "\n" in text or len(text) > MAX_REASON or not text.isprintable():
        raise argparse.ArgumentTypeError(f"must be one printable line of 1..{MAX_REASON} characters, got {text!r}")
    return text


def _baseline(args, root: Path | None) -> tuple[Baseline, Path | None]:
    """The baseline the options ask for, and the accepted file's path (for --accept)."""
    accepted_path = root / BASELINE_FILE if root is not None else None
    if args.baseline is not None:
        sha, folder = shader_folder(args.baseline)
        label = f"commit {sha[:12]} ({args.baseline})" if sha else f"folder {folder}"
        return Baseline(label, folder, sha), accepted_path
    if accepted_path is None:
        raise ValueError(
            f"--baseline: {Path.cwd()} is not in a git repository, so there is no accepted baseline "
            f"({BASELINE_FILE}); give --baseline FOLDER"
        )
    accepted = load_accepted(accepted_path)
    if accepted is None:
        raise ValueError(
            f"--baseline: {accepted_path} does not exist; give --baseline REF, or record the "
            "current shaders with --accept REASON"
        )
    folder, sha = None, None
    try:
        sha, folder = committed_shaders(accepted.commit, root)
    except ValueError:
        sys.stderr.write(
            f"bloom-passage check: the accepted commit {accepted.commit[:12]} is not in this clone: "
            "comparing with its stored figures only (no timing, no picture change)\n"
        )
    label = f"the accepted baseline {accepted.commit[:12]} ({accepted.reason})"
    if folder is not None and shader_digest(folder) != accepted.shader_digest:
        raise ValueError(
            f"{accepted_path}: commit {accepted.commit[:12]}'s shaders are not the digest it records; "
            "record the baseline again with --accept REASON"
        )
    return Baseline(label, folder, sha, accepted), accepted_path


def _own_figures(data: dict) -> dict:
    """A view's figures of the tree alone: the picture's change is against the baseline of one
    run, not the tree's."""
    return {part: {k: v for k, v in values.items() if k != PICTURE_CHANGE} for part, values in data.items()}


def _accept(args, root: Path | None, candidate: Path, result, accepted_path: Path | None) -> Path:
    if root is None or accepted_path is None:
        raise ValueError("--accept: needs a git repository (the accepted baseline names a commit)")
    head = head_shaders_digest(root)
    if head is None or head[1] != shader_digest(candidate):
        raise ValueError(
            "--accept: the candidate's shaders are not HEAD's: commit the shader change first, so that "
            "the accepted commit holds them"
        )
    previous = load_accepted(accepted_path)
    figures = {}
    if previous is not None and previous.shader_digest == head[1] and previous.suite_digest == result.suite.digest():
        figures = dict(previous.figures)  # the same shaders: keep other renderers' figures
    figures[result.candidate["renderer"]] = {
        view_key(v.key()): _own_figures(f.to_json()) for v, f in zip(result.views, result.cand_figures)
    }
    accepted = Accepted(
        head[0],
        head[1],
        args.accept,
        datetime.date.today().isoformat(),
        result.suite.digest(),
        figures,
        previous.history if previous else [],
    )
    return write_accepted(accepted_path, accepted)


def run(args) -> int:
    root = repository_root()
    if args.accept is not None and args.quick:
        raise ValueError("--accept records the whole suite's figures: leave out --quick")
    suite_path = Path(args.suite) if args.suite else default_suite_path(root)
    suite = load_suite(suite_path)
    candidate = shader_dir()
    baseline, accepted_path = _baseline(args, root)
    chosen = suite.quick() if args.quick else suite
    if not chosen.views:
        raise ValueError(f"--quick: {suite_path} marks no [[view]] quick = true")
    say = None if args.quiet else (lambda line: sys.stderr.write(line + "\n"))
    with backend_from_args(args) as runner:
        result = run_check(
            chosen, candidate, baseline, quick=args.quick, use_cache=not args.no_cache, runner=runner, say=say
        )
    print(terminal_table(result))
    for line in regression_lines(result):
        print(line)
    inputs = {"suite": str(suite_path), "baseline": args.baseline, "quick": args.quick, "candidate": str(candidate)}
    write_result(args, inputs, result.to_json())
    if args.markdown:
        with writing(args.markdown, text=True) as handle:
            handle.write(markdown(result))
        print(f"wrote {args.markdown}")
    if args.report:
        print(f"wrote {write_html(result, Path(args.report))}")
    if args.accept is not None:
        print(
            f"wrote {_accept(args, root, candidate, result, accepted_path)}: the candidate is the accepted "
            f"baseline ({args.accept})"
        )
        print(verdict_line(result))
        return 0
    print(verdict_line(result))
    return REGRESSION_EXIT if result.regressions else 0


def register(sub) -> None:
    p = sub.add_parser(
        "check",
        help="a gate for shader edits: the candidate against a baseline, measure by measure",
        description=__doc__,
    )
    p.add_argument(
        "--baseline",
        metavar="REF",
        help="a shader folder, or a git commit, branch or tag of this repository (default: the accepted "
        f"baseline in {BASELINE_FILE})",
    )
    p.add_argument(
        "--suite", metavar="FILE", help="the suite's views and tolerances (default: check.toml at the repository's top)"
    )
    p.add_argument("--quick", action="store_true", help="the suite's quick views only (about a minute)")
    p.add_argument(
        "--accept",
        type=_reason,
        metavar="REASON",
        help="record the candidate (HEAD's shaders) as the accepted baseline, with a one-line reason",
    )
    p.add_argument("--no-cache", action="store_true", help="measure the baseline again instead of reading the cache")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    outputs = p.add_argument_group("outputs (each checked before any work starts)")
    add_json_argument(outputs, "the figures and verdicts (- for standard output)")
    outputs.add_argument(
        "--markdown",
        type=output_file,
        metavar="FILE",
        help="the table in Markdown, for a CI step summary ($GITHUB_STEP_SUMMARY)",
    )
    outputs.add_argument(
        "--report",
        type=output_folder,
        metavar="DIR",
        help="an HTML report (index.html and its images), opened from the file system",
    )
    add_cluster_arguments(p, "views (a task each; the timing runs here, interleaved)")
    add_verbose_argument(p)
    p.set_defaults(func=run)
