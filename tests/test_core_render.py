"""Rendered frames: content, the march's budget, and golden references with an SSIM rule."""

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from skimage.metrics import structural_similarity

from bloom_passage.contract import END
from bloom_passage.diagnostics.metrics import luminance
from bloom_passage.renderer import Renderer
from bloom_passage.state import FrameState

GOLDEN = Path(__file__).resolve().parent / "golden"
GOLDEN_STATES = {
    name: FrameState.from_mapping(fields)
    for name, fields in json.loads((GOLDEN / "states.json").read_text()).items()
    if name != "comment"
}
# Same machine and driver: SSIM 1.0 exactly (renders are deterministic). Moving the camera
# by 2 cm gives 0.852 and a wind clock 1 s later 0.829 (128x72, z=6; main 7608744, 0.835 and
# 0.816 before the coarse interior), so 0.95 passes driver rounding differences and
# fails any change of the scene. A change of the march alone can pass it: the coarse
# interior (BP_COARSE_INTERIOR) scored 0.985-0.990 against the goldens before it (they were regenerated with it).
# Regenerate: tools/regen_golden.py
SSIM_RULE = 0.95


@pytest.fixture(scope="module")
def renderer(gl_context):
    return Renderer()


def _ssim(a, b):
    return structural_similarity(a, b, channel_axis=2, data_range=255)


def _white_petal_pixels(image):
    lo, hi = image.min(axis=2).astype(int), image.max(axis=2).astype(int)
    return (lo > 200) & (hi - lo < 40)


def test_frame_with_near_open_flower(renderer, artifact_dir):
    state = FrameState(width=192, height=108, z=6.0, seed=1)
    image, debug = renderer.render_debug(state)
    Image.fromarray(image).save(artifact_dir / "frame.png")
    assert image.shape == (108, 192, 3) and image.dtype == np.uint8
    assert np.all(np.isfinite(debug.transmittance)) and np.all(np.isfinite(debug.iterations))
    lum = luminance(image)
    assert lum.std() > 20, "blank or flat frame"  # measured 61.8 at this state (main 7608744)
    white = _white_petal_pixels(image).mean()
    assert white > 0.03, f"white petal pixels {white:.3%}"  # measured 18.3%
    r, g, b = (image[..., i].astype(int) for i in range(3))
    assert ((g > r + 15) & (g > b + 15)).mean() > 0.01  # stems, buds, moss: measured 5.2%
    assert (lum < 60).mean() > 0.03  # the dark passage ahead: 11.2%


def test_render_is_deterministic_and_time_moves_only_the_wind(renderer):
    state = FrameState(width=96, height=54, z=6.0)
    first, second = renderer.render(state), renderer.render(state)
    assert np.array_equal(first, second)
    later = renderer.render(FrameState(width=96, height=54, z=6.0, time=3.0))
    assert not np.array_equal(first, later)


@pytest.mark.parametrize("z", [15.0, 77.0])
@pytest.mark.slow  # 5.0 s for 2 cases (--durations, 2 cores, load 2-5; docs/testing.md)
def test_no_ray_dies_at_the_step_cap_with_light_left(renderer, artifact_dir, z):
    """SPEC §11 'rays dying after the budget': at defaults no ray ends by the cap with T
    near 1 (> 0.9: it would show the background). Measured at 320x180, seed 1, z = 0, 6,
    15, 31, 52, 77: none above 0.9; one of 345600 above 0.5 (T 0.565, at 19.3 of 20 m,
    after grazing a calyx). The article's march gives 0.595% above 0.5 on the same frames:
    tools/benchmark.py prints both."""
    _, debug = renderer.render_debug(FrameState(width=320, height=180, z=z, seed=1))
    dying = (debug.end_reason == END.STEP_CAP) & (debug.transmittance > 0.9)
    if dying.any():
        Image.fromarray((dying * 255).astype(np.uint8)).save(artifact_dir / "dying.png")
    assert int(dying.sum()) == 0


def test_budget_check_can_fail(gl_context):
    starved = Renderer(defines={"BP_MAX_STEPS": 16})
    _, debug = starved.render_debug(FrameState(width=96, height=54, z=15.0))
    assert ((debug.end_reason == END.STEP_CAP) & (debug.transmittance > 0.5)).mean() > 0.05


@pytest.mark.parametrize("name", sorted(GOLDEN_STATES))
def test_golden_reference(renderer, artifact_dir, name):
    state = GOLDEN_STATES[name]
    reference = np.array(Image.open(GOLDEN / f"{name}.png").convert("RGB"))
    image = renderer.render(state)
    score = _ssim(image, reference)
    if score < SSIM_RULE:
        Image.fromarray(image).save(artifact_dir / "rendered.png")
        Image.fromarray(reference).save(artifact_dir / "reference.png")
        diff = np.abs(image.astype(int) - reference.astype(int)).astype(np.uint8) * 4
        Image.fromarray(diff).save(artifact_dir / "difference.png")
    assert score >= SSIM_RULE, f"SSIM {score:.4f} < {SSIM_RULE}; images in {artifact_dir}"


def test_golden_rule_rejects_a_changed_scene(renderer):
    reference = np.array(Image.open(GOLDEN / "near-open-flower.png").convert("RGB"))
    moved = renderer.render(FrameState(width=128, height=72, z=6.02, seed=1))
    assert _ssim(moved, reference) < SSIM_RULE
