"""The check's reports: the terminal table and its verdict line, the same table in Markdown for
a CI step summary, and an HTML page (one file and its images in a folder, opened from the
file system with no server): each view's baseline, candidate, difference and FLIP map, where
hovering the picture or pressing B swaps baseline and candidate; the measure table; and the
cost-against-picture chart with both trees on it."""

from __future__ import annotations

import html
import math
from pathlib import Path

import numpy as np

from ..diagnostics.common import upscale
from ..diagnostics.metrics import flip_map
from ..images import save_png, writing
from .decide import Verdict
from .run import CheckResult
from .suite import MEASURES


def _value(verdict: Verdict, value: float | None) -> str:
    if value is None:
        return "-"
    if verdict.measure == "violations":
        return f"{value:.0f}"
    if verdict.measure in ("flip_mean", "flip_p95", "change"):
        return f"{value:.4f}"
    if verdict.unit == "%":
        return f"{value:.3f}%"
    if verdict.unit:
        return f"{value:.2f} {verdict.unit}"
    return f"{value:.2f}"


def _signed(verdict: Verdict, worsening: float | None) -> str:
    """A worsening shown as the change a reader expects: candidate minus baseline (or its
    relative change), so a PSNR that fell reads negative."""
    if worsening is None:
        return "-"
    if not math.isfinite(worsening):
        return "+inf" if worsening > 0 else "-inf"
    delta = -worsening if MEASURES[verdict.measure].worse == "lower" else worsening
    if verdict.measure == "violations":
        return f"{delta:+.0f}"
    if verdict.measure == "ms":
        return f"x{1 + delta:.3f}"
    if verdict.change_unit == "relative":
        return f"{100 * delta:+.1f}%"
    unit = {"%": " points"}.get(verdict.change_unit, f" {verdict.change_unit}" if verdict.change_unit else "")
    return f"{delta:+.3f}{unit}"


def _change(verdict: Verdict) -> str:
    return _signed(verdict, verdict.change)


def _tolerance(verdict: Verdict) -> str:
    """The worst change that still passes, in the table's sign."""
    if MEASURES[verdict.measure].absolute:
        return f"> {verdict.tolerance:g} fails"
    if verdict.measure == "ms":
        return f"x{1 + verdict.tolerance:g}"
    sign = "-" if MEASURES[verdict.measure].worse == "lower" else "+"
    if verdict.change_unit == "relative":
        return f"{sign}{100 * verdict.tolerance:g}%"
    unit = {"%": " points"}.get(verdict.change_unit, f" {verdict.change_unit}" if verdict.change_unit else "")
    return f"{sign}{verdict.tolerance:g}{unit}"


def _p(verdict: Verdict) -> str:
    return (
        "-"
        if verdict.p_value is None
        else (f"{verdict.p_value:.1e}" if verdict.p_value < 1e-3 else f"{verdict.p_value:.3f}")
    )


COLUMNS = ("measure", "baseline", "candidate", "change", "tolerance", "p", "verdict")
SHOWN_VIEWS = 3  # views named on a regression's line (the worst first)


def rows(result: CheckResult) -> list[tuple[str, ...]]:
    return [
        (v.label, _value(v, v.baseline), _value(v, v.candidate), _change(v), _tolerance(v), _p(v), v.verdict)
        for v in result.verdicts
    ]


def regression_lines(result: CheckResult) -> list[str]:
    """One line a regression: the measure, by how much over the views, and where it shows
    most (the report and --json have every view)."""
    lines = []
    for v in result.regressions:
        shown = sorted(v.shown_views(), key=lambda w: -w.change)
        where = ", ".join(f"{w.view} ({_signed(v, w.change)})" for w in shown[:SHOWN_VIEWS])
        if len(shown) > SHOWN_VIEWS:
            where += f" and {len(shown) - SHOWN_VIEWS} more"
        if v.measure == "ms":
            lines.append(f"REGRESSION {v.label}: {_change(v)} (tolerance {_tolerance(v)}, p {_p(v)}; {v.note})")
            continue
        lines.append(
            f"REGRESSION {v.label}: {_change(v)} over {len(v.views)} views (tolerance {_tolerance(v)}, "
            f"p {_p(v)}); most at {where or 'no single view'}"
        )
    return lines


def verdict_line(result: CheckResult) -> str:
    what = (
        f"{len(result.verdicts)} measures, {len(result.views)} views"
        f"{' (--quick)' if result.quick else ''}, baseline {result.baseline['label']}, "
        f"{result.seconds:.0f} s"
    )
    if result.regressions:
        names = ", ".join(v.measure for v in result.regressions)
        return (
            f"check: FAIL, {len(result.regressions)} regression{'s' * (len(result.regressions) > 1)} ({names}): {what}"
        )
    return f"check: PASS: {what}"


