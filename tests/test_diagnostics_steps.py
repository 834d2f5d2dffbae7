"""SPEC §8/§10 step violations through the probe, thresholds from measurement.

violation_pct is the article's test: the claimed distance, factor * d_macro, split into 64
sub-steps along a random direction, holds material. min_step_pct is reported apart: the
7 mm minimum step, longer than a smaller claim, landing in material (how the march enters
material, by design). Every term of our d_macro is a true lower bound on the distance to
material (head sphere, stem capsule, cell planes, Lipschitz-scaled wall gap, and the
petals', core's and calyx's bounds), stepped in full whatever the factor; the failure
variant BP_ESTIMATED_HEAD_STEPS brings back the article's estimates for the last three,
which only the measured factor keeps short. Measured with 20000 stratified samples, seed 1,
z 6 (Mesa llvmpipe):
    bloom-passage steps --factors 0.6 1.0 1.2 1.5
    bloom-passage steps --factors 0.6 1.0 1.2 1.5 --define BP_ESTIMATED_HEAD_STEPS
    bloom-passage steps --factors 0.6 0.85 1.0 1.2 1.5 $ARTICLE
($ARTICLE: the defines of ARTICLE_MARCH, docs/diagnostics.md). The 3x10^6-sample run is
docs/march.md#a-provable-step-bound's.
"""

import numpy as np
import pytest

from bloom_passage import settings
from bloom_passage.diagnostics import steps

SAMPLES = 20000
# The article's march (every addition off, settings.article_march()); of the additions only
# the exact bounds and the head bound change the probe (the fog cone and the thin-sheet guard
# act on the pixel cone, which the step test leaves out; the coarse interior on steps inside
# material, where the test samples no point: it samples empty ones).
ARTICLE_MARCH = settings.article_march()
ESTIMATES = {"BP_ESTIMATED_HEAD_STEPS": 1}
ARTICLE_AFTER_FIX_PCT = 0.29


@pytest.fixture(scope="module")
def factor_rows(gl_context):
    rows, points = {}, None
    for factor in (0.60, 1.0, 1.5):
        rows[factor], points = steps.run_factor(factor, SAMPLES, 1, 6.0, 0.0, {}, points)
    return rows, points


@pytest.fixture(scope="module")
def estimate_rows(factor_rows):
    _, points = factor_rows
    return {
        factor: steps.run_factor(factor, SAMPLES, 1, 6.0, 0.0, ESTIMATES, points)[0] for factor in (0.60, 1.0, 1.2, 1.5)
    }


@pytest.fixture(scope="module")
def article_rows(factor_rows):
    _, points = factor_rows
    return {
        factor: steps.run_factor(factor, SAMPLES, 1, 6.0, 0.0, ARTICLE_MARCH, points)[0] for factor in (0.60, 0.85, 1.2)
    }


def test_distance_claim_holds_at_every_factor(factor_rows):
    rows, _ = factor_rows
    for factor, r in rows.items():
        # Measured: 0 of 20000 at 0.60, 1.0 and 1.5 (and 0.45, 0.85, 1.2; the article: 0.29%
        # at 0.60), no claim set by an estimate, and the same claims at every factor (bounds
        # are not scaled): 0.145 m on average, against 0.138 m for the estimates at 0.60.
        assert r.violations == 0, factor
        assert r.estimate_claims == 0, factor
        assert r.tunnel_pct == 0.0
        assert sum(r.by_material.values()) == r.violations
        assert sum(s["samples"] for s in r.by_stratum.values()) == SAMPLES
    assert rows[1.5].mean_claimed == pytest.approx(rows[0.60].mean_claimed, rel=1e-6)


