"""The model's math, evaluated through the GLSL itself (probe.frag) and checked in NumPy."""

import numpy as np
import pytest

from bloom_passage.probe import Probe


@pytest.fixture(scope="module")
def probe(gl_context):
    return Probe(seed=3, cam_z=0.0)


# ------------------------------------------------------------------ SPEC §3 releases
def test_releases_start_with_zero_value_and_slope(probe):
    eps = np.array([0.0, 1e-3, 2e-3])
    rel = probe.releases(eps)
    for name in ("tip", "shoulder", "hinge"):
        assert rel[name][0] == 0.0
        # slope at 0 by finite difference: r(h)/h -> 0 (g is quadratic near 0)
        assert rel[name][1] / 1e-3 < 5e-3, name
        assert rel[name][2] / 2e-3 > rel[name][1] / 1e-3  # and grows: the slope starts at 0


# Liang & Mahadevan (2011): the margin grows ~2.5 times more distally than at the base, and
# the ratio holds while the flower opens. Our band for tip / hinge: 2.0-3.0 for O in 0.05-0.95.
# Measured: 2.09-2.50 (2.50 up to O = 0.92, where the hinge starts to catch up; 1.00 at O = 1).
# The article's releases (BP_ARTICLE_RELEASES): 3.57 at O -> 0, 2.49 at 0.17, 1.56 at 0.50,
# 1.00 at 1, so 1.04-3.16 over the band's openings.
RATIO_BAND = (2.0, 3.0)
RATIO_OPENINGS = np.linspace(0.05, 0.95, 181)


def _tip_hinge_ratio(probe_obj):
    rel = probe_obj.releases(RATIO_OPENINGS)
    return rel["tip"].astype(np.float64) / rel["hinge"], rel


def test_tip_leads_hinge_by_the_literature_ratio_through_bloom(probe):
    ratio, rel = _tip_hinge_ratio(probe)
    assert RATIO_BAND[0] <= ratio.min() and ratio.max() <= RATIO_BAND[1]
    assert ratio[RATIO_OPENINGS <= 0.9].min() == pytest.approx(2.5, abs=1e-3)  # held, not passed through
    assert np.all(rel["tip"] >= rel["shoulder"]) and np.all(rel["shoulder"] >= rel["hinge"])
    # ... from bud on (the limit at O -> 0) ...
    bud = probe.releases([1e-3])
    assert bud["tip"][0] / bud["hinge"][0] == pytest.approx(2.5, abs=1e-3)
    # ... and all three reach the open skeleton at full bloom.
    full = probe.releases([1.0])
    assert full["tip"][0] == full["shoulder"][0] == full["hinge"][0] == pytest.approx(1.0)


def test_ratio_check_catches_the_articles_releases(gl_context):
    article = Probe(seed=3, cam_z=0.0, defines={"BP_ARTICLE_RELEASES": 1})
    ratio, _ = _tip_hinge_ratio(article)
    assert not (RATIO_BAND[0] <= ratio.min() and ratio.max() <= RATIO_BAND[1])
    for opening, expected in ((1e-4, 3.57), (0.17, 2.49), (0.50, 1.56), (1.0, 1.00)):
        rel = article.releases([opening])
        assert rel["tip"][0] / rel["hinge"][0] == pytest.approx(expected, abs=0.006)


def _release_slopes(probe_obj, samples):
    o = np.linspace(0.0, 1.0, samples)
    rel = probe_obj.releases(o)
    return {name: np.gradient(rel[name].astype(np.float64), o) for name in ("tip", "shoulder", "hinge")}


def test_releases_are_smooth_through_the_catch_up(probe):
    """No kink: each release rises (never closes again) and its slope is continuous: the
    largest change of slope between neighbouring samples halves when the samples do (a jump
    would stay). Measured: the hinge's slope peaks at 16.2 per unit O (at O = 0.974), the
    shoulder's at 9.4, the tip's at 1.5 (the article's: 1.55 at most)."""
    coarse, fine = _release_slopes(probe, 2001), _release_slopes(probe, 4001)
    for name in ("tip", "shoulder", "hinge"):
        assert np.all(fine[name] >= -1e-3), name
        jump_coarse, jump_fine = np.abs(np.diff(coarse[name])).max(), np.abs(np.diff(fine[name])).max()
        assert jump_fine < 0.6 * jump_coarse, name
        assert fine[name].max() < 20.0, name