def terminal_table(result: CheckResult) -> str:
    table = [COLUMNS, *rows(result)]
    widths = [max(len(r[i]) for r in table) for i in range(len(COLUMNS))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip() for r in table]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def markdown(result: CheckResult) -> str:
    out = [
        f"### bloom-passage check: {'FAIL' if result.regressions else 'PASS'}",
        "",
        f"Candidate `{result.candidate['digest'][:12]}` against {result.baseline['label']} "
        f"(`{str(result.baseline['digest'])[:12]}`), {len(result.views)} views"
        f"{' (--quick)' if result.quick else ''}, {result.candidate['renderer']}.",
        "",
        "| " + " | ".join(COLUMNS) + " |",
        "|" + "---|" * len(COLUMNS),
    ]
    out += ["| " + " | ".join(r) + " |" for r in rows(result)]
    regressions = regression_lines(result)
    if regressions:
        out += ["", *[f"- {line}" for line in regressions]]
    out += ["", verdict_line(result), ""]
    return "\n".join(out)


# ---------------------------------------------------------------------------- the HTML report
def _difference(base: np.ndarray, cand: np.ndarray) -> np.ndarray:
    """|candidate - baseline| per pixel, brightened 4x so that small changes show."""
    delta = np.abs(cand.astype(np.int16) - base.astype(np.int16)).max(axis=2)
    return np.repeat(np.clip(4 * delta, 0, 255).astype(np.uint8)[..., None], 3, axis=2)


def _magma(error: np.ndarray) -> np.ndarray:
    from matplotlib import colormaps

    return (colormaps["magma"](np.clip(error, 0.0, 1.0))[..., :3] * 255 + 0.5).astype(np.uint8)


def _chart(result: CheckResult, path: Path) -> Path:
    """PSNR to the film against the cost (field evaluations a pixel), a point per view and tree,
    an arrow from each view's baseline to its candidate; the timed ms ratio in the title."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.6), dpi=110)
    for base, cand in zip(result.base_figures, result.cand_figures):
        b, c = base.figures, cand.figures
        ax.annotate(
            "",
            (c["evaluations"], c["psnr"]),
            (b["evaluations"], b["psnr"]),
            arrowprops={"arrowstyle": "->", "color": "0.55", "lw": 0.8},
        )
    ax.scatter(
        [f.figures["evaluations"] for f in result.base_figures],
        [f.figures["psnr"] for f in result.base_figures],
        s=36,
        marker="o",
        facecolors="none",
        edgecolors="tab:blue",
        label="baseline",
    )
    ax.scatter(
        [f.figures["evaluations"] for f in result.cand_figures],
        [f.figures["psnr"] for f in result.cand_figures],
        s=30,
        marker="x",
        color="tab:red",
        label="candidate",
    )
    for view, cand in zip(result.views, result.cand_figures):
        ax.annotate(
            f"{view.width}x{view.height} z {view.z:g}",
            (cand.figures["evaluations"], cand.figures["psnr"]),
            textcoords="offset points",
            xytext=(5, 4),
            fontsize=7,
            color="0.35",
        )
    ms = result.verdict("ms")
    timed = (
        f"; ms a displayed frame {ms.candidate:.0f} against {ms.baseline:.0f} ({_change(ms)})"
        if ms.baseline is not None
        else ""
    )
    ax.set_title(f"Cost against picture, each view{timed}", fontsize=10)
    ax.set_xlabel("field evaluations a pixel (the flight march)")
    ax.set_ylabel("PSNR of the default to its film (dB)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>bloom-passage check: {status}</title>
<style>
body {{ font: 14px/1.4 system-ui, sans-serif; margin: 24px; color: #222; background: #fafafa; }}
h1 {{ font-size: 20px; }} h1.fail {{ color: #b00020; }} h1.pass {{ color: #1b5e20; }}
table {{ border-collapse: collapse; margin: 12px 0; }}
td, th {{ border: 1px solid #ccc; padding: 3px 8px; text-align: right; }}
td:first-child, th:first-child {{ text-align: left; }}
tr.regression td {{ background: #fde7ea; font-weight: 600; }}
.view {{ margin: 18px 0; padding: 10px; background: #fff; border: 1px solid #ddd; }}
.view figure {{ display: inline-block; margin: 4px 8px 4px 0; }}
.view img {{ image-rendering: pixelated; border: 1px solid #999; display: block; }}
figcaption {{ font-size: 12px; color: #555; }}
.swap {{ cursor: crosshair; }}
.hint {{ color: #555; font-size: 13px; }}
.here {{ color: #b00020; font-weight: 600; margin: 0 0 6px 0; }}
</style></head><body>
<h1 class="{css}">{verdict}</h1>
<p>Candidate <code>{cand_digest}</code> ({cand_shaders}) against {base_label} <code>{base_digest}</code>;
{renderer}. {views} views of <code>{suite}</code>, {frames} frames each after {warmup} of warm-up.</p>
{regressions}
<table><tr>{header}</tr>
{rows}
</table>
<p><img src="chart.png" alt="cost against picture"></p>
<p class="hint">Each view: hover the first picture, or press <b>B</b>, to swap the candidate for the
baseline. The difference is |candidate - baseline| brightened 4x; FLIP is the perceptual error
between them (black: none, yellow: the most).</p>
{view_blocks}
<script>
let showBaseline = false;
function paint() {{
  for (const img of document.querySelectorAll("img.swap")) {{
    const hovered = img.matches(":hover");
    const base = showBaseline !== hovered;
    img.src = base ? img.dataset.baseline : img.dataset.candidate;
    img.nextElementSibling.textContent = base ? "baseline" : "candidate";
  }}
}}
for (const img of document.querySelectorAll("img.swap")) {{
  img.addEventListener("mouseenter", paint);
  img.addEventListener("mouseleave", paint);
}}
document.addEventListener("keydown", (event) => {{
  if (event.key === "b" || event.key === "B") {{ showBaseline = !showBaseline; paint(); }}
}});
</script>
</body></html>
"""


