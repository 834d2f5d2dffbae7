"""The pictures of `bloom-passage temporal`: the chart (PSNR to the film against excess pops,
a point per method) and the strip (film, raw and default at one frame, over their excess
pops)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..common import overlay
from ..metrics import luminance
from .methods import TemporalResult


def chart(path: Path, result: TemporalResult, title: str) -> Path:
    """Left: PSNR to the film against excess pops, a point per method. Right: the same PSNR
    against the cost, field evaluations per displayed pixel (machine-independent; the
    temporal passes add none), each point labelled with its excess pops. The default is the
    star, raw methods squares, the article's march a diamond."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, cost) = plt.subplots(1, 2, figsize=(14, 5.5))
    for row in result.rows:
        if row.excess_pct is None:
            continue
        marker = (
            "*"
            if row.label == "default"
            else "D"
            if row.label == "article's march"
            else "s"
            if row.pipeline == "raw"
            else "o"
        )
        size = 16 if marker == "*" else 9
        ax.plot([row.excess_pct], [row.psnr_mean], marker, ms=size, mec="black", label=row.label)
        ax.annotate(row.label, (row.excess_pct, row.psnr_mean), xytext=(7, 5), textcoords="offset points", fontsize=8)
        if row.evaluations is not None:
            cost.plot([row.evaluations], [row.psnr_mean], marker, ms=size, mec="black")
            cost.annotate(
                f"{row.label} ({row.excess_pct:.2f}%)",
                (row.evaluations, row.psnr_mean),
                xytext=(7, 5),
                textcoords="offset points",
                fontsize=8,
            )
    ax.set_xlabel("excess pops against the film (% of pixel-frame triples)")
    ax.set_ylabel("luminance PSNR to the film (dB, mean over frames)")
    ax.set_xlim(left=0)
    ax.grid(True, alpha=0.3)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="lower left")
    cost.set_xlabel("field evaluations per displayed pixel (the cost; excess pops in brackets)")
    cost.set_ylabel("luminance PSNR to the film (dB, mean over frames)")
    cost.set_xlim(left=0)
    cost.grid(True, alpha=0.3)
    cost.set_title("cost against the picture", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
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
