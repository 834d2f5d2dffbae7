"""The pictures of `bloom-passage temporal`: the chart (PSNR and FLIP to the film against
excess pops and against the cost, a point per method) and the strip (film, raw and default
at one frame, over their excess pops)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..common import overlay
from ..metrics import luminance
from .methods import TemporalResult


def _marker(row) -> str:
    if row.label == "default":
        return "*"
    if row.label == "article's march":
        return "D"
    return "s" if row.pipeline == "raw" else "o"


def chart(path: Path, result: TemporalResult, title: str) -> Path:
    """Four panels, a point per method in one colour and marker throughout (the default the
    star, raw methods squares, the article's march a diamond), named in one legend outside
    the axes, so no label covers a point. Top: luminance PSNR to the film and FLIP to the film
    (mean; the 95th percentile an open marker joined to it) against the excess pops. Bottom:
    PSNR against the cost, as field evaluations per displayed pixel (machine-independent; the
    temporal passes add none) and as the median ms per frame measured in the same run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [row for row in result.rows if row.excess_pct is not None]
    colours = plt.get_cmap("tab20")(np.linspace(0.0, 1.0, 20))
    fig, axes = plt.subplots(2, 2, figsize=(14, 9.5))
    (pops, flip), (evaluations, time) = axes
    for index, row in enumerate(rows):
        marker, colour = _marker(row), colours[index % 20]
        size = 16 if marker == "*" else 9
        style = dict(marker=marker, ms=size, mec="black", color=colour, linestyle="none")
        label = f"{row.label}: {row.psnr_mean:.2f} dB, {row.excess_pct:.2f}%"
        if row.flip_mean is not None:
            label += f", {row.flip_mean:.3f}"
        pops.plot([row.excess_pct], [row.psnr_mean], label=label, **style)
        if row.flip_mean is not None:
            flip.plot([row.excess_pct] * 2, [row.flip_mean, row.flip_p95], color=colour, lw=1, alpha=0.7)
            flip.plot([row.excess_pct], [row.flip_p95], **{**style, "mfc": "none", "mec": colour, "ms": size * 0.8})
            flip.plot([row.excess_pct], [row.flip_mean], **style)
        if row.evaluations is not None:
            evaluations.plot([row.evaluations], [row.psnr_mean], **style)
        if row.ms is not None:
            time.plot([row.ms], [row.psnr_mean], **style)
    psnr_label = "luminance PSNR to the film (dB, mean over frames)"
    for ax, xlabel, ylabel, heading in (
        (pops, "excess pops against the film (% of pixel-frame triples)", psnr_label, title),
        (
            flip,
            "excess pops against the film (% of pixel-frame triples)",
            "FLIP to the film (filled: mean; open: 95th percentile)",
            "perceptual error (FLIP, lower is nearer the film)",
        ),
        (evaluations, "field evaluations per displayed pixel", psnr_label, "cost: the march's work (any machine)"),
        (time, "ms per frame (median, this run)", psnr_label, "cost: time on this machine, same run"),
    ):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_xlim(left=0)
        ax.grid(True, alpha=0.3)
        ax.set_title(heading, fontsize=9)
    handles, labels = pops.get_legend_handles_labels()
    fig.tight_layout()
    fig.legend(
        handles,
        labels,
        loc="center left",
        bbox_to_anchor=(1.0, 0.5),
        fontsize=8,
        title="method: PSNR, excess pops, FLIP mean",
        title_fontsize=8,
    )
    fig.savefig(path, dpi=100, bbox_inches="tight")  # the legend outside the axes, whole
    plt.close(fig)
    return path


def strip(result: TemporalResult, labels=("film", "raw", "default"), frame: int | None = None) -> np.ndarray:
    """Top: the same frame from each method; bottom: where each has excess pops."""
    frame = result.frames // 2 if frame is None else frame

    top = [result.stacks[label][frame] for label in labels]
    bottom = []
    for label in labels:
        lum = luminance(result.stacks[label][frame])
        bottom.append(overlay(lum, result.excess_maps.get(label, np.zeros_like(lum)) * 4.0))
    gap_v = np.full((top[0].shape[0], 2, 3), 255, np.uint8)
    rows = [np.concatenate([part for img in images for part in (img, gap_v)][:-1], axis=1) for images in (top, bottom)]
    gap_h = np.full((2, rows[0].shape[1], 3), 255, np.uint8)
    return np.concatenate([rows[0], gap_h, rows[1]], axis=0)
