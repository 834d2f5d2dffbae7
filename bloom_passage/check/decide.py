"""The check's decision, on figures alone (no GL): is the candidate worse than the baseline
beyond its tolerance *and* beyond what the suite's views could show by chance?

For each measure, view v gives a baseline b_v and a candidate c_v, and a worsening w_v taken
the measure's way, signed so that positive is worse (PSNR: lower is worse, so w_v = b_v -
c_v): for a "relative" measure the log of the factor, log(c_v / b_v), for a "difference" the
difference. The measure regresses when
- the worsening over the views exceeds its tolerance (a relative measure's is the geometric
  mean of the views' factors, less 1: exp(mean w_v) - 1; a difference's is the mean), and
- a one-sided paired t-test of the w_v against 0 across the views is significant at the
  suite's family-wise level, Holm-corrected over the gated measures.
The views are the samples: each is another seed, place, wind time and size of the scene, so
their changes vary with what the edit touched, not with noise (the renders are
deterministic: an unchanged copy changes nothing, every w_v is 0 and p is 1). The t-test is
used, not a rank test, because with 4 to 8 views a signed-rank test cannot reach the
corrected level at all (its smallest one-sided p is 2^-n), while a consistent change gives
the t-test a small p. Holm's step-down keeps the family-wise error at the level under any
dependence between the measures (they are correlated: pops, excess pops and FLIP move
together), and rejects at least what Bonferroni would.

Per view, the measures with a series over the frames name the views where that view's own
frames show the change (the same one-sided t-test over its frames, Holm over the views):
frames are not independent, so this is a pointer to where to look, not the decision.

The timing measure is a ratio from one interleaved run: the median candidate frame over the
median baseline frame, with a bootstrap 95% interval over the frame pairs; its p is the
share of bootstrap ratios at or below 1. Step violations and the budget's exhausted rays are
absolute: any view past the tolerance fails (the step bound is a proof, and the march's cap
is chosen so that no ray runs out: the article's fix took it from 17.21% to 0.00%).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .suite import Measure, Tolerance

BOOTSTRAP = 2000
BOOTSTRAP_SEED = 20261223


def worsening(measure: Measure, baseline: float, candidate: float) -> float:
    """The change, signed so that positive is worse, in the measure's change unit."""
    if measure.change == "relative":
        if baseline == 0:
            delta = 0.0 if candidate == 0 else math.copysign(math.inf, candidate)
        else:
            delta = (candidate - baseline) / abs(baseline)
    else:
        delta = candidate - baseline
    return -delta if measure.worse == "lower" else delta


def log_worsening(measure: Measure, baseline: float, candidate: float) -> float:
    """What the paired test compares across the views: for a relative measure log(c / b),
    signed so that positive is worse (a change by a factor is multiplicative, so the views'
    factors compare as their logs: +100% on one view and +300% on another are a consistent
    worsening, where their relative changes differ threefold); a difference otherwise."""
    if measure.change != "relative" or baseline <= 0 or candidate <= 0:
        return worsening(measure, baseline, candidate)
    value = math.log(candidate / baseline)
    return -value if measure.worse == "lower" else value


def one_sided_t(worse: np.ndarray) -> float:
    """p of a one-sided one-sample t-test that the mean of `worse` is above 0."""
    from scipy import stats

    worse = np.asarray(worse, dtype=np.float64)
    worse = worse[np.isfinite(worse)] if np.isfinite(worse).any() else worse
    if worse.size == 0 or np.all(worse == 0):
        return 1.0
    if worse.size == 1 or np.std(worse) == 0:
        return 0.0 if worse.mean() > 0 else 1.0
    return float(stats.ttest_1samp(worse, 0.0, alternative="greater").pvalue)


def holm(p_values: dict[str, float], level: float) -> dict[str, bool]:
    """Holm's step-down: which hypotheses are rejected at family-wise `level`."""
    order = sorted(p_values, key=p_values.get)
    rejected, m = {}, len(order)
    still = True
    for rank, name in enumerate(order):
        still = still and p_values[name] <= level / (m - rank)
        rejected[name] = still
    return rejected


@dataclass
class ViewChange:
    view: str
    baseline: float
    candidate: float
    change: float  # worsening, in the measure's change unit
    shown: bool = False  # the view's own frames show it (per-frame test), or past the tolerance


@dataclass
class Verdict:
    measure: str
    label: str
    unit: str
    change_unit: str  # "relative" or the unit of a difference
    tolerance: float
    gate: bool
    baseline: float | None  # over the views: the mean (violations: the sum; ms: the median frame)
    candidate: float | None
    change: float | None  # mean worsening (ms: ratio - 1)
    p_value: float | None
    significant: bool = False
    regression: bool = False
    views: list[ViewChange] = field(default_factory=list)
    interval: tuple[float, float] | None = None  # ms: the ratio's bootstrap 95% interval
    note: str = ""

    @classmethod
    def of(
        cls, measure: Measure, tolerance: Tolerance, baseline=None, candidate=None, change=None, p_value=None, **rest
    ) -> Verdict:
        """The verdict of `measure` with its tolerance (no figures: "n/a")."""
        change_unit = "relative" if measure.change == "relative" else measure.unit
        return cls(
            measure.name,
            measure.label,
            measure.unit,
            change_unit,
            tolerance.tolerance,
            tolerance.gate,
            baseline,
            candidate,
            change,
            p_value,
            **rest,
        )

    @property
    def verdict(self) -> str:
        if self.baseline is None and self.candidate is None:
            return "n/a"
        if self.regression:
            return "REGRESSION"
        if not self.gate:
            return "info"
        if self.change is not None and self.change > self.tolerance and not self.significant:
            return "pass (not significant)"
        return "pass"

    def shown_views(self) -> list[ViewChange]:
        return [v for v in self.views if v.shown]