# ------------------------------------------------------------------ SPEC §4 nearest point
def _brute_force_distance(q, controls, samples=4001):
    u = np.linspace(0.0, 1.0, samples)[:, None]
    p0, p1, p2, p3 = controls
    curve = (1 - u) ** 3 * p0 + 3 * (1 - u) ** 2 * u * p1 + 3 * (1 - u) * u**2 * p2 + u**3 * p3
    best = np.empty(len(q))
    for start in range(0, len(q), 400):
        chunk = q[start : start + 400, None, :] - curve[None]
        best[start : start + 400] = np.sqrt((chunk**2).sum(-1).min(axis=1))
    return best


OPENINGS = tuple(np.linspace(0.0, 1.0, 11))


def _wrong_branch_errors(probe_obj, rng, rings=range(4), openings=OPENINGS):
    worst = 0.0
    visible_total = 0
    for ring in rings:
        for opening in openings:
            q = np.column_stack([rng.uniform(-0.05, 0.50, 1500), rng.uniform(-0.12, 0.40, 1500)])
            result = probe_obj.nearest(q, opening, ring)
            brute = _brute_force_distance(q, result["controls"][0])
            visible = brute < 2.0 * result["tau"][0]  # the sheet has density here
            visible_total += int(visible.sum())
            if visible.any():
                worst = max(worst, float((result["dist"] - brute)[visible].max()))
    return worst, visible_total


# Measured: worst excess distance 1.7e-08 m over 4 rings x 11 openings x 1500 points (seed
# 3); the height-guess variant below is 0.16 m off. The sheet is ~0.01 m thick, so the rule
# is one tenth of it.
WRONG_BRANCH_TOLERANCE = 1e-3


@pytest.mark.slow  # 8.8 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_nearest_point_never_takes_the_wrong_branch(probe):
    worst, visible = _wrong_branch_errors(probe, np.random.default_rng(7))
    assert visible > 2000
    assert worst < WRONG_BRANCH_TOLERANCE


@pytest.mark.slow  # 11.3 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_single_start_newton_is_caught_by_the_same_check(gl_context):
    # The article's failure mode: a start guessed from height alone lands on the wrong branch.
    naive = Probe(seed=3, cam_z=0.0, defines={"BP_NEAREST_SINGLE_START": 1})
    worst, _ = _wrong_branch_errors(naive, np.random.default_rng(7))
    assert worst > WRONG_BRANCH_TOLERANCE


# ------------------------------------------------------------------ SPEC §2 bloom
@pytest.mark.parametrize("eta", [-0.09, 0.0, 0.09])
@pytest.mark.parametrize("near,far", [(1.6, 10.8), (0.5, 3.0)])
def test_bloom_is_monotone_and_clamped(probe, eta, near, far):
    d = np.linspace(0.0, far + 5.0, 2001)
    result = probe.bloom(d, eta, near, far)
    opening = result["O"]
    assert np.all(np.diff(opening) <= 1e-6), "O must not increase with distance"
    assert np.all(opening[d >= far] == 0.0)
    assert np.all(opening[d <= near] == 1.0)
    inside = (d > near + 0.05) & (d < far - 0.05)
    assert np.all((opening[inside] > 0.0) & (opening[inside] < 1.0))


def test_bloom_ignores_time(gl_context):
    cells = [Probe(seed=5, cam_z=4.0, time=t).cells(np.arange(0, 5), 2)["open"] for t in (0.0, 7.3, 100.0)]
    assert np.array_equal(cells[0], cells[1]) and np.array_equal(cells[0], cells[2])


