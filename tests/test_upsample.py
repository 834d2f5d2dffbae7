"""Temporal upsampling (BP_TAA_UPSAMPLE, docs/motion.md): the march draws one pixel of each
N x N block per frame, in turn, into targets of the march's size, and the resolve fills the
rest from the history. Checked: the targets' sizes, that every output pixel is drawn exactly
once per cycle of N^2 frames (the march's and the resolve's phases agree), that a drawn
pixel takes the march's own sample, and that at N = 1 every pixel is the march's."""

from dataclasses import replace

import numpy as np
import pytest

from bloom_passage.pipeline import Pipeline
from bloom_passage.state import FrameState

STATE = FrameState(width=23, height=13, z=6.0)  # odd sizes: the march's round up


def test_the_march_targets_are_the_output_over_the_factor_rounded_up(gl_context):
    pipeline = Pipeline("temporal", {"BP_TAA_UPSAMPLE": 2})
    image = pipeline.render(STATE)
    assert image.shape == (13, 23, 3)
    assert pipeline.read("frame").shape == (7, 12, 4)
    assert pipeline.read("motion").shape == (7, 12, 4)
    assert pipeline.read("history").shape == (13, 23, 4)
    assert Pipeline("temporal", {"BP_TAA_UPSAMPLE": 2, "BP_TAA": 0}).upsample == 1  # nothing fills the rest


