"""Temporal upsampling (BP_TAA_UPSAMPLE, docs/motion.md): the march draws one pixel of each
N x N block per frame, in turn, into targets of the march's size, and the resolve fills the
rest from the history. Checked: the targets' sizes, that every output pixel is drawn exactly
once per cycle of N^2 frames (the march's and the resolve's phases agree), that a drawn
pixel takes the march's own sample, and that at N = 1 every pixel is the march's."""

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
