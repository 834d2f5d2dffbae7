"""SPEC §8/§10 step violations through the probe, thresholds from measurement.

Measured with 20000 stratified samples, seed 1, z 6 (Mesa llvmpipe):
    bloom-passage steps --sweep 0.45 0.6 0.75 0.85 1.0 1.2 1.5
Since march.glsl steps the exact bounds (head sphere, stem capsule, cell planes, wall gap)
in full whatever the factor, the factor only scales the estimates (petal sheet, core and
calyx ellipsoids): those are what break when it grows.
"""

import pytest

from bloom_passage.diagnostics import steps

SAMPLES = 20000


@pytest.fixture(scope="module")
def factor_rows(gl_context):
    rows, points = {}, None
    for factor in (0.60, 0.85, 1.5):
        rows[factor], points = steps.run_factor(factor, SAMPLES, 1, 6.0, 0.0, {}, points)
    return rows, points


def test_distance_claim_holds_at_the_default_factor(factor_rows):
    rows, _ = factor_rows
    r = rows[0.60]
    # Violations where the step was 0.60 * d_macro (above the 7 mm floor): measured 0.00%
    # (0 of 20000); the article's figure for the whole test is 0.29%.
    assert r["claim_violation_pct"] <= 0.05
    assert r["tunnel_pct"] <= 0.05            # measured 0.00%: no step crossed material
    # All violations, the 7 mm floor included (the march lands in the material it samples;
    # the floor is below the sheet's thickness): measured 0.95% (0.85% at seed 2, z 15), half
    # of it next to stems (stem stratum 2.98%, air 0.24%).
    assert r["violation_pct"] <= 1.3
    assert sum(r["by_material"].values()) == r["violations"]
    assert sum(s["samples"] for s in r["by_stratum"].values()) == SAMPLES


def test_larger_factors_are_detected(factor_rows):
    rows, _ = factor_rows
    # Same points and directions, longer steps: never fewer violations.
    assert rows[0.85]["violations"] >= rows[0.60]["violations"]
    assert rows[1.5]["violations"] > rows[0.85]["violations"]
    # Our d_macro holds up to about factor 1.0 (measured claim violations 0.00% at 0.85, 0.01%
    # at 1.0, 0.56% at 1.2), so 0.85 does not break here as it did in the article; the
    # diagnostic finds the break where it is: measured 1.32% at 1.5 (petal 122, calyx 111,
    # core 32 of 20000). Its worst ratio, 0.59, is below 1/1.5 = 0.67, where a true distance
    # bound would put it: d_macro over-claims by up to ~12% somewhere (hence 0.01% at 1.0).
    assert rows[0.85]["claim_violation_pct"] <= 0.05
    broken = rows[1.5]
    assert broken["claim_violation_pct"] >= 0.6
    hit = broken["claim_by_material"]
    assert hit["petal"] >= 30 and hit["calyx"] >= 30
    assert broken["claim_worst_ratio"] is not None and broken["claim_worst_ratio"] <= 0.75


def test_wall_step_must_subtract_the_largest_edge(factor_rows):
    # The article's pre-fix variant (wall step from the local wallEdge, not the max fineRock
    # can make) against ours, at factor 1.0 on the same points:
    #   bloom-passage steps --factor 1.0 [--define BP_WALL_STEP_LOCAL_EDGE]
    # measured wall claim violations: 116 with the local edge, 0 with the fix (6 before the
    # wall gap was Lipschitz-scaled); at factor 0.85: 10 against 0.
    _, points = factor_rows
    fixed, _ = steps.run_factor(1.0, SAMPLES, 1, 6.0, 0.0, {}, points)
    local, _ = steps.run_factor(1.0, SAMPLES, 1, 6.0, 0.0, {"BP_WALL_STEP_LOCAL_EDGE": 1}, points)
    assert local["claim_by_material"]["wall"] >= 40
    assert fixed["claim_by_material"]["wall"] <= 20
    assert local["claim_by_material"]["wall"] > 4 * max(fixed["claim_by_material"]["wall"], 1)


def test_samples_are_empty_and_cover_every_stratum(factor_rows, gl_context):
    from bloom_passage.probe import Probe

    _, points = factor_rows
    sigma = Probe(seed=1, cam_z=6.0).scene(points.points)["sigma"]
    assert (sigma <= steps.SIGMA_MATERIAL).all()
    counts = [int((points.stratum == i).sum()) for i in range(len(steps.STRATA))]
    assert counts == [SAMPLES // 4] * 4
