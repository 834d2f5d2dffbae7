"""SPEC §8/§10 step violations through the probe, thresholds from measurement.

violation_pct is the article's test: the claimed distance, factor * d_macro, split into 64
sub-steps along a random direction, holds material. min_step_pct is reported apart: the
7 mm minimum step, longer than a smaller claim, landing in material (how the march enters
material, by design). Measured with 20000 stratified samples, seed 1, z 6 (Mesa llvmpipe,
shaders at e40b31a):
    bloom-passage steps --sweep 0.45 0.6 0.75 0.85 1.0 1.2 1.5
    bloom-passage steps --sweep 0.45 0.6 0.75 0.85 1.0 1.2 1.5 --define BP_EXACT_BOUNDS=0 \\
        --define BP_FOG_CONE=0 --define BP_FIXED_HEAD_BOUND=1 --define BP_CONE_THIN_GUARD=0
Our march steps the exact bounds (head sphere, stem capsule, cell planes, Lipschitz-scaled
wall gap) in full whatever the factor, so the factor only scales the estimates (petal sheet,
core and calyx ellipsoids). The article's march scales everything, the wall gap included.
"""

import pytest

from bloom_passage import settings
from bloom_passage.diagnostics import steps

SAMPLES = 20000
# The article's march; of its four additions off only the exact bounds and the head bound
# change the probe (the fog cone and the thin-sheet guard act on the pixel cone, which the
# step test leaves out).
ARTICLE_MARCH = settings.article_march()
ARTICLE_AFTER_FIX_PCT = 0.29


@pytest.fixture(scope="module")
def factor_rows(gl_context):
    rows, points = {}, None
    for factor in (0.60, 0.85, 1.2, 1.5):
        rows[factor], points = steps.run_factor(factor, SAMPLES, 1, 6.0, 0.0, {}, points)
    return rows, points


@pytest.fixture(scope="module")
def article_rows(factor_rows):
    _, points = factor_rows
    return {factor: steps.run_factor(factor, SAMPLES, 1, 6.0, 0.0, ARTICLE_MARCH, points)[0]
            for factor in (0.60, 0.85, 1.2)}


def test_distance_claim_holds_at_the_default_factor(factor_rows):
    rows, _ = factor_rows
    r = rows[0.60]
    # The article's figure after its wall fix is 0.29%; ours is measured 0.00% (0 of 20000).
    assert r.violation_pct <= ARTICLE_AFTER_FIX_PCT
    assert r.violation_pct <= 0.05
    assert r.tunnel_pct <= 0.05            # measured 0.00%: no claim crossed material
    assert sum(r.by_material.values()) == r.violations
    assert sum(s["samples"] for s in r.by_stratum.values()) == SAMPLES


def test_minimum_step_landing_in_material_is_reported_apart(factor_rows):
    rows, _ = factor_rows
    r = rows[0.60]
    # Where 0.60 * d_macro is below 7 mm the march steps 7 mm, below the 9.9 mm sheet, and
    # lands in material: measured 0.89% (178 of 20000: stem 97, calyx 34, wall 28), 3.00% in
    # the stem stratum, 0.12% in the air stratum. None of it counts in violation_pct.
    assert 0.3 <= r.min_step_pct <= 1.3
    assert r.by_stratum["stem"]["min_step_pct"] > r.by_stratum["air"]["min_step_pct"]
    assert sum(r.min_step_by_material.values()) == r.min_step_violations
    assert r.min_step_violations + r.violations <= SAMPLES


def test_larger_factors_are_detected_on_our_march(factor_rows):
    rows, _ = factor_rows
    # Same points and directions, longer claims: measured 0.00% at 0.60 and 0.85 (the exact
    # bounds make 0.85 as clean as 0.60), 0.01% at 1.0, 0.66% at 1.2 (petal 70, calyx 52,
    # core 10), 1.44% at 1.5 (petal 155, calyx 109, core 23; worst ratio 0.656).
    assert rows[0.85].violation_pct <= 0.05
    assert rows[1.2].violation_pct >= 0.25
    assert rows[1.5].violation_pct > rows[1.2].violation_pct >= rows[0.85].violation_pct
    hit = rows[1.5].by_material
    assert hit["petal"] >= 30 and hit["calyx"] >= 30
    # No wall violations at any factor: the wall gap is stepped as gap / L, not scaled.
    assert rows[1.2].by_material["wall"] == 0 and hit["wall"] <= 5
    # A true distance bound would put the worst ratio at 1/1.5 = 0.67; measured 0.656 (0.812
    # at 1.2, 0.984 at 1.0), so the petal and ellipsoid estimates over-claim by up to ~3%
    # (hence the 2 violations at 1.0; ~12% with the bud shapes before e40b31a).
    assert rows[1.5].worst_ratio is not None and rows[1.5].worst_ratio <= 0.75