@pytest.mark.slow  # 3.6 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_estimates_break_beyond_the_measured_factor(factor_rows, estimate_rows):
    """The same points with the article's petal, core and calyx estimates (the failure
    variant): measured 0 at 0.60 (6247 claims set by estimates), 8 at 1.0 (petal 7, calyx 1;
    worst ratio 0.938), 216 at 1.2, 450 at 1.5 (petal 260, calyx 159, core 31; worst ratio
    0.625, under the 1/1.5 a bound would give). Over 3x10^6 samples at 0.60
    (docs/march.md#a-provable-step-bound): 2."""
    est = estimate_rows
    assert est[0.60].violations <= 5
    assert est[0.60].estimate_claims > 1000  # estimates set the claims near heads
    assert est[1.0].violations >= 1
    assert est[1.5].violations > est[1.2].violations >= 50
    hit = est[1.5].by_material
    assert hit["petal"] >= 50 and hit["calyx"] >= 30 and hit["core"] >= 5
    assert est[1.5].worst_ratio is not None and est[1.5].worst_ratio < 1 / 1.5


def test_minimum_step_landing_in_material_is_reported_apart(factor_rows):
    rows, _ = factor_rows
    r = rows[0.60]
    # Where the claim is below 7 mm the march steps 7 mm, below the 9.9 mm sheet, and lands
    # in material: measured 0.87% (of 20000), mostly in the stem stratum; 0.1% in the air.
    # None of it counts in violation_pct.
    assert 0.3 <= r.min_step_pct <= 1.3
    assert r.by_stratum["stem"]["min_step_pct"] > r.by_stratum["air"]["min_step_pct"]
    assert sum(r.min_step_by_material.values()) == r.min_step_violations
    assert r.min_step_violations + r.violations <= SAMPLES


@pytest.mark.slow  # 3.9 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_article_march_breaks_at_the_wall_where_ours_does_not(factor_rows, article_rows):
    rows, _ = factor_rows
    # Article's march, same points: measured 0 at 0.60 and 0.85, 13 at 1.0 (wall 5), 555 at
    # 1.2 (stem 201, wall 123, petal 122, calyx 98), 1381 at 1.5. Ours at 1.5: 0. Its wall
    # step is the raw gap, whose Lipschitz constant reaches ~1.45, and its stem and head
    # terms are scaled like estimates.
    art = article_rows
    assert art[0.60].violation_pct <= ARTICLE_AFTER_FIX_PCT
    assert art[0.60].estimate_claims == SAMPLES
    assert art[1.2].by_material["wall"] >= 40
    assert art[1.2].by_material["stem"] >= 40
    assert rows[1.5].violations == 0


@pytest.mark.xfail(
    strict=True,
    reason="the article's '0.85 breaks' does not reproduce in this scene: "
    "0 of 20000 at both 0.60 and 0.85 on the article's march",
)
@pytest.mark.slow  # the `article_rows` march (docs/testing.md)
def test_article_march_breaks_at_085(article_rows):
    # The article: 0.85 breaks, 0.60 is clean. On its march here (BP_EXACT_BOUNDS=0 etc.)
    # measured 0 violations of 20000 at 0.60 and 0 at 0.85 (seed 1, z 6). The wall gap's
    # Lipschitz constant reaches ~1.45 only where the rock protrusions are steepest, and one
    # random direction rarely follows it far enough; the step also subtracts the largest
    # fineRock edge. Strict: it flags the day 0.85 does break here.
    assert article_rows[0.85].violations > article_rows[0.60].violations


def test_wall_step_must_subtract_the_largest_edge(factor_rows):
    # The article's pre-fix variant (wall step from the local wallEdge, not the max fineRock
    # can make) against ours, at factor 1.0 on the same points:
    #   bloom-passage steps --factor 1.0 [--define BP_WALL_STEP_LOCAL_EDGE]
    # measured wall violations: 109 with the local edge, 0 with the fix.
    rows, points = factor_rows
    local, _ = steps.run_factor(1.0, SAMPLES, 1, 6.0, 0.0, {"BP_WALL_STEP_LOCAL_EDGE": 1}, points)
    assert local.by_material["wall"] >= 40
    assert rows[1.0].by_material["wall"] == 0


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
    from bloom_passage.probe import Probe

    _, points = factor_rows
    probe = Probe(seed=1, cam_z=6.0)
    rings = np.repeat(np.arange(-1, 8), 6)
    cells = probe.cells(rings, np.tile(np.arange(6), 9))
    head = points.points[points.stratum == steps.STRATA.index("head")]
    apart = np.linalg.norm(head[:, None, :] - cells["center"][None], axis=-1) / cells["extent"][None]
    nearest = apart.min(axis=1)
    assert np.all(nearest <= 1.0 + 1e-6)  # inside some head's bound
    assert nearest.max() > 0.99  # and reaching its surface (measured 0.9999)


