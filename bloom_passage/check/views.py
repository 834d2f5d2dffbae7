"""One view of the check's suite measured with the shaders of this process (the worker of one
tree: BLOOM_PASSAGE_SHADER_DIR), the same way for the candidate and the baseline.

For the view's fixed-clock flight (Run.frames frames; the temporal pipeline after Run.warmup
frames of flight): the raw march, the default pipeline and the film of the same frames (the
raw march integrated over each frame's shutter and supersampled: bloom_passage.sequence,
cached like every film); popPct of raw and default, and the default against its own film:
excess pops, luminance PSNR, FLIP mean and 95th percentile (each also per frame, for the
per-view test); the flight march's budget (rays at the step cap with light left) and field
evaluations a pixel from its debug target at the first frame; and the step test's
violations at the view's seed, z and time (bloom_passage.diagnostics.steps).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import settings
from ..diagnostics import budget, steps
from ..diagnostics.metrics import (
    FLIP_PERCENTILE,
    POP_THRESHOLD,
    compare_with_film,
    excess_pops,
    flip_map,
    second_differences,
)
from ..diagnostics.temporal import DEFAULT_METHOD, METHODS, film_stack, luminance_stack, march_defines, method_stack
from .suite import Run, View

RAW = next(m for m in METHODS if m.label == "raw")


@dataclass
class ViewFigures:
    """A view's figure for each measure (suite.MEASURES' names) and, for the per-frame ones,
    the series over its frames (or frame triples, for the pops)."""

    figures: dict[str, float]
    series: dict[str, list[float]] = field(default_factory=dict)

    def to_json(self) -> dict:
        return {"figures": self.figures, "series": self.series}

    @classmethod
    def from_json(cls, data: dict) -> ViewFigures:
        return cls(dict(data["figures"]), {k: list(v) for k, v in data.get("series", {}).items()})


@dataclass
class ViewFrames:
    """What the report shows and the picture change compares: the default pipeline's frames,
    and the middle frame of the raw march and of the film."""

    default: np.ndarray  # (F, H, W, 3) uint8
    raw_middle: np.ndarray
    film_middle: np.ndarray


def pop_series(lum: np.ndarray) -> np.ndarray:
    """% of pixels popping in each frame triple (SPEC §10; their mean is popPct)."""
    return 100.0 * (np.abs(second_differences(lum)) > POP_THRESHOLD).mean(axis=(1, 2))


def excess_series(lum: np.ndarray, film: np.ndarray) -> np.ndarray:
    """% of pixels popping beyond the film in each triple (their mean is the excess pops)."""
    return 100.0 * excess_pops(lum, film).mean(axis=(1, 2))


def flip_maps(reference: np.ndarray, test: np.ndarray) -> np.ndarray:
    return np.stack([flip_map(r, t) for r, t in zip(reference, test)])


def default_frames(view: View, run: Run) -> np.ndarray:
    """The default pipeline's measured frames of the view (after the warm-up)."""
    stack, _ = method_stack(DEFAULT_METHOD, view.state(run.speed), run.frames, run.fps, run.warmup)
    return stack


def measure_view(view: View, run: Run, cache: bool = True) -> tuple[ViewFigures, ViewFrames]:
    state = view.state(run.speed).validate_sequence(run.frames + 1, run.fps, warmup=run.warmup)
    film = film_stack(
        state,
        run.frames,
        run.fps,
        instants=run.film_instants,
        supersample=run.film_supersample,
        defines={"BP_PREFILTER": 0},
        cache=cache,
        desc=f"film, {view.label}",
    )
    raw, _ = method_stack(RAW, state, run.frames, run.fps)
    default = default_frames(view, run)
    lum_film, lum_raw, lum_default = (luminance_stack(s) for s in (film, raw, default))
    comparison = compare_with_film(lum_default, lum_film)
    maps = flip_maps(film, default)
    flight = budget.measure(state, defines=march_defines({}, "temporal")).figures
    report, _ = steps.run_factor(settings.value("BP_STEP_FACTOR"), run.step_samples, view.seed, view.z, view.time)
    pops_raw, pops_default = pop_series(lum_raw), pop_series(lum_default)
    excess = excess_series(lum_default, lum_film)
    flip_means = maps.mean(axis=(1, 2))
    flip_p95s = np.percentile(maps.reshape(len(maps), -1), FLIP_PERCENTILE, axis=1)
    figures = {
        "pop_raw": float(pops_raw.mean()),
        "pop_default": float(pops_default.mean()),
        "excess": float(comparison.excess_pct),
        "psnr": float(comparison.psnr_mean),
        "flip_mean": float(maps.mean()),
        "flip_p95": float(np.percentile(maps, FLIP_PERCENTILE)),
        "violations": float(report.violations),
        "exhausted": float(flight.exhausted_pct),
        "evaluations": float(flight.mean_evaluations),
    }
    series = {
        "pop_raw": pops_raw.tolist(),
        "pop_default": pops_default.tolist(),
        "excess": excess.tolist(),
        "psnr": [float(v) for v in comparison.psnr],
        "flip_mean": flip_means.tolist(),
        "flip_p95": flip_p95s.tolist(),
    }
    middle = run.frames // 2
    return ViewFigures(figures, series), ViewFrames(default, raw[middle], film[middle])