def _series_p(measure: Measure, base: list[float], cand: list[float]) -> float:
    b, c = np.asarray(base, np.float64), np.asarray(cand, np.float64)
    if b.shape != c.shape or b.size == 0:
        return 1.0
    return one_sided_t(np.array([worsening(measure, x, y) for x, y in zip(b, c)]))


def view_measure(
    measure: Measure,
    tolerance: Tolerance,
    labels: list[str],
    base: list[dict],
    cand: list[dict],
    base_series: list[dict],
    cand_series: list[dict],
    level: float,
) -> Verdict:
    """The verdict of one measure over the views (figures: one dict of measures a view)."""
    b = np.array([f[measure.name] for f in base], np.float64)
    c = np.array([f[measure.name] for f in cand], np.float64)
    worse = np.array([worsening(measure, x, y) for x, y in zip(b, c)])
    views = [ViewChange(label, float(x), float(y), float(w)) for label, x, y, w in zip(labels, b, c, worse)]
    if measure.absolute:
        # Any view past the tolerance fails; shown as the views' total (a count) or mean.
        summed = measure.unit == ""
        shown_b, shown_c = (float(b.sum()), float(c.sum())) if summed else (float(b.mean()), float(c.mean()))
        for v in views:
            v.shown = v.candidate > tolerance.tolerance
        failed = any(v.shown for v in views)
        return Verdict.of(
            measure,
            tolerance,
            shown_b,
            shown_c,
            shown_c - shown_b,
            None,
            significant=failed,
            regression=tolerance.gate and failed,
            views=views,
            note="any view past the tolerance fails, whatever the baseline had",
        )
    if measure.per_frame and base_series and cand_series:
        p_views = {
            v.view: _series_p(measure, bs.get(measure.name, []), cs.get(measure.name, []))
            for v, bs, cs in zip(views, base_series, cand_series)
        }
        shown = holm(p_views, level)
        for v in views:
            v.shown = shown[v.view] and v.change > tolerance.tolerance
    else:
        for v in views:
            v.shown = v.change > tolerance.tolerance
    tested = np.array([log_worsening(measure, x, y) for x, y in zip(b, c)])
    if not np.isfinite(tested).all():
        mean = float(np.inf if (tested > 0).any() else 0.0)
    elif measure.change == "relative":
        mean = float(np.expm1(np.mean(tested)))  # the geometric mean of the views' factors, less 1
    else:
        mean = float(np.mean(tested))
    return Verdict.of(measure, tolerance, float(b.mean()), float(c.mean()), mean, one_sided_t(tested), views=views)


def timing_measure(measure: Measure, tolerance: Tolerance, base_seconds, cand_seconds) -> Verdict:
    """The cost measure from interleaved frame pairs: the ratio of the medians, its bootstrap
    interval, and p = the share of bootstrap ratios at or below 1."""
    b, c = np.asarray(base_seconds, np.float64), np.asarray(cand_seconds, np.float64)
    if b.size == 0 or c.size != b.size:
        return Verdict.of(measure, tolerance, note="not timed")
    ratio = float(np.median(c) / np.median(b))
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    picks = rng.integers(0, b.size, (BOOTSTRAP, b.size))
    ratios = np.median(c[picks], axis=1) / np.median(b[picks], axis=1)
    low, high = np.percentile(ratios, [2.5, 97.5])
    p = float((ratios <= 1.0).mean())
    return Verdict.of(
        measure,
        tolerance,
        1000.0 * float(np.median(b)),
        1000.0 * float(np.median(c)),
        ratio - 1.0,
        p,
        interval=(float(low), float(high)),
        note=f"{b.size} frame pairs, interleaved; ratio {ratio:.3f} (95% {low:.3f}..{high:.3f})",
    )


def decide(verdicts: list[Verdict], level: float) -> list[Verdict]:
    """Holm over the gated, tested measures; a regression is a worsening past the tolerance
    that is significant. Returns the verdicts, decided."""
    tested = {v.measure: v.p_value for v in verdicts if v.gate and v.p_value is not None}
    rejected = holm(tested, level) if tested else {}
    for v in verdicts:
        if v.p_value is None:
            continue
        v.significant = rejected.get(v.measure, v.p_value <= level)
        v.regression = v.gate and v.significant and v.change is not None and v.change > v.tolerance
    return verdicts
