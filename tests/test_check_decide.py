"""`bloom-passage check`'s decision and suite on plain figures (no GL): the sign of a change, the
paired test across views, Holm's correction, the timing ratio, the absolute step rule, and
the suite file's checks."""

import math

import numpy as np
import pytest

from bloom_passage.check.decide import decide, holm, one_sided_t, timing_measure, view_measure, worsening
from bloom_passage.check.suite import MEASURES, Tolerance, default_suite_path, parse_suite
from bloom_passage.trees import repository_root

LEVEL = 0.05
LABELS = [f"view {i}" for i in range(8)]


def _verdict(name, base, cand, tolerance, series=None):
    measure = MEASURES[name]
    figures_b = [{name: b} for b in base]
    figures_c = [{name: c} for c in cand]
    series_b = series_c = [{} for _ in base]
    if series is not None:
        series_b, series_c = series
    return view_measure(
        measure, Tolerance(tolerance), LABELS[: len(base)], figures_b, figures_c, series_b, series_c, LEVEL
    )


def test_a_worsening_is_positive_whichever_way_the_measure_runs():
    assert worsening(MEASURES["excess"], 2.0, 2.2) == pytest.approx(0.1)  # relative, higher is worse
    assert worsening(MEASURES["excess"], 2.0, 1.8) == pytest.approx(-0.1)
    assert worsening(MEASURES["psnr"], 37.0, 36.5) == pytest.approx(0.5)  # dB, lower is worse
    assert worsening(MEASURES["psnr"], 37.0, 37.5) == pytest.approx(-0.5)
    assert worsening(MEASURES["exhausted"], 0.0, 0.3) == pytest.approx(0.3)  # points
    assert worsening(MEASURES["pop_raw"], 0.0, 0.0) == 0.0
    assert worsening(MEASURES["pop_raw"], 0.0, 1.0) == math.inf


def test_the_one_sided_test_sees_consistent_changes_and_not_mixed_ones():
    assert one_sided_t(np.zeros(8)) == 1.0  # an unchanged copy: nothing to see
    assert one_sided_t(np.full(8, 0.2)) == 0.0  # the same change everywhere
    consistent = np.array([0.18, 0.22, 0.2, 0.25, 0.19, 0.21, 0.23, 0.17])
    assert one_sided_t(consistent) < 1e-6
    mixed = np.array([0.6, -0.5, 0.4, -0.45, 0.5, -0.4, 0.3, -0.35])
    assert one_sided_t(mixed) > 0.2
    assert one_sided_t(-consistent) > 0.99  # better is not worse


def test_holm_rejects_step_down_and_stops_at_the_first_that_fails():
    rejected = holm({"a": 0.001, "b": 0.012, "c": 0.02, "d": 0.3}, 0.05)
    # thresholds 0.05/4, 0.05/3, 0.05/2, 0.05: a and b pass theirs, c (0.02 <= 0.025) too, d not
    assert rejected == {"a": True, "b": True, "c": True, "d": False}
    rejected = holm({"a": 0.001, "b": 0.03, "c": 0.02}, 0.05)
    # 0.001 <= 0.0167; then 0.02 > 0.025? no, 0.02 <= 0.025 passes; then 0.03 <= 0.05 passes
    assert rejected == {"a": True, "c": True, "b": True}
    assert holm({"a": 0.02, "b": 0.04}, 0.05) == {"a": True, "b": True}
    assert holm({"a": 0.03, "b": 0.04}, 0.05) == {"a": False, "b": False}  # 0.03 > 0.025 stops all


def test_an_unchanged_tree_passes_every_measure():
    base = [2.1, 3.4, 1.9, 4.4, 2.8, 3.0, 2.2, 3.9]
    verdicts = [_verdict(name, base, base, 0.05) for name in ("pop_raw", "excess", "psnr", "flip_mean", "evaluations")]
    decide(verdicts, LEVEL)
    assert all(v.change == 0 and v.p_value == 1.0 and not v.regression and v.verdict == "pass" for v in verdicts)


def test_a_consistent_change_past_the_tolerance_regresses_and_names_its_views():
    base = np.array([2.1, 3.4, 1.9, 4.4, 2.8, 3.0, 2.2, 3.9])
    cand = base * np.array([1.2, 1.22, 1.18, 1.25, 1.21, 1.19, 1.2, 1.23])
    series = (
        [{"excess": list(b + np.linspace(-0.1, 0.1, 6))} for b in base],
        [{"excess": list(c + np.linspace(-0.1, 0.1, 6))} for c in cand],
    )
    verdict = decide([_verdict("excess", base, cand, 0.05, series)], LEVEL)[0]
    assert verdict.regression and verdict.verdict == "REGRESSION"
    assert verdict.change == pytest.approx(np.exp(np.mean(np.log(cand / base))) - 1)  # the geometric mean
    assert [v.view for v in verdict.shown_views()] == LABELS  # each view's frames show it


def test_a_change_within_the_tolerance_or_not_significant_passes():
    base = np.array([2.1, 3.4, 1.9, 4.4, 2.8, 3.0, 2.2, 3.9])
    small = decide([_verdict("excess", base, base * 1.03, 0.05)], LEVEL)[0]  # consistent but within 5%
    assert small.significant and not small.regression and small.verdict == "pass"
    noisy = base * np.array([2.0, 0.6, 1.9, 0.7, 1.8, 0.75, 1.7, 0.8])  # +14% geometric mean, both signs
    loose = decide([_verdict("excess", base, noisy, 0.05)], LEVEL)[0]
    assert loose.change > 0.05 and not loose.significant and loose.verdict == "pass (not significant)"