@pytest.mark.parametrize("factor", [2, 3])
def test_held_every_pixel_is_drawn_once_per_cycle(gl_context, factor):
    """Held, the history's count (its alpha) grows only where the march drew the pixel: after
    k whole cycles every pixel holds exactly k samples. A march and resolve that disagreed on
    the phase would leave some pixels at 0 and others ahead."""
    pipeline = Pipeline("temporal", {"BP_TAA_UPSAMPLE": factor})
    cells = factor * factor
    for frame in range(2 * cells):
        pipeline.render(STATE)
        # (the count is read through the history's Catmull-Rom filter, and a held camera's
        # motion is zero only to float precision: measured within 0.0015 of whole numbers)
        counts = pipeline.read("history:previous")[..., 3]
        if frame + 1 in (cells, 2 * cells):
            assert np.abs(counts - (frame + 1) // cells).max() < 0.01, np.unique(np.round(counts, 3))
        elif frame == 0:
            assert np.isclose(counts.mean(), 1.0 / cells, atol=0.1)  # a quarter (ninth) drawn


def test_a_drawn_pixel_takes_the_march_sample(gl_context):
    """The first frame after a reset: a drawn pixel is its march pixel's value exactly, and
    the others are interpolated between drawn ones (so no pixel is left black)."""
    pipeline = Pipeline("temporal", {"BP_TAA_UPSAMPLE": 2, "BP_MOTION_BLUR": 0})
    pipeline.render(STATE)
    history = pipeline.read("history:previous")
    march = pipeline.read("frame")
    # frame 0 draws phase (0, 0): output pixel (2i, 2j) from march pixel (i, j), rows counted
    # from the bottom as GL does (read() returns top-first rows).
    history_gl, march_gl = history[::-1], march[::-1]
    drawn = history_gl[0::2, 0::2, :3]
    np.testing.assert_array_equal(drawn, march_gl[: drawn.shape[0], : drawn.shape[1], :3])
    assert history_gl[..., 3].sum() == drawn.shape[0] * drawn.shape[1]
    assert history_gl[..., :3].min() > 0.0


def test_without_upsampling_every_pixel_is_the_march_sample(gl_context):
    """N = 1 (the default): the march's targets are the output's size and every output pixel
    is drawn every frame: after a reset the history holds the march's own sample, one each,
    at every pixel (an upsampling path left on at N = 1 would interpolate some of them)."""
    pipeline = Pipeline("temporal", {"BP_MOTION_BLUR": 0})
    assert pipeline.upsample == 1
    pipeline.render(STATE)
    history, march = pipeline.read("history:previous"), pipeline.read("frame")
    assert march.shape == history.shape == (13, 23, 4)
    np.testing.assert_array_equal(history[..., :3], march[..., :3])
    np.testing.assert_array_equal(history[..., 3], np.ones((13, 23)))
    pipeline.render(STATE)  # held: one more sample at every pixel
    assert np.abs(pipeline.read("history:previous")[..., 3] - 2.0).max() < 0.01


# --------------------------------------------------------------------------- the render scale


def test_a_render_scale_marches_its_share_and_resolves_at_the_output(gl_context):
    """scale=0.5 (the page's render scale): the march's targets are the output's over the
    march step 2, rounded up, and the history and the display the output's own; 0.34 (the
    page's floor) the same with a step between whole numbers."""
    for scale, march in ((0.5, (7, 12)), (0.34, (5, 8))):
        pipeline = Pipeline("temporal", scale=scale)
        image = pipeline.render(STATE)
        assert image.shape == (13, 23, 3)
        assert pipeline.read("frame").shape == (*march, 4)
        assert pipeline.read("history").shape == (13, 23, 4)
    with pytest.raises(ValueError, match=r"scale must be in 0\.34\.\.1, got 0\.2"):
        Pipeline("temporal", scale=0.2)


def test_held_at_a_scale_between_whole_steps_every_pixel_is_drawn(gl_context):
    """At 0.34 a march pixel spans 2.94 output pixels: each frame's sample takes its Halton
    point over the march pixel and lands in one texel of it, so a held camera fills every
    texel in time (none left at the interpolation alone) and each texel's count grows only
    where a sample fell."""
    pipeline = Pipeline("temporal", scale=0.34)
    drawn = np.zeros((13, 23), bool)
    for _ in range(32):
        pipeline.render(STATE)
        counts = pipeline.read("history:previous")[..., 3]
        drawn |= counts > 0.5
    assert drawn.all(), f"{(~drawn).sum()} texels never drawn"
    # 32 samples of each 3x3-ish march pixel over about 8.6 texels: 2 to 6 each
    assert 1.5 < counts.mean() < 6.0, counts.mean()


def test_a_render_scale_change_keeps_the_history(gl_context):
    """The page's adaptive scale moves in 0.01 steps: a change reallocates the march's
    targets but keeps the history, so the frame after it is the accumulated picture (its
    count carries on), not a fresh start. (The previous motion target, drawn at the old
    march size, is read at its own size.)"""
    pipeline = Pipeline("temporal", scale=0.5)
    for _ in range(4):
        pipeline.render(replace(STATE, time=0.0))
    before = pipeline.read("history:previous")[..., 3].mean()
    pipeline.set_scale(0.67)
    pipeline.render(replace(STATE, time=0.0))
    assert pipeline.read("frame").shape == (9, 16, 4)  # ceil(13 x 0.67), ceil(23 x 0.67)
    after = pipeline.read("history:previous")[..., 3].mean()
    assert after >= before, (before, after)
    fresh = Pipeline("temporal", scale=0.67)
    fresh.render(STATE)
    assert fresh.read("history:previous")[..., 3].mean() < after


# The gain this test computes, measured +3.68 / +4.15 dB (z 6, scale 0.5 / 0.34) and +4.15 /
# +4.58 dB (z 31) at 96x54, 8 frames after 16, films of 4 instants x 2x2; the bound 0.68 dB
# under the least. A render scale that only scaled a smaller frame up would gain 0 dB. The
# 320x180 protocol's figures: docs/motion.md.
SCALE_GAIN_DB = 3.0


@pytest.mark.slow  # about 17 s: two films and four flights at 96x54
@pytest.mark.parametrize("view", [(6.0, 1, 0.0), (31.0, 4, 2.5)], ids=["z6", "z31"])
def test_a_render_scale_is_nearer_the_film_than_scaling_a_smaller_frame_up(gl_context, view):
    """At 50% and 34% the temporal pipeline's own render scale (the march's share of the
    pixels, resolved at the output's size) against what the page did before: the same
    pipeline drawn at the smaller size and scaled up, marching about as many pixels."""
    from bloom_passage import sequence
    from bloom_passage.diagnostics import temporal
    from bloom_passage.diagnostics.metrics import luminance_psnr
    from bloom_passage.pipeline import scaled_size, scaled_up
    from bloom_passage.query import SCALE_RANGE
    from bloom_passage.state import DEFAULT_SPEED

    z, seed, time = view
    state = FrameState(width=96, height=54, z=z, seed=seed, time=time, speed=DEFAULT_SPEED)
    film = temporal.film_stack(state, 8, 60.0, instants=4, supersample=2, cache=False)

    def psnr(frames):
        return np.mean([luminance_psnr(frame, reference) for frame, reference in zip(frames, film)])

    for scale in (0.5, SCALE_RANGE[0]):  # 50% and the page's lowest scale, 34%
        ours = sequence.render_flight(state, 8, 60.0, pipeline="temporal", warmup=16, scale=scale)
        width, height = scaled_size(96, 54, scale)
        smaller = sequence.render_flight(
            replace(state, width=width, height=height), 8, 60.0, pipeline="temporal", warmup=16
        )
        gain = psnr(ours) - psnr(scaled_up(frame, 96, 54) for frame in smaller)
        assert gain >= SCALE_GAIN_DB, f"scale {scale}: {gain:+.2f} dB against the scale-up"