def write_html(result: CheckResult, folder: Path) -> Path:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    _chart(result, folder / "chart.png")
    blocks = []
    for index, (view, pictures) in enumerate(zip(result.views, result.pictures)):
        middle = len(pictures.candidate) // 2
        cand = pictures.candidate[middle]
        width = max(288, view.width)  # whole-pixel enlargement: four pictures fit across
        save_png(upscale(cand, width), folder / f"view{index}-candidate.png")
        figures = [
            f'<figure><img class="swap" src="view{index}-candidate.png" '
            f'data-candidate="view{index}-candidate.png" '
            + (
                f'data-baseline="view{index}-baseline.png" '
                if pictures.baseline is not None
                else f'data-baseline="view{index}-candidate.png" '
            )
            + 'alt="candidate"><figcaption>candidate</figcaption></figure>'
        ]
        if pictures.baseline is not None:
            base = pictures.baseline[middle]
            save_png(upscale(base, width), folder / f"view{index}-baseline.png")
            save_png(upscale(_difference(base, cand), width), folder / f"view{index}-difference.png")
            save_png(upscale(_magma(flip_map(base, cand)), width), folder / f"view{index}-flip.png")
            figures += [
                f'<figure><img src="view{index}-difference.png" alt="difference"><figcaption>difference'
                f"</figcaption></figure>",
                f'<figure><img src="view{index}-flip.png" alt="FLIP"><figcaption>FLIP, baseline to '
                f"candidate</figcaption></figure>",
            ]
        save_png(upscale(pictures.film_middle, width), folder / f"view{index}-film.png")
        figures.append(
            f'<figure><img src="view{index}-film.png" alt="film"><figcaption>the candidate\'s film'
            f"</figcaption></figure>"
        )
        shown = [v.label for v in result.verdicts for w in v.views if w.view == view.label and w.shown and v.regression]
        note = f'<p class="here">Regressions shown here: {html.escape(", ".join(shown))}</p>' if shown else ""
        blocks.append(
            f'<div class="view"><h3>{html.escape(view.label)}, frame {middle} of the default pipeline</h3>'
            f"{note}{''.join(figures)}</div>"
        )
    table_rows = []
    for verdict, row in zip(result.verdicts, rows(result)):
        cells = "".join(f"<td>{html.escape(cell)}</td>" for cell in row)
        table_rows.append(f'<tr class="{"regression" if verdict.regression else ""}">{cells}</tr>')
    regressions = "".join(f"<li>{html.escape(line)}</li>" for line in regression_lines(result))
    page = _PAGE.format(
        status="FAIL" if result.regressions else "PASS",
        css="fail" if result.regressions else "pass",
        verdict=html.escape(verdict_line(result)),
        cand_digest=html.escape(result.candidate["digest"][:12]),
        cand_shaders=html.escape(result.candidate["shaders"]),
        base_label=html.escape(result.baseline["label"]),
        base_digest=html.escape(str(result.baseline["digest"])[:12]),
        renderer=html.escape(result.candidate["renderer"]),
        views=len(result.views),
        suite=html.escape(result.suite.path),
        frames=result.suite.run.frames,
        warmup=result.suite.run.warmup,
        regressions=f"<ul>{regressions}</ul>" if regressions else "",
        header="".join(f"<th>{html.escape(c)}</th>" for c in COLUMNS),
        rows="\n".join(table_rows),
        view_blocks="\n".join(blocks),
    )
    path = folder / "index.html"
    with writing(path, text=True) as handle:
        handle.write(page)
    return path