# ------------------------------------------------------------------ the bound in every direction
def claims_against_nearest_material(defines, seed=1, z=6.0, per_head=150_000):
    """The article's test follows one direction per point; this one all of them. Around the
    heads of four rings, points from a Gaussian of half the head bound: the material ones
    (sigma above the threshold) are kept, and at the empty ones the claim is compared with
    the distance to the nearest kept material point, an upper bound on the distance to
    material. A true bound never exceeds it. Returns (claims over it, empty points, largest
    excess in m, median claim / that distance within 5 cm of material)."""
    from scipy.spatial import cKDTree

    from bloom_passage.probe import Probe

    probe = Probe(seed=seed, z=z, defines=defines)
    threshold = settings.value("BP_SIGMA_MATERIAL", probe.defines)
    first = int(np.floor(z / probe.constants()["cell_lz"] + 0.5))
    rings = np.repeat(np.arange(first, first + 4), 6)
    cells = probe.cells(rings, np.tile(np.arange(6), 4))
    rng = np.random.default_rng(seed)
    material, empty, claims = [], [], []
    for centre, extent in zip(cells["center"], cells["extent"]):
        pts = centre + rng.normal(size=(per_head, 3)) * 0.5 * extent
        fields = probe.scene(pts)
        solid = fields["sigma"] > threshold
        material.append(pts[solid])
        empty.append(pts[~solid][:8000])
        claims.append(fields["claimed"][~solid][:8000].astype(np.float64))
    distance, _ = cKDTree(np.vstack(material)).query(np.vstack(empty))
    claims = np.concatenate(claims)
    over = claims > distance + 1e-4  # float32 positions: 0.1 mm of slack
    near = distance < 0.05
    return (
        int(over.sum()),
        len(claims),
        float((claims - distance).max()),
        float(np.median(claims[near] / distance[near])),
    )


@pytest.mark.slow  # 6.1 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_claims_hold_against_the_nearest_material(gl_context):
    """Measured (seed 1, z 6; 192000 empty points around 24 heads): no claim reaches the
    nearest material point, the largest stays 0.12 mm short of it; within 5 cm of material
    the median claim is 0.45 of that distance (the estimates at factor 0.60: 0.48)."""
    over, points, excess, tightness = claims_against_nearest_material({})
    assert points > 150_000
    assert over == 0 and excess <= 1e-4
    assert tightness > 0.3


@pytest.mark.slow  # 5.5 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_nearest_material_check_catches_the_estimates(gl_context):
    """The article's estimates stepped in full (factor 1.0, where a bound would be exact):
    measured 4384 of 192000 claims (2.3%) reach past material, by up to 2.8 cm."""
    over, points, excess, _ = claims_against_nearest_material({**ESTIMATES, "BP_STEP_FACTOR": 1.0})
    assert over > 0.01 * points and excess > 0.01


def test_several_runs_are_a_typed_result_whose_total_sums_the_runs(gl_context, tmp_path, capsys):
    """steps over several (seed, z) returns StepRuns (not a dict), written as JSON like every result."""
    import json

    from bloom_passage.diagnostics.common import write_json

    many = steps.run_many(0.6, 2000, [1, 2], [6.0], 0.0)
    assert isinstance(many, steps.StepRuns) and isinstance(many.total, steps.StepTotals)
    assert many.total.samples == sum(r.samples for r in many.runs) == 4000
    assert many.total.violations == sum(r.violations for r in many.runs)
    data = json.loads(write_json(tmp_path / "s.json", many).read_text())
    assert data["total"]["samples"] == 4000 and len(data["runs"]) == 2