def test_article_march_breaks_at_the_wall_where_ours_does_not(factor_rows, article_rows):
    rows, _ = factor_rows
    # Article's march, same points: measured 0.00% at 0.60 and at 0.85, 0.04% at 1.0 (wall 6),
    # 2.54% at 1.2 (stem 192, wall 136, petal 103), 6.41% at 1.5 (wall 503). Ours at 1.2:
    # 0.66%, wall 0. Its wall step is the raw gap, whose Lipschitz constant reaches ~1.45.
    art = article_rows
    assert art[0.60].violation_pct <= ARTICLE_AFTER_FIX_PCT
    assert art[1.2].by_material["wall"] >= 40
    assert art[1.2].by_material["stem"] >= 40
    assert art[1.2].violation_pct > 2 * rows[1.2].violation_pct


@pytest.mark.xfail(strict=True, reason="the article's '0.85 breaks' does not reproduce in this scene: "
                                       "0 of 20000 at both 0.60 and 0.85 on the article's march")
def test_article_march_breaks_at_085(article_rows):
    # The article: 0.85 breaks, 0.60 is clean. On its march here (BP_EXACT_BOUNDS=0 etc.)
    # measured 0 violations of 20000 at 0.60 and 0 at 0.85 (seed 1, z 6); with 80000
    # samples at z 6, 20, 40: 0 / 0 / 0 at 0.60, 0 / 1 / 0 at 0.70 and at 0.85 (one petal),
    # against 37 / 38 / 39 at 1.0 (wall 23 / 28 / 24):
    #   bloom-passage steps --samples 80000 --z 20 --sweep 0.6 0.7 0.85 1.0 $ARTICLE
    # ($ARTICLE: the four defines of ARTICLE_MARCH). The wall gap's Lipschitz constant
    # reaches ~1.45 only where the rock protrusions are steepest, and one random direction rarely follows it far
    # enough; the step also subtracts the largest fineRock edge. Strict: it flags the day
    # 0.85 does break here.
    assert article_rows[0.85].violations > article_rows[0.60].violations


def test_wall_step_must_subtract_the_largest_edge(factor_rows):
    # The article's pre-fix variant (wall step from the local wallEdge, not the max fineRock
    # can make) against ours, at factor 1.0 on the same points:
    #   bloom-passage steps --factor 1.0 [--define BP_WALL_STEP_LOCAL_EDGE]
    # measured wall violations: 112 with the local edge, 0 with the fix (at 0.85: 6 against 0).
    _, points = factor_rows
    fixed, _ = steps.run_factor(1.0, SAMPLES, 1, 6.0, 0.0, {}, points)
    local, _ = steps.run_factor(1.0, SAMPLES, 1, 6.0, 0.0, {"BP_WALL_STEP_LOCAL_EDGE": 1}, points)
    assert local.by_material["wall"] >= 40
    assert fixed.by_material["wall"] <= 20
    assert local.by_material["wall"] > 4 * max(fixed.by_material["wall"], 1)


def test_samples_are_empty_and_cover_every_stratum(factor_rows, gl_context):
    from bloom_passage.probe import Probe

    _, points = factor_rows
    sigma = Probe(seed=1, cam_z=6.0).scene(points.points)["sigma"]
    assert (sigma <= settings.value("BP_SIGMA_MATERIAL")).all()
    counts = [int((points.stratum == i).sum()) for i in range(len(steps.STRATA))]
    assert counts == [SAMPLES // 4] * 4


def test_head_stratum_fills_the_bound_the_probe_reports(factor_rows, gl_context):
    """Head points are drawn inside each head's bound as the march uses it (the probe's
    extent), not inside a copied radius (it was 0.58 m while the shader said 0.60)."""
    import numpy as np

    from bloom_passage.probe import Probe

    _, points = factor_rows
    probe = Probe(seed=1, cam_z=6.0)
    rings = np.repeat(np.arange(-1, 8), 6)
    cells = probe.cells(rings, np.tile(np.arange(6), 9))
    head = points.points[points.stratum == steps.STRATA.index("head")]
    apart = np.linalg.norm(head[:, None, :] - cells["center"][None], axis=-1) / cells["extent"][None]
    nearest = apart.min(axis=1)
    assert np.all(nearest <= 1.0 + 1e-6)          # inside some head's bound
    assert nearest.max() > 0.99                    # and reaching its surface (measured 0.9999)
