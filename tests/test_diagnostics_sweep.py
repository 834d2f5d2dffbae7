"""The speed/accuracy sweep: reference, error, cost and its outputs (llvmpipe, seed 1).

bloom-passage sweep --out-dir OUT --quick --width 96 --height 54 --z 6 --repeats 1
"""

import csv
import json

import pytest

from bloom_passage.cli import main

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def quick_sweep(tmp_path_factory, gl_context):
    out = tmp_path_factory.mktemp("sweep")
    code = main(
        ["sweep", "--out-dir", str(out), "--quick", "--width", "96", "--height", "54", "--z", "6", "--repeats", "1"]
    )
    assert code == 0
    return out


def test_outputs_are_written(quick_sweep):
    with open(quick_sweep / "sweep.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["label"] for r in rows] == ["default", "factor 0.85", "cap 48", "fixed 0.16 m"]
    assert {"evaluations", "ms", "psnr", "ssim", "on_front"} <= set(rows[0])
    assert (quick_sweep / "sweep.png").stat().st_size > 10_000
    data = json.loads((quick_sweep / "sweep.json").read_text())
    assert data["command"] == "sweep" and data["inputs"]["z"] == [6.0] and data["inputs"]["width"] == 96
    assert any(r["on_front"] for r in data["results"]["rows"])


def test_adaptive_default_beats_a_uniform_march_of_similar_cost(quick_sweep):
    rows = {r["label"]: r for r in json.loads((quick_sweep / "sweep.json").read_text())["results"]["rows"]}
    default, fixed = rows["default"], rows["fixed 0.16 m"]
    # measured 2026-12-17 (main 3453e62, the command in this module's header): default 48.4
    # evaluations/pixel, 25.92 dB, SSIM 0.878 (15.96 dB, 0.63 before the thin-sheet guard);
    # fixed 0.16 m: 35.1 evaluations, 12.75 dB, SSIM 0.520. Rule: the default must win by a
    # margin (1 dB, 0.05 SSIM) an order of magnitude under the measured gap (13.2 dB, 0.36).
    assert default["psnr"] > fixed["psnr"] + 1.0
    assert default["ssim"] > fixed["ssim"] + 0.05
    assert 0.0 < default["ssim"] < 1.0
    # A lower cap never costs more; measured exhausted 0.81% at cap 48 (47.6 evaluations),
    # 0% at the default (same command).
    assert rows["cap 48"]["evaluations"] <= default["evaluations"]
    assert rows["cap 48"]["exhausted_pct"] >= default["exhausted_pct"]


def test_reference_has_converged(gl_context):
    # Halving the reference's 5 mm step changes it by little: measured 2026-12-17 (main
    # 3453e62) 57.49 dB, SSIM 0.9999 for this view (this test's own renders; the sweep's
    # --check-reference gives the same figure over its views), against 12-36 dB for every
    # setting in the sweep. Rule: 45 dB, 12 dB under the measure and 9 dB over the best
    # setting, so the reference stays nearer its refinement than any setting is to it.
    from bloom_passage.diagnostics import sweep
    from bloom_passage.state import FrameState

    states = [FrameState(width=64, height=36, z=14.0)]
    ref = sweep.render_views(sweep.fixed_march(sweep.REFERENCE_STEP), states)
    finer = sweep.render_views(sweep.fixed_march(sweep.REFERENCE_CHECK_STEP), states)
    psnr, ssim = sweep.image_error(ref.images, finer.images)
    assert psnr > 45.0
    assert ssim > 0.99


@pytest.fixture(scope="module")
def default_against_reference(gl_context):
    from bloom_passage.diagnostics import sweep
    from bloom_passage.state import FrameState

    states = [FrameState(width=192, height=108, z=6.0)]
    ref = sweep.render_views(sweep.fixed_march(sweep.REFERENCE_STEP), states)
    default = sweep.render_views({}, states)
    return sweep.image_error(default.images, ref.images)


def test_default_march_accuracy_does_not_regress(default_against_reference):
    # Measured 2026-12-17 (main 3453e62) with this module's own renders (the fixture above;
    # bloom-passage sweep --width 192 --height 108, default row, gives it over its views):
    # 33.27 dB, SSIM 0.955 for this view; 21.50 dB, SSIM 0.841 with BP_CONE_THIN_GUARD=0, the
    # pixel-cone floor stepping past petal sheets. Rule: about 3 dB and 0.035 SSIM under the
    # measure, and far above the guard-off figure, so only a real loss of accuracy fails.
    psnr, ssim = default_against_reference
    assert psnr > 30.0
    assert ssim > 0.92


def test_cone_floor_without_thin_guard_shreds_petals(gl_context, default_against_reference):
    """The failure the sweep found: at 192x108 the cone floor (2 cm at 2 m) jumps 1 cm
    sheets. Measured 21.50 dB, SSIM 0.841 with BP_CONE_THIN_GUARD=0 on this view, against
    33.27 dB guarded (2026-12-17, main 3453e62; re-measure with the fixture's renders). Rule:
    under 25 dB (3.5 dB over the measure) and at least 5 dB under the guarded march."""
    from bloom_passage.diagnostics import sweep
    from bloom_passage.state import FrameState

    states = [FrameState(width=192, height=108, z=6.0)]
    ref = sweep.render_views(sweep.fixed_march(sweep.REFERENCE_STEP), states)
    unguarded = sweep.render_views({"BP_CONE_THIN_GUARD": 0}, states)
    psnr, _ = sweep.image_error(unguarded.images, ref.images)
    assert psnr < 25.0
    assert psnr < default_against_reference[0] - 5.0


def test_the_chart_draws_every_family(tmp_path):
    """The full sweep once crashed in plot() after minutes of rendering (a variant row was read
    as a dict); --quick has no variants, so draw one row of each family here, without GL."""
    from bloom_passage.diagnostics.sweep import SweepResult, SweepRow
    from bloom_passage.diagnostics.sweep_chart import FAMILY_STYLE, plot

    rows = [
        SweepRow(
            label=f"{family} row",
            family=family,
            step_factor=0.6,
            max_steps=128,
            min_step=0.007,
            fixed_step=0.0,
            evaluations=40.0 + 7 * i,
            iterations=30.0 + 5 * i,
            psnr=20.0 + i,
            ssim=0.8 + 0.01 * i,
            exhausted_pct=0.0,
            defines={"BP_FOG_CONE": 0} if family == "variant" else {},
            ms=100.0 + i,
            on_front=i % 2 == 0,
        )
        for i, family in enumerate(["default", *FAMILY_STYLE])
    ]
    path = plot(tmp_path / "sweep.png", SweepResult(reference={}, rows=rows, images={}), "every family")
    assert path.stat().st_size > 10_000
