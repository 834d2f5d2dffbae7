"""`bloom-passage temporal --still`: the held camera (the page paused). The accumulation,
frame by frame, against the converged march (the sweep's 5 mm uniform reference) averaged
over the same sub-pixel jitter positions; one raw frame and the flight's adaptive march
over those positions for comparison; and the popPct of the held camera in the wind."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, replace

import numpy as np

from ...cache import cached
from ...pipeline import STILL_FRAMES, Pipeline, still_frames
from ...progress import progress
from ...renderer import Renderer
from ..metrics import flicker_metrics
from ..sweep import fixed_march
from .methods import Method, _film_key, luminance_stack, method_stack


@dataclass
class StillResult:
    psnr: list[float]  # accumulated frame k (1-based) against the converged reference
    single_frame_psnr: float  # one raw frame (no jitter) against the same reference
    march_ceiling_psnr: float  # the flight's adaptive march over the same jitter positions, no history
    reference: dict
    width: int
    height: int
    z: float
    seed: int
    pop_pct: float  # popPct of the held camera with the wind still blowing


def jitter_mean(state, frames: int, defines: dict) -> np.ndarray:
    """The march with these defines averaged over the sub-pixel jitter positions of the first
    `frames` frames of the accumulation, in display values (float, 0-255, undithered)."""

    pipeline = Pipeline("temporal", defines)
    pipeline._allocate(state.width, state.height)
    total = np.zeros((state.height, state.width, 3), np.float64)
    for k in progress(range(frames), frames, "jittered march"):
        pipeline.frame_index = k
        pipeline.run_pass(0, pipeline.frame_uniforms(state))
        total += pipeline.read("frame")[..., :3]
    return 255.0 * total / frames


def converged_reference(state, frames: int = STILL_FRAMES, step: float = 0.005, cache: bool = True) -> np.ndarray:
    """The sweep's converged march (uniform `step`) averaged over the same sub-pixel jitter
    positions the accumulation visits, in display values (float, 0-255, undithered)."""

    defines = {**fixed_march(step), "BP_PREFILTER": 0}
    key = hashlib.sha256(f"{_film_key(state, frames, 0.0, 0, 0, 0.0, defines)}-still".encode()).hexdigest()[:24]
    return cached(
        "still",
        key,
        lambda: jitter_mean(state, frames, defines),
        shape=(state.height, state.width, 3),
        dtype=np.float64,
        enabled=cache,
    )


def run_still(
    state, frames: int = STILL_FRAMES, defines=None, cache: bool = True, flicker_frames: int = 24
) -> StillResult:
    from skimage.metrics import peak_signal_noise_ratio

    held = replace(state, speed=0.0)
    reference = converged_reference(held, frames, cache=cache)
    pipeline = Pipeline("temporal", defines)
    psnr = [
        float(peak_signal_noise_ratio(reference, image.astype(np.float64), data_range=255))
        for image in progress(still_frames(pipeline, held, frames), frames, "still")
    ]
    single = Renderer(defines=defines).render(held).astype(np.float64)
    # What a perfect accumulation of the flight's adaptive march could reach: its mean over
    # the same sub-pixel positions (the film's march, integrated over the pixel) against the
    # 5 mm one. Held, the march refines (BP_TAA_HELD_STEP), so the accumulation can pass it.
    ceiling = jitter_mean(held, frames, {**dict(defines or {}), "BP_PREFILTER": 0, "BP_TAA_HELD_STEP": 1.0})
    # The still camera's popPct: camera held, wind blowing (the article's 0.03%), after warm-up.
    stack, _ = method_stack(Method("default", "temporal", dict(defines or {})), held, flicker_frames, 60.0)
    return StillResult(
        psnr,
        float(peak_signal_noise_ratio(reference, single, data_range=255)),
        float(peak_signal_noise_ratio(reference, ceiling, data_range=255)),
        {"step": 0.005, "jitter_frames": frames},
        state.width,
        state.height,
        state.z,
        state.seed,
        flicker_metrics(luminance_stack(stack)).pop_pct,
    )