# ------------------------------------------------------------------ SPEC §1 axial invariant
def test_single_axial_owner_invariant_for_every_cell(gl_context):
    rings = np.repeat(np.arange(-20, 60), 6)
    sectors = np.tile(np.arange(6), 80)
    widest = 0.0
    for seed in range(0, 40, 3):
        pr = Probe(seed=seed, cam_z=0.0)
        info = pr.constants()
        cells = pr.cells(rings, sectors)
        head_radius, half_period = info["head_radius"], info["cell_lz"] / 2
        # The head's real reach (control hull + widest petal) stays inside the bound ...
        assert np.all(cells["extent"] < head_radius), seed
        # ... and jitter + lean + wind + bound stays inside half a ring.
        budget = np.abs(cells["z_jitter"]) + np.abs(cells["lean_z"]) + cells["wind_max"] + head_radius
        assert np.all(budget < half_period), seed
        # the head centre really sits within its own ring, measured, not only bounded
        ring_z = rings * info["cell_lz"]
        assert np.all(np.abs(cells["center"][:, 2] - ring_z) + head_radius < half_period)
        widest = max(widest, float(cells["extent"].max()))
    # The open heads among these cells come close to the largest bound, so the checks above
    # are made where they are tight (measured: widest bound 0.584 of 0.60 m).
    assert widest > 0.9 * head_radius
    assert set(np.unique(cells["petal_count"])) <= set(range(21, 35))


# ------------------------------------------------------------------ SPEC §7 materials
def test_dominant_term_names_the_only_material_present(gl_context):
    """materials.glsl's dominantTerm, read through the probe's `term`: where one material
    alone has density, it is that material (the step diagnostic breaks violations down by it)."""
    from bloom_passage.probe import terms

    probe = Probe(seed=1, cam_z=6.0)
    rng = np.random.default_rng(11)
    centre = probe.camera(np.linspace(5.0, 18.0, 400))["origin"]
    cells = probe.cells(np.repeat(np.arange(2, 7), 6), np.tile(np.arange(6), 5))
    points = np.vstack(
        [centre + rng.uniform(-2.8, 2.8, size=(len(centre), 3)) * [1, 1, 0.2] for _ in range(40)]
        + [np.repeat(cells["center"], 2000, axis=0) + rng.normal(size=(60000, 3)) * 0.2]
    )
    fields = probe.scene(points)
    names = terms()
    checked = set()
    for name in names:
        only = fields[name] > 0.05
        for other in names:
            if other != name:
                only &= fields[other] == 0.0
        if only.any():
            assert np.all(np.asarray(names)[fields["term"][only]] == name), name
            checked.add(name)
    assert {"wall", "petal", "stem"} <= checked  # measured: all five


# ------------------------------------------------------------------ SPEC §11 self-fold
def _turning_and_speed(controls, samples=801):
    u = np.linspace(0.0, 1.0, samples)[:, None]
    p0, p1, p2, p3 = controls
    tangent = 3 * (1 - u) ** 2 * (p1 - p0) + 6 * (1 - u) * u * (p2 - p1) + 3 * u**2 * (p3 - p2)
    angle = np.unwrap(np.arctan2(tangent[:, 1], tangent[:, 0]))
    return np.abs(np.diff(angle)).sum(), np.linalg.norm(tangent, axis=1).min()


def test_skeleton_never_folds_while_it_blooms(gl_context):
    """A fold (the tip passing back over the shoulder) shows as a cusp, |c'| -> 0, and the
    tangent turning by ~pi. Measured over 10 seeds x 12 rings x 41 openings: turning at most
    1.43 rad and |c'| at least 0.040 with the shipped shape ranges (1.69 rad and 0.018 at the
    per-petal extremes, checked in NumPy); the earlier ranges (fatter, shorter buds) reached
    3.14 rad and |c'| 0.0007 at O ~ 0.4, which these limits reject."""
    worst_turn, slowest = 0.0, np.inf
    openings = np.linspace(0.0, 1.0, 41)
    for seed in range(10):
        probe = Probe(seed=seed, cam_z=0.0)
        for ring in range(12):
            controls = probe.nearest(np.zeros((len(openings), 2)), openings, ring)["controls"]
            for c in controls:
                turn, speed = _turning_and_speed(c.astype(np.float64))
                worst_turn, slowest = max(worst_turn, turn), min(slowest, speed)
    assert worst_turn < 2.0
    assert slowest > 0.01
