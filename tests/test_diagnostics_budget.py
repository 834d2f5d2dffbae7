"""SPEC §10 march budget from the debug target, thresholds from measurement (llvmpipe, seed 1)."""

import pytest

from bloom_passage.diagnostics import budget
from bloom_passage.state import FrameState


@pytest.mark.parametrize("z", [6.0, 20.0])
def test_no_ray_is_exhausted_at_defaults(gl_context, z):
    # bloom-passage budget --width 160 --height 90 --z 0 6 12 20 30
    # measured 0 of 72000 pixels exhausted (0 of 14400 at each z; article 0.00% after the fix)
    # (shaders at e40b31a)
    frame = budget.measure(FrameState(width=160, height=90, z=z))
    assert frame.figures.exhausted_pixels == 0
    assert not frame.exhausted.any()
    assert frame.figures.mean_iterations < 64              # measured 36.9-39.9 of the 128 allowed


@pytest.mark.slow
def test_exhausted_is_000_pct_at_320x180(gl_context):
    # bloom-passage budget --width 320 --height 180 --z 0 6 15 31 52 77
    # measured 0 pixels of 345600 above T 0.5 at e40b31a; 1 (0.0003%; at z 15, T 0.565) with
    # the bud shapes of 866c04f; none above 0.9 at either. "0.00%" in the article's two
    # decimals is what this asserts (0.37% before march.glsl widened the cone with the fog;
    # 640x360 at z 6: 103 of 230400, 0.0447%, a sliver of rays grazing a stem).
    r = budget.measure_views(FrameState(width=320, height=180), (0, 6, 15, 31, 52, 77))
    assert r.pixels == 6 * 320 * 180
    assert f"{r.exhausted_pct:.2f}" == "0.00"          # below 0.005%: 17 pixels of 345600
    assert r.exhausted_t09_pixels == 0                  # no ray capped while nearly transparent
    assert r.exhausted_pixels == sum(v.exhausted_pixels for v in r.views)


def test_a_small_cap_is_detected(gl_context):
    # bloom-passage budget --width 160 --height 90 --z 6 --define BP_MAX_STEPS=24
    # measured exhausted 40.68% (5858 of 14400; step cap reached 96.1%): rays still in the
    # empty passage
    r = budget.measure(FrameState(width=160, height=90, z=6.0), {"BP_MAX_STEPS": 24}).figures
    assert r.exhausted_pct > 25.0
    assert r.max_iterations == 24


def test_dark_and_bright_pixels(gl_context):
    # bloom-passage budget --width 160 --height 90 --z 6: dark quarter T 0.033, bright 0.010;
    # material samples 12.9 vs 14.1 (article, during its shredding bug: T 0.010 vs 0.011,
    # 26.2 vs 24.5; ours with BP_CONE_THIN_GUARD=0: 0.010 vs 0.010, 13.2 vs 12.1). Bright
    # pixels are opaque white petals: their rays end at the T cut-off.
    r = budget.measure(FrameState(width=160, height=90, z=6.0)).figures
    dark, bright = r.dark_bright["dark"], r.dark_bright["bright"]
    assert dark["luminance"] < bright["luminance"]
    assert bright["transmittance"] < 0.03
    assert bright["material_samples"] > 3
    assert abs(sum(r.end_pct.values()) - 100.0) < 1e-6
    assert r.mean_evaluations == pytest.approx(r.mean_iterations + r.mean_material_samples, rel=1e-6)
