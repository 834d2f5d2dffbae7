"""SPEC §10 march budget from the debug target, thresholds from measurement (llvmpipe, seed 1)."""

import pytest

from bloom_passage import settings
from bloom_passage.diagnostics import budget
from bloom_passage.state import FrameState


@pytest.mark.parametrize("z", [6.0, 20.0])
def test_no_ray_is_exhausted_at_defaults(gl_context, z):
    # bloom-passage budget --width 160 --height 90 --z 6 20
    # measured 2026-12-18 (main 7608744, BP_COARSE_INTERIOR's rays ending at T < 0.05): 0 of
    # 14400 pixels exhausted at each z (article 0.00% after the fix); mean iterations 29.1
    # (z 6) and 29.7 (z 20) of the 128 allowed (37.9 and 38.9 at 3453e62, before the coarse
    # interior; 37.9 at z 6 with --define BP_COARSE_INTERIOR=0). Rule: no exhausted pixel at
    # all; the mean below 48, 1.6x the larger measure (it was 64, 1.6x 38.9 and half the cap),
    # so a march that creeps toward the cap fails while the scene's own drift (36.9-39.9,
    # 8%, over five shader revisions) passes.
    frame = budget.measure(FrameState(width=160, height=90, z=z))
    assert frame.figures.exhausted_pixels == 0
    assert not frame.exhausted.any()
    assert frame.figures.mean_iterations < 48


@pytest.mark.slow
def test_exhausted_is_000_pct_at_320x180(gl_context):
    # bloom-passage budget --width 320 --height 180 --z 0 6 15 31 52 77
    # measured 2026-12-17 (main 3453e62): 0 pixels of 345600 exhausted above T 0.5, none above
    # 0.9 (earlier shaders: 0 to 1 pixel, 0.0003%). Rule: the article's own figure, "0.00%" in
    # its two decimals (below 0.005%, 17 pixels), and no ray capped while nearly transparent;
    # it failed at 0.37% before march.glsl widened the cone with the fog.
    r = budget.measure_views(FrameState(width=320, height=180), (0, 6, 15, 31, 52, 77))
    assert r.pixels == 6 * 320 * 180
    assert f"{r.exhausted_pct:.2f}" == "0.00"
    assert r.exhausted_t09_pixels == 0  # no ray capped while nearly transparent
    assert r.exhausted_pixels == sum(v.exhausted_pixels for v in r.views)


def test_a_small_cap_is_detected(gl_context):
    # bloom-passage budget --width 160 --height 90 --z 6 --define BP_MAX_STEPS=24
    # measured exhausted 30.53% (4397 of 14400, 4010 with T > 0.9; step cap reached 59.75%;
    # main 7608744; 40.68%, 5858, before the coarse interior): rays still in the empty passage
    r = budget.measure(FrameState(width=160, height=90, z=6.0), {"BP_MAX_STEPS": 24}).figures
    assert r.exhausted_pct > 25.0
    assert r.max_iterations == 24


def test_dark_and_bright_pixels(gl_context):
    # bloom-passage budget --width 160 --height 90 --z 6: dark quarter T 0.065, bright 0.033;
    # material samples 3.3 vs 8.2 (main 7608744, BP_COARSE_INTERIOR's end at T < 0.05; with
    # --define BP_COARSE_INTERIOR=0, the article's end at 0.012: T 0.032 vs 0.010, 12.9 vs
    # 14.0; with BP_CONE_THIN_GUARD=0: 0.051 vs 0.038, 3.4 vs 4.2; the article,
    # during its shredding bug: T 0.010 vs 0.011, 26.2 vs 24.5). Bright pixels are opaque
    # white petals: every one of their rays ends at the T cut-off, so their mean lies below it.
    r = budget.measure(FrameState(width=160, height=90, z=6.0)).figures
    dark, bright = r.dark_bright.dark, r.dark_bright.bright
    cutoff = settings.value("BP_INTERIOR_T_MIN" if settings.value("BP_COARSE_INTERIOR") else "BP_T_MIN")
    assert dark.luminance < bright.luminance
    assert bright.transmittance < cutoff
    assert bright.material_samples > 3
    assert abs(sum(r.end_pct.values()) - 100.0) < 1e-6
    assert r.mean_evaluations == pytest.approx(r.mean_iterations + r.mean_material_samples, rel=1e-6)


def test_dark_bright_is_typed_and_written_as_before(gl_context, tmp_path):
    """BudgetFigures.dark_bright is a DarkBright of two QuarterFigures (it was a dict), written
    to JSON as the dict was: {"dark": {...}, "bright": {...}} with the same keys in the same
    order; several views counted together have none, written {} as before."""
    import json

    from bloom_passage.diagnostics.common import write_json

    r = budget.measure(FrameState(width=32, height=18, z=6.0)).figures
    assert isinstance(r.dark_bright, budget.DarkBright) and isinstance(r.dark_bright.dark, budget.QuarterFigures)
    data = json.loads(write_json(tmp_path / "b.json", r).read_text())["dark_bright"]
    assert list(data) == ["dark", "bright"]
    for name, quarter in (("dark", r.dark_bright.dark), ("bright", r.dark_bright.bright)):
        assert list(data[name]) == ["pixels", "luminance", "transmittance", "material_samples", "iterations"]
        assert data[name]["pixels"] == quarter.pixels == 32 * 18 // 4
        assert data[name]["transmittance"] == quarter.transmittance
    views = budget.measure_views(FrameState(width=32, height=18), (0.0, 6.0))
    assert views.dark_bright is None
    assert json.loads(write_json(tmp_path / "v.json", views).read_text())["dark_bright"] == {}
