"""The sweep's chart (sweep.png): PSNR, SSIM and ms against field evaluations per pixel, a
colour per family of settings, the adaptive front dashed and the default starred, each
label placed where it overlaps no point and no other label."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..images import writing
from .sweep import SweepResult, SweepRow

FAMILY_STYLE = {  # family: (colour, legend name)
    "factor": ("tab:blue", "step factor (0.60 default; it scales estimates only)"),
    "cap": ("tab:orange", "step cap (128 default)"),
    "min_step": ("tab:green", "minimum step (7 mm default)"),
    "combined": ("tab:purple", "combinations"),
    "variant": ("tab:brown", "one addition switched off"),
    "estimates": ("tab:olive", "petal, core, calyx estimates (before the bounds)"),
    "article": ("tab:pink", "article's march (every addition off)"),
    "fixed": ("tab:red", "uniform fixed step"),
}
VARIANT_MARKERS = {
    "BP_EXACT_BOUNDS": "v",
    "BP_FOG_CONE": "^",
    "BP_BLOOM_HEAD_BOUND": "D",
    "BP_CONE_THIN_GUARD": "X",
    "BP_COARSE_INTERIOR": "s",
}


def _short_label(row: SweepRow) -> str:
    words = row.label.split()
    if row.family == "fixed":
        return words[1]
    if row.family in ("variant", "estimates", "article", "combined"):
        return row.label
    return row.label.replace("min step ", "min ")


def _place_labels(ax, points, texts, colours, fontsize=7.0):
    """Greedy label placement in display space: each label takes the first of a ring of
    offsets around its point that overlaps no point and no label placed before it."""
    fig = ax.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    xy = ax.transData.transform(np.asarray(points, dtype=np.float64))
    taken = [(x - 4, y - 4, x + 4, y + 4) for x, y in xy]
    offsets = [
        (r * math.cos(a), r * math.sin(a))
        for r in (9, 16, 24, 34, 46)
        for a in np.radians([30, -30, 150, -150, 90, -90, 0, 180, 60, -60, 120, -120])
    ]
    for (x, y), text, colour in zip(xy, texts, colours):
        probe = fig.text(0.5, 0.5, text, fontsize=fontsize)  # measured in figure space
        bb = probe.get_window_extent(renderer)
        probe.remove()
        w, h = bb.width, bb.height
        choice = offsets[-1]
        for dx, dy in offsets:
            left = x + dx if dx >= 0 else x + dx - w
            bottom = y + dy - h / 2
            box = (left, bottom, left + w, bottom + h)
            if all(box[2] < t[0] or box[0] > t[2] or box[3] < t[1] or box[1] > t[3] for t in taken):
                choice = (dx, dy)
                taken.append(box)
                break
        dx, dy = choice
        ax.annotate(
            text,
            ax.transData.inverted().transform((x, y)),
            xytext=(dx * 72 / fig.dpi, dy * 72 / fig.dpi),
            textcoords="offset points",
            fontsize=fontsize,
            color=colour,
            ha="left" if dx >= 0 else "right",
            va="center",
            arrowprops=dict(arrowstyle="-", color=colour, lw=0.5, alpha=0.6, shrinkA=0, shrinkB=2)
            if math.hypot(dx, dy) > 12
            else None,
        )


def plot(path: Path, result: SweepResult, title: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    rows = result.rows
    default = next(r for r in rows if r.family == "default")
    fig, axes = plt.subplots(2, 2, figsize=(15, 10.5))
    panels = (
        (axes[0, 0], "psnr", "PSNR to reference (dB)", "all settings", False),
        (axes[0, 1], "psnr", "PSNR to reference (dB)", "adaptive settings only (zoom), each labelled", True),
        (axes[1, 0], "ssim", "SSIM to reference", "all settings", False),
        (axes[1, 1], "ms", "ms per frame (median, this machine only)", "all settings", False),
    )
    labels_to_place = []
    for ax, key, ylabel, subtitle, zoom in panels:
        for family, (colour, name) in FAMILY_STYLE.items():
            pts = sorted((r for r in rows if r.family == family), key=lambda r: r.evaluations)
            if not pts or (zoom and family == "fixed"):
                continue
            if family == "fixed":
                ax.plot(
                    [r.evaluations for r in pts],
                    [getattr(r, key) for r in pts],
                    "-s",
                    color=colour,
                    label=name,
                    ms=5,
                    alpha=0.85,
                )
            elif family == "variant":
                for r in pts:
                    ax.plot(
                        [r.evaluations],
                        [getattr(r, key)],
                        VARIANT_MARKERS.get(next(iter(r.defines), ""), "o"),
                        color=colour,
                        ms=7,
                        alpha=0.9,
                        label=r.label,
                    )
            elif family == "article":
                ax.plot(
                    [r.evaluations for r in pts],
                    [getattr(r, key) for r in pts],
                    "P",
                    color=colour,
                    ms=10,
                    mec="black",
                    mew=0.6,
                    label=name,
                )
            else:
                ax.plot(
                    [r.evaluations for r in pts],
                    [getattr(r, key) for r in pts],
                    "o",
                    color=colour,
                    label=name,
                    ms=5,
                    alpha=0.85,
                )
        front = sorted((r for r in rows if r.on_front), key=lambda r: r.evaluations)
        if key != "ms" and front:
            ax.plot(
                [r.evaluations for r in front],
                [getattr(r, key) for r in front],
                "--",
                color="grey",
                lw=1,
                label="adaptive front",
                zorder=1,
            )
        ax.plot(
            [default.evaluations],
            [getattr(default, key)],
            "*",
            color="gold",
            mec="black",
            mew=1.0,
            ms=20,
            label="default (bounds in full, 128, 7 mm, every addition on)",
            zorder=5,
        )
        labelled = [r for r in rows if r.family != "default" and (not zoom or r.family != "fixed")]
        if zoom:
            labelled = [r for r in labelled if r.family != "fixed"]
            pts = [(r.evaluations, getattr(r, key)) for r in labelled] + [(default.evaluations, getattr(default, key))]
            texts = [_short_label(r) for r in labelled] + ["DEFAULT"]
            colours = [FAMILY_STYLE[r.family][0] for r in labelled] + ["black"]
        else:
            fixed = [r for r in labelled if r.family == "fixed"]
            pts = [(r.evaluations, getattr(r, key)) for r in fixed]
            texts = [_short_label(r) + " m" for r in fixed]
            colours = [FAMILY_STYLE["fixed"][0]] * len(fixed)
        ax.set_xscale("log")
        ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 3.0, 5.0, 7.0)))
        ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("field evaluations per pixel (mean)")
        ax.set_ylabel(ylabel)
        ax.set_title(subtitle, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        if zoom:
            xs = [p[0] for p in pts]
            ys = [p[1] for p in pts]
            ax.set_xlim(min(xs) / 1.15, max(xs) * 1.3)  # room for the rightmost labels
            pad = 0.10 * (max(ys) - min(ys) or 1.0)
            ax.set_ylim(min(ys) - pad, max(ys) + pad)
        # Settings that land on the same point (a cap the rays never reach) share one label.
        merged: dict = {}
        for point, text, colour in zip(pts, texts, colours):
            key_xy = (round(point[0], 3), round(point[1], 4))
            if key_xy in merged:
                merged[key_xy][1].append(text)
            else:
                merged[key_xy] = (point, [text], colour)
        labels_to_place.append(
            (
                ax,
                [m[0] for m in merged.values()],
                [" = ".join(m[1]) for m in merged.values()],
                [m[2] for m in merged.values()],
            )
        )
    handles, labels = axes[0, 0].get_legend_handles_labels()
    seen = {}
    for handle, label in zip(handles, labels):
        seen.setdefault(label, handle)
    fig.legend(seen.values(), seen.keys(), fontsize=9, loc="lower center", ncol=4, frameon=False)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0.0, 0.075, 1.0, 1.0))
    for ax, pts, texts, colours in labels_to_place:  # after the layout: placement is in pixels
        _place_labels(ax, pts, texts, colours)
    with writing(path) as handle:  # written through, as every output
        fig.savefig(handle, format="png", dpi=100)
    plt.close(fig)
    return path