def test_relative_changes_compare_as_factors():
    """A relative measure's views compare as the logs of their factors: a pop rate that grew
    two- to fourfold on every view is one consistent worsening, though its relative changes
    (+100% .. +300%) differ threefold; as plain relative changes the same views test weaker."""
    base = np.array([1.2, 2.0, 1.5, 0.9])
    cand = base * np.array([2.0, 4.0, 3.0, 2.5])
    verdict = decide([_verdict("pop_default", base, cand, 0.05)], LEVEL)[0]
    assert verdict.regression
    assert one_sided_t(np.log(cand / base)) < one_sided_t(cand / base - 1)
    assert verdict.change == pytest.approx(np.exp(np.mean(np.log([2.0, 4.0, 3.0, 2.5]))) - 1)


def test_psnr_falling_is_the_regression_and_rising_is_not():
    base = np.array([30.1, 31.2, 29.8, 33.0, 30.5, 31.7, 29.9, 32.2])
    drop = decide([_verdict("psnr", base, base - np.linspace(0.4, 0.6, 8), 0.2)], LEVEL)[0]
    rise = decide([_verdict("psnr", base, base + np.linspace(0.4, 0.6, 8), 0.2)], LEVEL)[0]
    assert drop.regression and not rise.regression and rise.change < 0


def test_any_step_violation_fails_whatever_the_baseline_had():
    clean = decide([_verdict("violations", [0] * 8, [0] * 8, 0)], LEVEL)[0]
    one = decide([_verdict("violations", [0] * 8, [0, 0, 0, 1, 0, 0, 0, 0], 0)], LEVEL)[0]
    both = decide([_verdict("violations", [3] * 8, [3] * 8, 0)], LEVEL)[0]
    assert not clean.regression and one.regression and both.regression
    assert [v.view for v in one.shown_views()] == ["view 3"]


def test_the_timing_ratio_catches_a_slower_tree_and_not_noise():
    rng = np.random.default_rng(1)
    base = 0.1 * (1 + 0.05 * rng.standard_normal(30))
    same = 0.1 * (1 + 0.05 * rng.standard_normal(30))
    slow = 1.3 * 0.1 * (1 + 0.05 * rng.standard_normal(30))
    tolerance = Tolerance(0.10)
    noise = decide([timing_measure(MEASURES["ms"], tolerance, base, same)], LEVEL)[0]
    costly = decide([timing_measure(MEASURES["ms"], tolerance, base, slow)], LEVEL)[0]
    assert abs(noise.change) < 0.05 and not noise.regression
    assert costly.change == pytest.approx(0.3, abs=0.06) and costly.regression
    low, high = costly.interval
    assert low < costly.change + 1 < high and low > 1.1
    assert timing_measure(MEASURES["ms"], tolerance, [], []).verdict == "n/a"


def test_the_shipped_suite_parses_with_every_measure():
    path = default_suite_path(repository_root())
    suite = parse_suite(path.read_text(), str(path))
    assert set(suite.tolerances) == set(MEASURES)
    assert len(suite.views) >= 8 and len(suite.quick().views) >= 4
    assert len({v.seed for v in suite.views}) >= 4 and len({(v.width, v.height) for v in suite.views}) >= 2
    assert not suite.tolerances["change"].gate and suite.tolerances["violations"].tolerance == 0


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda t: t.replace("frames = 12", "frames = 2"), "[run] frames must be in 3..240"),
        (
            lambda t: t.replace("[measure.psnr]\ntolerance = 0.2", "[measure.psnr]\ntolerence = 0.2"),
            "[measure.psnr]: unknown field 'tolerence'",
        ),
        (lambda t: t.replace("seed = 1\n", "seed = -1\n", 1), "[[view]] 1 seed must be in 0..2147483647"),
        (lambda t: t.replace("z = 6.0\n", "z = 'six'\n", 1), "[[view]] 1 z must be a number"),
        (lambda t: t + "\n[extra]\n", "unknown field 'extra'"),
        (
            lambda t: t.replace("width = 96\nheight = 54\nquick = true\n", "width = 96\nquick = true\n", 1),
            "[[view]] 1: needs height",
        ),
        (
            lambda t: t.replace("[measure.change]\ntolerance = 0.02", "[measure.change]\ntolerance = -1"),
            "[measure.change] tolerance must be in 0..1e+06",
        ),
        (lambda t: "frames = [", "not TOML"),
    ],
)
def test_a_bad_suite_file_is_one_line_naming_the_field(edit, message):
    path = default_suite_path(repository_root())
    with pytest.raises(ValueError) as caught:
        parse_suite(edit(path.read_text()), "suite.toml")
    assert message in str(caught.value) and str(caught.value).startswith("suite.toml")
    assert "\n" not in str(caught.value)


def test_any_exhausted_ray_fails_even_where_the_mean_is_small():
    """A step cap too low runs out only the views with long rays: the paired test would not
    see it (BP_MAX_STEPS 48 ran out 0.01-0.23% of four views of eight, p 0.098)."""
    cand = [0.0386, 0.0, 0.2315, 0.0386, 0.0109, 0.0, 0.0, 0.0]
    verdict = decide([_verdict("exhausted", [0.0] * 8, cand, 0)], LEVEL)[0]
    assert verdict.regression and verdict.candidate == pytest.approx(np.mean(cand))
    assert [v.view for v in verdict.shown_views()] == ["view 0", "view 2", "view 3", "view 4"]
    assert not decide([_verdict("exhausted", [0.0] * 8, [0.0] * 8, 0)], LEVEL)[0].regression
