"""SPEC §10 march budget from the debug target, thresholds from measurement (llvmpipe, seed 1)."""

import pytest

from bloom_passage.diagnostics import budget
from bloom_passage.renderer import FrameState


@pytest.mark.parametrize("z", [6.0, 20.0])
def test_no_ray_is_exhausted_at_defaults(gl_context, z):
    # bloom-passage budget --width 160 --height 90 --z 6   (and --z 20)
    # measured exhausted 0.00% at z 0, 6, 12, 20, 30 (article 0.00% after the fix)
    r, _, exhausted, _ = budget.measure(FrameState(width=160, height=90, z=z))
    assert r["exhausted_pct"] == 0.0
    assert not exhausted.any()
    assert r["mean_iterations"] < 64              # measured 35-38 of the 128 allowed


@pytest.mark.slow
def test_no_ray_is_exhausted_at_320x180(gl_context):
    # bloom-passage budget --width 320 --height 180 --z 6 --map docs/diagnostics/budget-320x180.png
    # measured 0.00% (0.37% before march.glsl widened the cone with the fog; 640x360: 0.04%)
    r, _, _, _ = budget.measure(FrameState(width=320, height=180, z=6.0))
    assert r["exhausted_pct"] == 0.0


def test_a_small_cap_is_detected(gl_context):
    # bloom-passage budget --width 160 --height 90 --define BP_MAX_STEPS=24
    # measured exhausted 53.6% (step cap reached 95.9%): rays still in the empty passage
    r, _, _, _ = budget.measure(FrameState(width=160, height=90, z=6.0), {"BP_MAX_STEPS": 24})
    assert r["exhausted_pct"] > 25.0
    assert r["max_iterations"] == 24


def test_dark_and_bright_pixels(gl_context):
    # bloom-passage budget --width 160 --height 90 --z 6: dark quarter T 0.010, bright 0.010;
    # material samples 13.2 vs 12.1 (article, during its shredding bug: T 0.010 vs 0.011,
    # 26.2 vs 24.5). Bright pixels are opaque white petals: their rays end at the T cut-off.
    r, _, _, _ = budget.measure(FrameState(width=160, height=90, z=6.0))
    dark, bright = r["dark_bright"]["dark"], r["dark_bright"]["bright"]
    assert dark["luminance"] < bright["luminance"]
    assert bright["transmittance"] < 0.03
    assert bright["material_samples"] > 3
    assert abs(sum(r["end_pct"].values()) - 100.0) < 1e-6
    assert r["mean_evaluations"] == pytest.approx(r["mean_iterations"] + r["mean_material_samples"], rel=1e-6)
